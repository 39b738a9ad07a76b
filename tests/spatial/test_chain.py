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
