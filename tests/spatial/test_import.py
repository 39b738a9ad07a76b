"""MJCF / URDF import (cagekit.spatial.importers): kinematics against MuJoCo's own forward kinematics, the
URDF against the MJCF Allegro, and the refusals.  Models are read from ../shared/hands/ (not copied into
the repository: licences)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from cagekit.errors import UserError

HANDS = (Path(__file__).resolve().parents[2] / ".." / "shared" / "hands").resolve()
ALLEGRO_XML = HANDS / "wonik_allegro" / "right_hand.xml"
ALLEGRO_URDF = HANDS / "allegro_urdf" / "allegro_hand_description_right.urdf"
ROBOTIQ = HANDS / "robotiq_2f85" / "2f85.xml"
needs_models = pytest.mark.skipif(not ALLEGRO_XML.is_file(), reason=f"public hand models not found in {HANDS}")

mujoco = pytest.importorskip("mujoco")


def _import(path, fmt, **kw):
    from cagekit.spatial.handfile import spatial_hand_from_dict
    from cagekit.spatial.importers import import_model
    from cagekit.spatial.importers.tree import ModelImportWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelImportWarning)
        return spatial_hand_from_dict(import_model(str(path), fmt, **kw), source=str(path))


@needs_models
def test_allegro_mjcf_matches_mj_kinematics():
    """Every joint anchor and fingertip of the imported Allegro equals MuJoCo's mj_kinematics (xanchor; the
    tip: the far end of the fingertip capsule's axis) at 100 random configurations, within 1e-9 m."""
    from cagekit.spatial.chainengine import chain_frames, joint_origins
    from cagekit.spatial.importers.mjcf import compile_without_meshes

    hand = _import(ALLEGRO_XML, "mjcf")
    assert [len(f.joints) for f in hand.fingers] == [4, 4, 4, 4] and hand.n_actuators == 16
    _, m = compile_without_meshes(str(ALLEGRO_XML))
    d = mujoco.MjData(m)
    OJ, OB, OG = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_GEOM
    palm = mujoco.mj_name2id(m, OB, "palm")
    tips = {"ff": "ff_tip", "mf": "mf_tip", "rf": "rf_tip", "th": "th_tip"}
    # the hand frame in the palm frame, from the first finger's first joint frame at q = 0
    mujoco.mj_kinematics(m, d)
    f0 = hand.fingers[0]
    j0 = mujoco.mj_name2id(m, OJ, f0.joints[0].name)
    Rp, tp = d.xmat[palm].reshape(3, 3), d.xpos[palm]
    B = np.eye(4)
    B[:3, :3] = Rp.T @ d.xmat[m.jnt_bodyid[j0]].reshape(3, 3)
    B[:3, 3] = Rp.T @ (d.xanchor[j0] - tp)
    H = B @ np.linalg.inv(chain_frames(f0, np.zeros(4))[0])
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(100):
        q = rng.uniform(m.jnt_range[:, 0], m.jnt_range[:, 1])
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        Rp, tp = d.xmat[palm].reshape(3, 3), d.xpos[palm]
        for f in hand.fingers:
            jid = [mujoco.mj_name2id(m, OJ, j.name) for j in f.joints]
            mine = joint_origins(f, q[jid]) @ H[:3, :3].T + H[:3, 3]  # palm frame
            body = mujoco.mj_name2id(m, OB, tips[f.joints[0].name[:2]])
            g = int(m.body_geomadr[body] + m.body_geomnum[body] - 1)  # the fingertip collision capsule
            assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE
            tip = d.geom_xpos[g] + d.geom_xmat[g].reshape(3, 3)[:, 2] * m.geom_size[g, 1]
            ref = (np.vstack([d.xanchor[jid], tip]) - tp) @ Rp
            worst = max(worst, float(np.abs(mine - ref).max()))
    assert worst < 1e-9, worst


@needs_models
def test_allegro_hand_frame_and_geometry():
    """The hand frame follows the palm box (z its normal toward the closing fingers, x toward the fingers),
    the link capsules follow the collision geoms, the thumb's two first axes are perpendicular."""
    hand = _import(ALLEGRO_XML, "mjcf")
    np.testing.assert_allclose(hand.palm, (0.0475, 0.0565), atol=1e-12)  # the palm box's half-sizes
    ff = hand.fingers[0]
    # knuckle: 1.54 mm below the palm-box top edge, 11.1 mm under the palm face (box 20.4 mm half-thick at -9.3)
    np.testing.assert_allclose(ff.base_origin[[0, 2]], (0.0475 - 0.001542, -0.0111), atol=1e-9)
    np.testing.assert_allclose([j.radius for j in ff.joints], [0.011775, 0.011775, 0.011775, 0.012], atol=1e-12)
    np.testing.assert_allclose(ff.tip, (0, 0, 0.029), atol=1e-12)  # capsule centre 19 mm + half-length 10 mm
    th = hand.fingers[3]
    a0 = th.joints[0].frame[:3, :3] @ th.joints[0].axis
    a1 = (th.joints[0].frame @ th.joints[1].frame)[:3, :3] @ th.joints[1].axis
    assert abs(a0 @ a1) < 1e-6
    # the first finger joint turns about the finger's own direction (x, in the palm plane), not about the palm
    # normal as in the DH table
    a = ff.joints[0].frame[:3, :3] @ ff.joints[0].axis
    assert abs(a[2]) < 1e-12 and abs(a[0]) > 0.99


@needs_models
def test_urdf_and_mjcf_allegro_agree():
    """Same joints, axes and ranges; joint anchors agree within 1e-6 m (the MJCF's rounded quaternions, 6
    digits); fingertips within 2.4 mm: the URDF tip is its 12 mm sphere's centre, 26.7 mm (thumb 42.3 mm)
    beyond the last joint, the MJCF's the end of its capsule axis, 29 mm (thumb 43 mm)."""
    from cagekit.spatial.chainengine import joint_origins

    a = _import(ALLEGRO_XML, "mjcf")
    b = _import(ALLEGRO_URDF, "urdf")
    assert a.n_actuators == b.n_actuators == 16
    np.testing.assert_allclose(a.palm, b.palm, atol=1e-12)
    rng = np.random.default_rng(3)
    for fa, fb in zip(a.fingers, b.fingers):
        np.testing.assert_allclose(fa.lo, fb.lo, atol=1e-12)
        np.testing.assert_allclose(fa.hi, fb.hi, atol=1e-12)
        q = rng.uniform(fa.lo, fa.hi, size=(50, 4))
        pa, pb = joint_origins(fa, q), joint_origins(fb, q)
        assert np.abs(pa[:, :-1] - pb[:, :-1]).max() < 1e-6
        tip_gap = np.linalg.norm(pa[:, -1] - pb[:, -1], axis=-1)
        expect = 0.0023 if fa.name.startswith(("ff", "mf", "rf")) else 0.0007
        np.testing.assert_allclose(tip_gap, expect, atol=2e-6)


@needs_models
def test_normalise_and_unit():
    """--normalise: the longest finger (the thumb: 48.4 + 17.7 + 51.4 + 43 mm) has length 1; --unit 0.1."""
    m = _import(ALLEGRO_XML, "mjcf")
    n = _import(ALLEGRO_XML, "mjcf", normalise=True)
    u = _import(ALLEGRO_XML, "mjcf", unit=0.1)
    th = m.fingers[3]
    L = sum(np.linalg.norm(j.frame[:3, 3]) for j in th.joints[1:]) + np.linalg.norm(th.tip)
    assert abs(L - (np.linalg.norm([-0.027, 0.005, 0.0399]) + 0.0177 + 0.0514 + 0.043)) < 1e-12
    np.testing.assert_allclose(np.array(n.palm) * L, m.palm, rtol=1e-12)
    np.testing.assert_allclose(np.array(u.palm) * 0.1, m.palm, rtol=1e-12)
    np.testing.assert_allclose(n.fingers[0].tip * L, m.fingers[0].tip, atol=1e-15)


@needs_models
def test_robotiq_closed_loop_refused():
    with pytest.raises(UserError, match=r"closed kinematic loop .*right_follower.*right_coupler.*joints .*"
                                        r"right_driver_joint"):
        _import(ROBOTIQ, "mjcf")


@needs_models
def test_unknown_palm_refused():
    with pytest.raises(UserError, match="no body/link named 'nope'"):
        _import(ALLEGRO_XML, "mjcf", palm="nope")


def test_missing_and_malformed(tmp_path):
    with pytest.raises(UserError, match="not found"):
        _import(tmp_path / "none.xml", "mjcf")
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(UserError, match="not a valid MJCF model"):
        _import(bad, "mjcf")
    nj = tmp_path / "nojoints.xml"
    nj.write_text("<mujoco><worldbody><body name='palm'><geom size='0.1 0.1 0.01' type='box'/>"
                  "<body name='b' pos='0 0 0.1'><geom size='0.01'/></body></body></worldbody></mujoco>")
    with pytest.raises(UserError, match="no revolute or prismatic joints"):
        _import(nj, "mjcf")


def test_mjcf_equality_across_fingers_is_a_shared_input(tmp_path):
    """A joint equality of two fingers' joints (ratio 1) becomes a shared input; within a finger it is refused."""
    body = ("<body name='{n}' pos='{x} 0 0'><joint name='{n}j' axis='0 1 0' range='0 1'/>"
            "<geom type='capsule' fromto='0 0 0 0 0 0.05' size='0.01'/></body>")
    xml = ("<mujoco><worldbody><body name='palm'><geom type='box' size='0.05 0.05 0.01'/>"
           + body.format(n="a", x=0.03) + body.format(n="b", x=-0.03) +
           "</body></worldbody><equality><joint joint1='bj' joint2='aj'/></equality></mujoco>")
    p = tmp_path / "two.xml"
    p.write_text(xml)
    h = _import(p, "mjcf")
    assert h.shared_inputs == (((0, 0), (1, 0)),) and h.n_actuators == 1
    np.testing.assert_allclose(h.fingers[0].tip, (0, 0, 0.05), atol=1e-12)


def test_mjcf_coupling_within_a_finger_follows(tmp_path):
    """An equality q_b = 0.1 + 0.5 q_a in one finger: b follows a (one coordinate), and the imported finger's
    anchors and tip equal mj_kinematics wherever the coupling holds (1e-9 m)."""
    from cagekit.spatial.chainengine import chain_frames, joint_origins

    xml = ("<mujoco><compiler angle='radian'/><worldbody><body name='palm'><geom type='box' size='0.05 0.05 0.01'/>"
           "<body name='p' pos='0.03 0 0.01'><joint name='a' axis='0 1 0' range='0 1.5'/>"
           "<geom type='capsule' fromto='0 0 0 0 0 0.05' size='0.01'/>"
           "<body name='d' pos='0 0 0.05'><joint name='b' axis='0 1 0' range='0 1.2'/>"
           "<geom type='capsule' fromto='0 0 0 0 0 0.04' size='0.008'/></body></body></body></worldbody>"
           "<equality><joint joint1='b' joint2='a' polycoef='0.1 0.5 0 0 0'/></equality></mujoco>")
    p = tmp_path / "c.xml"
    p.write_text(xml)
    h = _import(p, "mjcf")
    f = h.fingers[0]
    assert h.n_actuators == 1 and f.n_chain == 2 and f.joints[1].follows == (0, 0.5, 0.1)
    from cagekit.spatial.importers.mjcf import compile_without_meshes

    _, m = compile_without_meshes(str(p))
    d = mujoco.MjData(m)
    H = None
    for qa in np.linspace(0.0, 1.5, 7):
        d.qpos[:] = (qa, 0.1 + 0.5 * qa)
        mujoco.mj_kinematics(m, d)
        ref = np.vstack([d.xanchor[[0, 1]], d.xpos[3] + d.xmat[3].reshape(3, 3) @ (0, 0, 0.04)])  # body d's tip
        if H is None:  # the hand frame in the world, from the first joint frame at this configuration
            B = np.eye(4)
            B[:3, :3] = d.xmat[2].reshape(3, 3)  # body p
            B[:3, 3] = d.xanchor[0]
            H = B @ np.linalg.inv(chain_frames(f, [qa])[0])
        mine = joint_origins(f, [qa]) @ H[:3, :3].T + H[:3, 3]
        assert np.abs(mine - ref).max() < 1e-9


def test_mjcf_actuated_fixed_tendon_refused(tmp_path):
    """A tendon over two fingers' joints that no equality joins is not cagekit's tendon (one finger's pair)."""
    body = ("<body name='{n}' pos='{x} 0 0'><joint name='{n}j' axis='0 1 0' range='0 1'/>"
            "<geom type='capsule' fromto='0 0 0 0 0 0.05' size='0.01'/></body>")
    xml = ("<mujoco><worldbody><body name='palm'><geom type='box' size='0.05 0.05 0.01'/>"
           + body.format(n="a", x=0.03) + body.format(n="b", x=-0.03) +
           "</body></worldbody><tendon><fixed name='t'><joint joint='aj' coef='1'/><joint joint='bj' coef='1'/>"
           "</fixed></tendon><actuator><position name='m' tendon='t' kp='1'/></actuator></mujoco>")
    p = tmp_path / "t.xml"
    p.write_text(xml)
    with pytest.raises(UserError, match="drives the fixed tendon t over joints aj, bj: it spans fingers a, b"):
        _import(p, "mjcf")
