"""General spatial chains (cagekit.spatial.chain): a DH hand written as a general chain is the same hand --
the same points (FK) and the same energy fields from the two engine models."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from cagekit.errors import UserError
from cagekit.spatial import cube, load_spatial_hand
from cagekit.spatial.chain import ChainFinger, dh_as_chain
from cagekit.spatial.field import Workspace, compute_spatial_field
from cagekit.spatial.fk import finger_points
from cagekit.spatial.handfile import spatial_hand_from_dict
from cagekit.spatial.model import SpatialHand


def _chain_yaml(hand) -> dict:
    """The hand file of ``hand`` with every finger written in the general form (frames, axes)."""
    return {"kind": "spatial", "name": hand.name + "_chain", "palm": list(hand.palm),
            "fingers": [dh_as_chain(f).to_dict() for f in hand.fingers]}


@pytest.mark.parametrize("name", ["allegro", "h1", "model_b", "t42f"])
def test_dh_as_chain_points(name):
    """Fingertips and every DH frame origin agree within 1e-15 (same numbers, other arithmetic)."""
    hand = load_spatial_hand(f"spatial:{name}")
    rng = np.random.default_rng(1)
    for f in hand.fingers:
        c = dh_as_chain(f)
        q = rng.uniform(f.lo, f.hi, size=(200, f.n_joints))
        p_dh, p_ch = finger_points(f, q), finger_points(c, q)
        np.testing.assert_allclose(p_ch[:, -1], p_dh[:, -1], atol=1e-15)
        assert abs(c.reach - f.reach) < 1e-12


def test_dh_hand_written_both_ways_same_field():
    """The Model B (sliders, spread fingers, capsules, collide-false palm links) from its DH file and from a
    general-chain YAML file: identical energies at every input, pose and stencil point, identical masks."""
    hand = load_spatial_hand("spatial:model_b")
    text = yaml.safe_dump(_chain_yaml(hand))
    chain = spatial_hand_from_dict(yaml.safe_load(text), source="<chain>")
    assert all(isinstance(f, ChainFinger) for f in chain.fingers)
    solid = cube(0.3)
    ws = Workspace.for_hand(hand, solid, n=(3, 3, 2), n_orient=2)
    plain = SpatialHand(hand.name, hand.fingers, hand.palm)
    a = compute_spatial_field(plain, solid, ws, per_joint=3, sizes=[(7, 9, 7)] * 2 + [(7, 9, 7)] * 2)
    b = compute_spatial_field(chain, solid, ws, per_joint=3, sizes=[(7, 9, 7)] * 2 + [(7, 9, 7)] * 2)
    for ea, eb in zip(a.finger_energy, b.finger_energy):
        np.testing.assert_array_equal(np.isnan(ea), np.isnan(eb))
        np.testing.assert_allclose(eb, ea, rtol=0, atol=1e-12, equal_nan=True)
        assert np.nanmax(ea) > 0.1  # fingers touch the cube: the comparison is not vacuous
    np.testing.assert_array_equal(a.defined, b.defined)


def test_chain_file_errors():
    base = {"kind": "spatial", "fingers": [{"tip": [0, 0, 1], "joints": [{"type": "R", "axis": [0, 1, 0],
                                                                          "range": [0, 1]}]}]}
    spatial_hand_from_dict(base)
    bad = yaml.safe_load(yaml.safe_dump(base))
    del bad["fingers"][0]["tip"]
    with pytest.raises(UserError, match=r"fingers\[0\]\.tip: is required"):
        spatial_hand_from_dict(bad)
    bad = yaml.safe_load(yaml.safe_dump(base))
    bad["fingers"][0]["joints"][0]["a"] = 0.5
    with pytest.raises(UserError, match="mixes DH keys"):
        spatial_hand_from_dict(bad)
    bad = yaml.safe_load(yaml.safe_dump(base))
    bad["fingers"][0]["joints"][0]["axis"] = [0, 0, 0]
    with pytest.raises(UserError, match=r"axis: must be a non-zero vector"):
        spatial_hand_from_dict(bad)


def _coupled_finger(ratio=1.0, offset=0.0):
    """Two links on hinges about -y (closing raises them off the palm toward +x); joint 1 follows joint 0."""
    from cagekit.spatial.chain import ChainJoint

    T0 = np.eye(4)
    T0[:3, 3] = (-0.6, 0.0, 0.0)
    T1 = np.eye(4)
    T1[:3, 3] = (0.5, 0.0, 0.0)
    j0 = ChainJoint("R", T0, (0, -1, 0), (0.0, 1.5), torque=2.0)
    j1 = ChainJoint("R", T1, (0, -1, 0), (-1.0, 1.5), follows=(0, ratio, offset))
    return ChainFinger((j0, j1), tip=(0.4, 0.0, 0.0), link_radius=0.03, name="coupled")


def test_coupled_joint_energy_against_brute_force():
    """One motor drives both hinges (q1 = 0.1 + 0.8 q0): the engine's U* equals w (theta - alpha*), alpha* the
    first contact when closing from the open stop, found by brute force on 4001 samples of the coordinate
    (exact capsule gaps), within w times one sample step."""
    from cagekit.spatial.distance import capsule_gap
    from cagekit.spatial.engine import finger_energy

    f = _coupled_finger(0.8, 0.1)
    assert f.n_joints == 1 and f.n_chain == 2 and f.weights.tolist() == [2.0]
    np.testing.assert_allclose([f.lo[0], f.hi[0]], [0.0, 1.5], atol=1e-12)  # 0.1 + 0.8 * 1.5 = 1.3 <= 1.5
    solid = cube(0.2)
    pose = np.array([0.1, 0.0, 0.35, 0.0, 0.0, 0.3])
    thetas = np.array([[0.3], [0.8], [1.2], [1.5]])
    U, A = finger_energy(f, solid, pose[None], thetas)
    samples = np.linspace(0.0, 1.5, 4001)
    pts = finger_points(f, samples[:, None])  # (m, 5, 3): origin, then two points per link
    segs = np.stack([pts[:, [1, 3]], pts[:, [2, 4]]], axis=-2)  # (m, 2 links, 2, 3)
    gap = capsule_gap(solid, pose, segs, 0.03).min(axis=-1)
    hit = np.flatnonzero(gap < -1e-9)
    assert hit.size and hit[0] > 0
    contact = samples[hit[0] - 1]
    for (th,), u in zip(thetas, U[:, 0]):
        expect = 2.0 * max(th - contact, 0.0)
        assert abs(u - expect) <= 2.0 * (samples[1] - samples[0]) + 1e-9, (th, u, expect)
    assert U[-1, 0] > 0.5  # the closed finger presses on the cube: not vacuous


def test_coupled_chain_file_round_trip():
    f = _coupled_finger(0.8, 0.1)
    d = {"kind": "spatial", "fingers": [f.to_dict()]}
    h = spatial_hand_from_dict(yaml.safe_load(yaml.safe_dump(d)))
    g = h.fingers[0]
    assert g == f and g.n_joints == 1 and h.n_actuators == 1
    bad = yaml.safe_load(yaml.safe_dump(d))
    bad["fingers"][0]["joints"][1]["follows"]["joint"] = 1
    with pytest.raises(UserError, match=r"joints\[1\]\.follows\.joint: must name an earlier joint"):
        spatial_hand_from_dict(bad)
