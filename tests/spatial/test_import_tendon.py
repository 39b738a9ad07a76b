"""MJCF fixed tendons and tendon equalities (cagekit.spatial.importers, rule 3): an actuated fixed tendon over a
finger's last two hinges becomes cagekit's tendon (an under-actuated DH finger balanced by the joints' springs),
one over a single coordinate a transmission, a tendon equality over two joints a ``follows`` coupling; what the
tendon model cannot express is refused with one line naming the tendon and its joints.

The test models are small synthetic MJCF strings written to tmp_path."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from cagekit.errors import UserError

mujoco = pytest.importorskip("mujoco")

# Three tendon fingers on a 0.8 x 0.6 palm box (its top face is the hand frame's z = 0, x along the world x):
# two opposed fingers closing toward the centre (f1: positive tendon coefficients; f2: negative ones, the
# actuator pulling with its negative force), a third with a spread joint (its own servo) ahead of the pair.
TENDON_XML = """<mujoco model="tendon3">
  <compiler angle="radian" autolimits="true"/>
  <default><joint damping="0.01"/><geom type="capsule" size="0.06"/></default>
  <worldbody>
    <body name="palm">
      <geom type="box" pos="0 0 -0.05" size="0.4 0.3 0.05"/>
      <body name="f1p" pos="0.25 0.1 0">
        <joint name="f1p" axis="0 -1 0" range="0 1.2" stiffness="0.03"{F1P}/>
        <geom fromto="0 0 0 0 0 0.6"/>
        <body name="f1d" pos="0 0 0.6">
          <joint name="f1d" axis="0 -1 0" range="0 0.9" {F1D}/>
          <geom fromto="{F1TIP}"/>
        </body>
      </body>
      <body name="f2p" pos="-0.25 0.1 0">
        <joint name="f2p" axis="0 1 0" range="0 1.2" stiffness="0.03"/>
        <geom fromto="0 0 0 0 0 0.6"/>
        <body name="f2d" pos="0 0 0.6">
          <joint name="f2d" axis="0 1 0" range="0 0.9" stiffness="0.02"/>
          <geom fromto="0 0 0 0 0 0.4"/>
        </body>
      </body>
      <body name="f3s" pos="0.05 -0.2 0">
        <joint name="f3s" axis="0 0 1" range="-0.3 0.3"/>
        <geom fromto="0 0 0 0 0 0.05"/>
        <body name="f3p" pos="0 0 0.05">
          <joint name="f3p" axis="-1 0 0" range="0 1.2" stiffness="0.025"/>
          <geom fromto="0 0 0 0 0 0.5"/>
          <body name="f3d" pos="0 0 0.5">
            <joint name="f3d" axis="-1 0 0" range="0 0.9" stiffness="0.02"/>
            <geom fromto="0 0 0 0 0 0.35"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="t1">{T1}</fixed>
    <fixed name="t2"><joint joint="f2p" coef="-0.1"/><joint joint="f2d" coef="-0.07"/></fixed>
    <fixed name="t3"><joint joint="f3p" coef="0.09"/><joint joint="f3d" coef="0.06"/></fixed>
  </tendon>
  <actuator>
    <position name="m1" tendon="t1" kp="50" {M1}/>
    <position name="m2" tendon="t2" kp="50" forcelimited="true" forcerange="-1.5 3"/>
    <position name="m3" tendon="t3" kp="50" gear="2" forcelimited="true" forcerange="0 0.8"/>
    <position name="s3" joint="f3s" kp="5" forcelimited="true" forcerange="-0.5 0.5"/>
  </actuator>
</mujoco>
"""
GOOD = {"F1P": "", "F1D": 'stiffness="0.02"', "F1TIP": "0 0 0 0 0 0.4",
        "T1": '<joint joint="f1p" coef="0.1"/><joint joint="f1d" coef="0.07"/>',
        "M1": 'forcelimited="true" forcerange="-2 2"'}

# The same hand written directly in cagekit's hand-file form: DH fingers with a tendon coupling.  Tensions:
# the actuators' closing pull (f1: gear 1 x 2; f2: the coefficients are negative, so the pull is the force
# -1.5; f3: gear 2 x 0.8).
TENDON_YAML = """
kind: spatial
name: tendon3_yaml
palm: [0.4, 0.3]
link_radius: 0.06
fingers:
  - name: f1
    base: {origin: [0.25, 0.1, 0], x: [0, 0, 1], z: [0, -1, 0]}
    joints:
      - {type: R, a: 0.6, range: [0, 1.2]}
      - {type: R, a: 0.4, range: [0, 0.9]}
    coupling: {pulley_radii: [0.1, 0.07], stiffness: [0.03, 0.02], tension: 2}
  - name: f2
    base: {origin: [-0.25, 0.1, 0], x: [0, 0, 1], z: [0, 1, 0]}
    joints:
      - {type: R, a: 0.6, range: [0, 1.2]}
      - {type: R, a: 0.4, range: [0, 0.9]}
    coupling: {pulley_radii: [0.1, 0.07], stiffness: [0.03, 0.02], tension: 1.5}
  - name: f3
    base: {origin: [0.05, -0.2, 0], x: [0, -1, 0], z: [0, 0, 1]}
    joints:
      - {type: R, d: 0.05, alpha: pi/2, range: [-0.3, 0.3], torque: 0.5}
      - {type: R, a: 0.5, theta: pi/2, range: [0, 1.2]}
      - {type: R, a: 0.35, range: [0, 0.9]}
    coupling: {pulley_radii: [0.09, 0.06], stiffness: [0.025, 0.02], tension: 1.6}
"""


def _xml(tmp_path, name="t.xml", **over):
    p = tmp_path / name
    p.write_text(TENDON_XML.format(**{**GOOD, **over}))
    return p


def _import(path, **kw):
    from cagekit.spatial.handfile import spatial_hand_from_dict
    from cagekit.spatial.importers import import_model
    from cagekit.spatial.importers.tree import ModelImportWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelImportWarning)
        return spatial_hand_from_dict(import_model(str(path), "mjcf", **kw), source=str(path))


def _field(hand):
    from cagekit.spatial import cube
    from cagekit.spatial.field import Workspace, compute_spatial_field

    solid = cube(0.3)
    ws = Workspace.for_hand(hand, solid, n=(3, 3, 1), n_orient=1)
    return compute_spatial_field(hand, solid, ws, per_joint=2)


@pytest.fixture(scope="module")
def written():
    """The hand written in cagekit's YAML, and its field (3 x 3 x 1 positions, 1 orientation, 2 set points per
    lead joint and 4 tendon inputs, the 13-point stencil)."""
    import yaml

    from cagekit.spatial.handfile import spatial_hand_from_dict

    hand = spatial_hand_from_dict(yaml.safe_load(TENDON_YAML), source="<yaml>")
    return hand, _field(hand)


def _same_field(a, b):
    for ea, eb in zip(a.finger_energy, b.finger_energy):
        np.testing.assert_array_equal(np.isnan(ea), np.isnan(eb))
        np.testing.assert_allclose(eb, ea, rtol=0, atol=1e-12, equal_nan=True)
        assert np.nanmax(ea) > 0.1  # the fingers press on the cube: not a vacuous comparison
    np.testing.assert_array_equal(a.defined, b.defined)


def test_tendon_hand_imports_as_written(tmp_path, written):
    """The imported fingers are the hand-written DH tendon fingers (DH rows and base frames within 1e-12, the
    same couplings), and their energies equal the hand-written hand's at every input, pose and stencil point
    (measured: identical, difference 0; 1e-12 asserted)."""
    hand, ref = written
    imp = _import(_xml(tmp_path))
    assert imp.n_actuators == 4 and [f.n_actuators for f in imp.fingers] == [1, 1, 2]
    for fa, fb in zip(hand.fingers, imp.fingers):
        assert fb.coupling == fa.coupling
        np.testing.assert_allclose(fb.base, fa.base, atol=1e-12)
        assert fb.link_radius == fa.link_radius
        for ja, jb in zip(fa.joints, fb.joints):
            np.testing.assert_allclose([jb.a, jb.alpha, jb.d, jb.theta], [ja.a, ja.alpha, ja.d, ja.theta],
                                       atol=1e-12)
            assert jb.range == ja.range
    # the tendon joints carry the tendon's largest torque T r (unused by the energy); the spread its servo's
    assert [j.torque for j in imp.fingers[2].joints] == pytest.approx([0.5, 1.6 * 0.09, 1.6 * 0.06])
    assert imp.palm == pytest.approx(hand.palm)
    _same_field(ref, _field(imp))


def test_imported_tendon_finger_follows_mj_kinematics(tmp_path):
    """The DH form's joint origins and fingertips equal MuJoCo's xanchor and capsule ends at 100 random
    configurations within 1e-12 (the palm frame is the hand frame here)."""
    from cagekit.spatial.fk import finger_points

    p = _xml(tmp_path)
    hand = _import(p)
    m = mujoco.MjModel.from_xml_path(str(p))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    names = [["f1p", "f1d"], ["f2p", "f2d"], ["f3s", "f3p", "f3d"]]
    worst = 0.0
    for _ in range(100):
        d.qpos[:] = rng.uniform(m.jnt_range[:, 0], m.jnt_range[:, 1])
        mujoco.mj_kinematics(m, d)
        for f, js in zip(hand.fingers, names):
            jid = [m.joint(n).id for n in js]
            pts = finger_points(f, d.qpos[[m.joint(n).qposadr[0] for n in js]])
            mine = pts[::2]  # frame origins 0..n: the joint anchors, then the fingertip
            g = m.body(js[-1]).geomadr[0]  # the fingertip: the far end of the last capsule
            ends = [d.geom_xpos[g] + s * d.geom_xmat[g].reshape(3, 3)[:, 2] * m.geom_size[g, 1] for s in (1, -1)]
            tip = min(ends, key=lambda e: np.abs(e - mine[-1]).max())
            ref = np.vstack([d.xanchor[jid], tip])
            worst = max(worst, float(np.abs(mine - ref).max()))
    assert worst < 1e-12, worst


def test_import_cli_round_trip(tmp_path, capsys, written):
    """``cagekit import mjcf FILE --out HAND.yaml``: the file loads as the imported hand, with the written
    hand's field."""
    from cagekit.cli.main import main
    from cagekit.spatial.handfile import load_spatial_hand

    out = tmp_path / "h.yaml"
    assert main(["import", "mjcf", str(_xml(tmp_path)), "--out", str(out)]) == 0
    assert "4 actuators" in capsys.readouterr().out
    back = load_spatial_hand(str(out))
    imp = _import(tmp_path / "t.xml")
    assert all(fa == fb for fa, fb in zip(back.fingers, imp.fingers)) and len(back.fingers) == 3
    _same_field(written[1], _field(back))


def test_unit_scales_lengths_keeps_pulleys_and_tension(tmp_path):
    """--unit 0.5: DH lengths and radii in units of 0.5 m; pulley radii, stiffness and tension keep the file's."""
    m = _import(_xml(tmp_path))
    u = _import(tmp_path / "t.xml", unit=0.5)
    assert u.fingers[0].joints[0].a == pytest.approx(1.2) and u.fingers[0].link_radius == pytest.approx(0.12)
    assert u.fingers[2].joints[0].d == pytest.approx(0.1)
    assert [f.coupling for f in u.fingers] == [f.coupling for f in m.fingers]


def test_unlimited_tendon_actuator_default_tension(tmp_path):
    """Without a force limit: cagekit's default tension (2 x the largest free-swing tension) and a warning."""
    from cagekit.kinematics.tendon import default_tension
    from cagekit.spatial.importers import import_model
    from cagekit.spatial.importers.tree import ModelImportWarning

    p = _xml(tmp_path, M1="")
    with pytest.warns(ModelImportWarning, match="m1 drives the fixed tendon t1 .* no force limit; tendon tension"):
        d = import_model(str(p), "mjcf")
    assert d["fingers"][0]["coupling"]["tension"] == pytest.approx(
        default_tension((0.1, 0.07), (0.03, 0.02), (1.2, 0.9)))


def test_different_link_radii_take_the_largest(tmp_path):
    from cagekit.spatial.importers import import_model
    from cagekit.spatial.importers.tree import ModelImportWarning

    p = _xml(tmp_path, F1TIP='0 0 0 0 0 0.4" size="0.08')
    with pytest.warns(ModelImportWarning, match="one link radius; its links' radii 0.06, 0.08 become the largest"):
        d = import_model(str(p), "mjcf")
    assert d["fingers"][0]["link_radius"] == pytest.approx(0.08)


BAD = [
    # a tendon over two fingers that no equality joins
    ({"T1": '<joint joint="f1p" coef="0.1"/><joint joint="f2d" coef="0.07"/>'},
     "drives the fixed tendon t1 over joints f1p, f2d: it spans fingers f1d, f2d"),
    ({"T1": '<joint joint="f3s" coef="0.1"/><joint joint="f3p" coef="0.1"/><joint joint="f3d" coef="0.07"/>'},
     "over joints f3s, f3p, f3d: cagekit's tendon model closes two joints .* not 3"),
    ({"T1": '<joint joint="f3s" coef="0.1"/><joint joint="f3p" coef="0.07"/>'},
     "over joints f3s, f3p: cagekit's tendon closes a finger's last two joints \\(f3p, f3d\\)"),
    ({"F1D": ""}, "over joints f1p, f1d: joint f1d has no spring \\(stiffness 0\\)"),
    ({"F1P": ' springref="0.2"'}, "joint f1p's spring rests at 0.2 \\(springref\\), not at its open stop 0"),
    ({"T1": '<joint joint="f1p" coef="0.1"/><joint joint="f1d" coef="-0.07"/>'},
     "its coefficients \\(0.1, -0.07\\) differ in sign"),
    ({"M1": 'forcelimited="true" forcerange="-2 0"'}, "never pulls the joints closed"),
    ({"F1TIP": "0 0 0 0 0.03 0.4"},
     "DH chains with straight links, and the link from joint f1d to the fingertip bends \\(0.03 along"),
]


@pytest.mark.parametrize("over, match", BAD)
def test_bad_tendons_refused(tmp_path, over, match):
    with pytest.raises(UserError, match=match):
        _import(_xml(tmp_path, **over))


def test_bad_tendon_cli_exits_2_one_line(tmp_path, capsys):
    from cagekit.cli.main import main

    for k, (over, match) in enumerate(BAD[:4]):
        p = _xml(tmp_path, f"b{k}.xml", **over)
        rc = main(["import", "mjcf", str(p), "--out", str(tmp_path / "h.yaml")])
        err = capsys.readouterr().err.strip().splitlines()
        err = [e for e in err if not e.startswith("cagekit: warning:")]
        assert rc == 2 and len(err) == 1 and err[0].startswith("cagekit: error:"), err
        assert "fixed tendon t1" in err[0]


def test_anchor_off_the_common_normal_refused(tmp_path):
    p = tmp_path / "off.xml"
    p.write_text(TENDON_XML.format(**GOOD).replace('<body name="f1d" pos="0 0 0.6">',
                                                   '<body name="f1d" pos="0 0.02 0.6">'))
    with pytest.raises(UserError, match="joint f1d's anchor lies 0.02 off the common normal"):
        _import(p)


# --- transmissions and tendon equalities -----------------------------------------------------------------
TWO_JOINT = """<mujoco><compiler angle="radian"/><worldbody><body name="palm"><geom type="box" size="0.05 0.05 0.01"/>
  <body name="p" pos="0.03 0 0.01"><joint name="a" axis="0 1 0" range="0 1.5" {REFA}/>
    <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.01"/>
    <body name="d" pos="0 0 0.05"><joint name="b" axis="0 1 0" range="-1 1.2" {REFB}/>
      <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.008"/></body></body></body></worldbody>
  {REST}</mujoco>"""


def _two(tmp_path, rest, refa="", refb=""):
    p = tmp_path / "two.xml"
    p.write_text(TWO_JOINT.format(REST=rest, REFA=refa, REFB=refb))
    return p


def _residual(p, follows, qa):
    """MuJoCo's own residual of its equality constraint at q_b = offset + ratio q_a."""
    m = mujoco.MjModel.from_xml_path(str(p))
    d = mujoco.MjData(m)
    _, r, c = follows
    d.qpos[:] = (qa, c + r * qa)
    mujoco.mj_forward(m, d)
    rows = [i for i in range(d.nefc) if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY]
    return float(np.abs(d.efc_pos[rows]).max())


def test_tendon_equality_is_a_follows_coupling(tmp_path):
    """<equality><tendon tendon1="t" polycoef="0.01 ..."/> over t = a - 2 b holds a - 2 b = 0.01: b follows a
    (ratio 0.5, offset -0.005); MuJoCo's constraint residual there is 0 (< 1e-12), including joint refs."""
    rest = ('<tendon><fixed name="t"><joint joint="a" coef="1"/><joint joint="b" coef="-2"/></fixed></tendon>'
            '<equality><tendon tendon1="t" polycoef="0.01 0 0 0 0"/></equality>'
            '<actuator><position joint="a" kp="1" forcelimited="true" forcerange="-3 3"/></actuator>')
    p = _two(tmp_path, rest)
    f = _import(p).fingers[0]
    assert f.n_joints == 1 and f.joints[1].follows == pytest.approx((0, 0.5, -0.005))
    for qa in (0.2, 0.9):
        assert _residual(p, f.joints[1].follows, qa) < 1e-12
    p = _two(tmp_path, rest, refa='ref="0.3"', refb='ref="0.1"')  # the references are at qpos0
    f = _import(p).fingers[0]
    assert f.joints[1].follows == pytest.approx((0, 0.5, -0.005 - 0.15 + 0.1))
    for qa in (0.2, 0.9):
        assert _residual(p, f.joints[1].follows, qa) < 1e-12


def test_joint_equality_with_refs(tmp_path):
    """A joint equality's references are qpos0 (the joints' ref): q_b - 0.1 = 0.05 + 0.5 (q_a - 0.3)."""
    p = _two(tmp_path, '<equality><joint joint1="b" joint2="a" polycoef="0.05 0.5 0 0 0"/></equality>',
             refa='ref="0.3"', refb='ref="0.1"')
    f = _import(p).fingers[0]
    assert f.joints[1].follows == pytest.approx((0, 0.5, 0.1 + 0.05 - 0.15))
    assert _residual(p, f.joints[1].follows, 0.7) < 1e-12


def test_tendon_transmissions(tmp_path):
    """A tendon over one joint, or over a joint and its follower, drives that coordinate: torque |gear| x
    |dL/dq| x the largest |force|."""
    one = ('<tendon><fixed name="t"><joint joint="a" coef="0.5"/></fixed></tendon><actuator><position '
           'tendon="t" kp="1" gear="2" forcelimited="true" forcerange="-1 1"/></actuator>')
    h = _import(_two(tmp_path, one))
    assert h.fingers[0].joints[0].torque == pytest.approx(1.0) and h.n_actuators == 2
    pair = ('<tendon><fixed name="t"><joint joint="a" coef="0.1"/><joint joint="b" coef="0.2"/></fixed></tendon>'
            '<equality><joint joint1="b" joint2="a" polycoef="0 0.5 0 0 0"/></equality>'
            '<actuator><position tendon="t" kp="1" forcelimited="true" forcerange="-3 3"/></actuator>')
    f = _import(_two(tmp_path, pair)).fingers[0]
    assert f.n_joints == 1 and f.joints[0].torque == pytest.approx(3 * (0.1 + 0.2 * 0.5))


def test_tendon_refusals_two_joint(tmp_path):
    held = ('<tendon><fixed name="t"><joint joint="a" coef="1"/><joint joint="b" coef="-2"/></fixed></tendon>'
            '<equality><tendon name="e" tendon1="t"/></equality><actuator><position tendon="t" kp="1"/></actuator>')
    with pytest.raises(UserError, match="drives the fixed tendon t, whose length the equality e holds"):
        _import(_two(tmp_path, held))
    three = ('<tendon><fixed name="t"><joint joint="a" coef="1"/></fixed></tendon>'
             '<equality><tendon tendon1="t"/></equality>')
    with pytest.raises(UserError, match="the tendon equality of t holds joint a"):
        _import(_two(tmp_path, three))
    spatial = ('<tendon><spatial name="s"><site site="s1"/><site site="s2"/></spatial></tendon>'
               '<actuator><position tendon="s" kp="1"/></actuator>')
    p = tmp_path / "sp.xml"
    p.write_text(TWO_JOINT.format(REST=spatial, REFA="", REFB="").replace(
        '<geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.01"/>',
        '<geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.01"/><site name="s1"/>').replace(
        '<geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.008"/>',
        '<geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.008"/><site name="s2" pos="0 0 0.03"/>'))
    with pytest.raises(UserError, match="drives the spatial tendon s"):
        _import(p)


ROBOTIQ = (__import__("pathlib").Path(__file__).resolve().parents[2] / ".." / "shared" / "hands" / "robotiq_2f85" /
           "2f85.xml").resolve()


@pytest.mark.skipif(not ROBOTIQ.is_file(), reason=f"public hand models not found: {ROBOTIQ}")
def test_robotiq_tendon(tmp_path):
    """The Menagerie 2F-85 is refused for its closed loops (the four-bar linkages), the real reason.  Its fixed
    tendon 'split' (0.5 q_right_driver + 0.5 q_left_driver), on drivers that its joint equality makes one shared
    input, is a transmission: with the connect equalities deleted (a copy in tmp_path), each driver gets
    |gear 1 x 0.5| x 5 N = 2.5 N m."""
    from cagekit.spatial.importers import import_model

    with pytest.raises(UserError, match="closed kinematic loop"):
        _import(ROBOTIQ)
    spec = mujoco.MjSpec.from_file(str(ROBOTIQ))
    for e in list(spec.equalities):
        if e.type == mujoco.mjtEq.mjEQ_CONNECT:
            spec.delete(e)
    for g in list(spec.geoms):
        if g.type == mujoco.mjtGeom.mjGEOM_MESH:
            spec.delete(g)
    for m in list(spec.meshes):
        spec.delete(m)
    p = tmp_path / "2f85_open.xml"
    p.write_text(spec.to_xml())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = import_model(str(p), "mjcf")
    torques = {j["name"]: j["torque"] for f in d["fingers"] for j in f["joints"]}
    assert torques["right_driver_joint"] == pytest.approx(2.5) and torques["left_driver_joint"] == pytest.approx(2.5)
    assert len(d["shared_inputs"]) == 1


# --- joint names of the DH tendon fingers (hand-file key joint_names) -------------------------------------------
def _mj_finger_joints(m, leaf: str) -> list:
    """MuJoCo's joint names on the body chain from the palm to body ``leaf``, read from the compiled model."""
    names, b = [], m.body(leaf).id
    while b > 0:
        adr, n = m.body_jntadr[b], m.body_jntnum[b]
        names = [m.joint(i).name for i in range(adr, adr + n)] + names
        b = m.body_parentid[b]
    return names


def test_imported_tendon_fingers_keep_the_mjcf_joint_names(tmp_path):
    """The DH tendon fingers' ``joint_names`` are MuJoCo's joint names of the finger (read with mujoco's own
    parser), base to tip, and the general-chain form of the finger (the MJCF export's) carries them."""
    from dataclasses import replace

    from cagekit.spatial.chain import dh_as_chain

    p = _xml(tmp_path)
    hand = _import(p)
    m = mujoco.MjModel.from_xml_path(str(p))
    assert [f.coupling is not None for f in hand.fingers] == [True, True, True]  # all DH tendon fingers
    for f in hand.fingers:
        mj = _mj_finger_joints(m, f.name)
        assert list(f.joint_names) == mj and len(mj) == f.n_joints
        assert [j.name for j in dh_as_chain(replace(f, coupling=None)).joints] == mj
    assert [list(f.joint_names) for f in hand.fingers] == [["f1p", "f1d"], ["f2p", "f2d"], ["f3s", "f3p", "f3d"]]


def test_joint_names_round_trip_through_the_yaml(tmp_path, written):
    """``cagekit import mjcf`` writes ``joint_names`` into the hand file and loading it keeps them; a hand file
    without the key loads unnamed (None) and its model dict has no such key, as before."""
    import yaml

    from cagekit.cli.main import main
    from cagekit.spatial.handfile import load_spatial_hand, spatial_hand_from_dict

    out = tmp_path / "h.yaml"
    p = _xml(tmp_path)
    assert main(["import", "mjcf", str(p), "--out", str(out)]) == 0
    text = yaml.safe_load(out.read_text())
    m = mujoco.MjModel.from_xml_path(str(p))
    back = load_spatial_hand(str(out))
    for fd, f in zip(text["fingers"], back.fingers):
        assert fd["joint_names"] == list(f.joint_names) == _mj_finger_joints(m, f.name)
    again = spatial_hand_from_dict(yaml.safe_load(yaml.safe_dump(text)), source="<again>")
    assert [f.joint_names for f in again.fingers] == [f.joint_names for f in back.fingers]
    assert all(fa == fb for fa, fb in zip(again.fingers, back.fingers))
    hand = written[0]
    assert all(f.joint_names is None and "joint_names" not in f.to_dict() for f in hand.fingers)


def test_spatial_finger_joint_names_field():
    """``SpatialFinger.joint_names``: optional (default None), stored as a tuple, frozen, checked (one distinct
    non-empty string per joint), part of the finger's equality."""
    import dataclasses

    from cagekit.spatial.model import DHJoint, SpatialFinger

    js = (DHJoint.revolute(0.6), DHJoint.revolute(0.4))
    f = SpatialFinger(js, joint_names=["p", "d"])
    assert f.joint_names == ("p", "d") and SpatialFinger(js).joint_names is None
    assert f != SpatialFinger(js) and f == SpatialFinger(js, joint_names=("p", "d"))
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.joint_names = ("a", "b")
    for bad in (("p",), ("p", "p"), ("p", ""), ("p", 1)):
        with pytest.raises(ValueError, match="joint_names must be 2 distinct non-empty strings"):
            SpatialFinger(js, joint_names=bad)


BAD_NAMES = [
    (["f1p"], ": has 1 name\\(s\\) for the finger's 2 joint\\(s\\)"),
    (["f1p", "f1d", "x"], ": has 3 name\\(s\\) for the finger's 2 joint\\(s\\)"),
    (["f1p", "f1p"], ": repeats 'f1p': each joint needs a name of its own"),
    (["f1p", 3], "\\[1\\]: must be a non-empty string \\(a joint name\\), got 3"),
    (["", "f1d"], "\\[0\\]: must be a non-empty string"),
    ("f1p f1d", ": must be a list of 2 distinct non-empty strings"),
]


@pytest.mark.parametrize("names, match", BAD_NAMES)
def test_bad_joint_names_refused(names, match):
    import yaml

    from cagekit.spatial.handfile import spatial_hand_from_dict

    d = yaml.safe_load(TENDON_YAML)
    d["fingers"][0]["joint_names"] = names
    with pytest.raises(UserError, match=f"^bad.yaml: fingers\\[0\\]\\.joint_names{match}") as e:
        spatial_hand_from_dict(d, source="bad.yaml")
    assert e.value.field.startswith("fingers[0].joint_names") and "distinct non-empty strings" in str(e.value)


def test_bad_joint_names_cli_exits_2_one_line(tmp_path, capsys):
    import yaml

    from cagekit.cli.main import main

    for k, (names, _) in enumerate(BAD_NAMES[:4]):
        d = yaml.safe_load(TENDON_YAML)
        d["fingers"][1]["joint_names"] = names
        p = tmp_path / f"bad{k}.yaml"
        p.write_text(yaml.safe_dump(d))
        rc = main(["export", "mjcf", str(p), "--object", "cube:side=0.3", "--out", str(tmp_path / "h.xml")])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1 and err[0].startswith("cagekit: error:"), err
        assert "fingers[1].joint_names" in err[0]
    assert not (tmp_path / "h.xml").exists()


def test_joint_names_on_a_general_chain_finger_refused():
    """A general-chain finger names its joints with each joint's ``name``; ``joint_names`` there is refused."""
    from cagekit.spatial.handfile import spatial_hand_from_dict

    chain = {"name": "c", "tip": [0, 0, 0.4], "joints": [
        {"type": "R", "name": "c1", "frame": {"origin": [0, 0, 0]}, "axis": [0, 1, 0], "range": [0, 1]},
        {"type": "R", "name": "c2", "frame": {"origin": [0, 0, 0.5]}, "axis": [0, 1, 0], "range": [0, 1]}]}
    d = {"kind": "spatial", "palm": [0.4, 0.3], "fingers": [chain]}
    assert [j.name for j in spatial_hand_from_dict(d).fingers[0].joints] == ["c1", "c2"]
    chain["joint_names"] = ["a", "b"]
    with pytest.raises(UserError, match="joint_names: applies to DH fingers; a general-chain finger .* 'name' key"):
        spatial_hand_from_dict(d, source="c.yaml")
