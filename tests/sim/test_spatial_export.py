"""Spatial MJCF export (cagekit.sim.spatial_mjcf): MuJoCo's kinematics of the exported hand are cagekit's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from cagekit.sim.spatial_mjcf import joint_name, spatial_hand_mjcf  # noqa: E402
from cagekit.spatial import cube, load_spatial_hand  # noqa: E402
from cagekit.spatial.fk import finger_points  # noqa: E402

ALLEGRO_XML = (Path(__file__).resolve().parents[2] / ".." / "shared" / "hands" / "wonik_allegro" /
               "right_hand.xml").resolve()


def _tip_error(hand, n=30):
    m = mujoco.MjModel.from_xml_string(spatial_hand_mjcf(hand, cube(0.3)))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(n):
        for k, f in enumerate(hand.fingers):
            q = rng.uniform(f.lo, f.hi)
            for i in range(f.n_joints):
                d.qpos[m.joint(joint_name(k, i, hand)).qposadr[0]] = q[i]
            mujoco.mj_kinematics(m, d)
            last = m.body(f"f{k}_b{f.n_joints - 1}").id
            g = [g for g in range(m.ngeom) if m.geom_bodyid[g] == last][-1]
            # fromto capsule: its frame's z runs from 'to' back to 'from'; the far end of the last link
            ends = [d.geom_xpos[g] + s * d.geom_xmat[g].reshape(3, 3)[:, 2] * m.geom_size[g, 1] for s in (1, -1)]
            p = finger_points(f, q)[-1]
            worst = max(worst, min(float(np.abs(e - p).max()) for e in ends))
    return m, worst


@pytest.mark.parametrize("name", ["model_b", "h1", "allegro"])
def test_exported_tips_follow_cagekit(name):
    """Mirrored fingers, sliders and spread joints: MuJoCo's fingertips equal cagekit's within 1e-9."""
    hand = load_spatial_hand(f"spatial:{name}")
    m, worst = _tip_error(hand)
    assert worst < 1e-9, worst
    # force-limited servos at tau K, one per joint
    assert m.nu == hand.n_joints
    np.testing.assert_allclose(sorted(m.actuator_forcerange[:, 1]),
                               sorted(j.weight for f in hand.fingers for j in f.joints), rtol=1e-9)


@pytest.mark.skipif(not ALLEGRO_XML.is_file(), reason="public hand models not found in ../shared/hands")
def test_exported_imported_allegro():
    hand = load_spatial_hand(f"mjcf:{ALLEGRO_XML}")
    m, worst = _tip_error(hand)
    assert worst < 1e-9, worst
    # the model's own joint names travel into the export (and its servos are named after them)
    theirs = {j.name for j in mujoco.MjSpec.from_file(str(ALLEGRO_XML)).joints}  # parsed, not compiled: no meshes
    ours = {m.joint(i).name for i in range(m.njnt)} - {"object_x", "object_y", "object_z", "object_rot"}
    assert ours == theirs and len(ours) == 16
    assert {m.actuator(i).name for i in range(m.nu)} == {f"a_{n}" for n in theirs}


def test_export_joint_names_fallback():
    """DH fingers without names, and duplicated names, get f{k}_j{i}; distinct names are kept."""
    from dataclasses import replace

    from cagekit.sim.spatial_mjcf import hand_joint_names

    hand = load_spatial_hand("spatial:h1")
    assert hand_joint_names(hand)[0][0] == "f0_j0"
    named = replace(hand, fingers=tuple(replace(f, joint_names=tuple(f"k{k}_{i}" for i in range(f.n_joints)))
                                        for k, f in enumerate(hand.fingers)))
    assert hand_joint_names(named)[1] == tuple(f"k1_{i}" for i in range(hand.fingers[1].n_joints))
    dup = replace(hand, fingers=tuple(replace(f, joint_names=tuple(f"j{i}" for i in range(f.n_joints)))
                                      for f in hand.fingers))
    assert hand_joint_names(dup)[0][0] == "f0_j0"
    m = mujoco.MjModel.from_xml_string(spatial_hand_mjcf(named, cube(0.3)))
    assert m.joint("k0_0").id >= 0 and m.actuator("a_k0_0").id >= 0


def test_export_cli(tmp_path, capsys):
    from cagekit.cli.main import main

    out = tmp_path / "mb.xml"
    assert main(["export", "mjcf", "spatial:model_b", "--object", "cube:side=0.3", "--friction", "0.1", "--out",
                 str(out), "--json"]) == 0
    assert '"actuators": 12' in capsys.readouterr().out
    m = mujoco.MjModel.from_xml_path(str(out))
    g = m.geom("object").id
    assert abs(m.geom_friction[g, 0] - 0.1) < 1e-12
