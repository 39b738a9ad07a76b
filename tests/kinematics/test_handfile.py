"""Hand files: the issue's example, shorthands, built-ins and validation errors."""

from __future__ import annotations

import math

import pytest
from numpy.testing import assert_allclose

from cagekit.errors import UserError
from cagekit.kinematics import Hand, builtin_hands, load_hand
from cagekit.kinematics.handfile import hand_from_dict
from tests.common import EXAMPLE_HAND_YAML

PI = math.pi


def _write(tmp_path, text, name="hand.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_issue_example_hand(tmp_path):
    path = _write(tmp_path, EXAMPLE_HAND_YAML)
    h = load_hand(path)
    assert isinstance(h, Hand) and h.name == "example"
    assert len(h.fingers) == 1 and h.n_actuators == 2
    f = h.fingers[0]
    assert f.side == "right"
    assert_allclose(f.base, (0.25, 0.0), atol=0)
    assert [j.type for j in f.joints] == ["R", "R"]
    assert_allclose([j.length for j in f.joints], [0.6, 0.4], atol=0)
    assert_allclose([j.range for j in f.joints], [(0.0, 3.14159265), (0.0, 1.57079633)], atol=0)
    assert_allclose([j.torque for j in f.joints], [1.0, 1.0], atol=0)
    assert_allclose([j.transmission for j in f.joints], [1.0, 1.0], atol=0)  # default for R joints
    # Same hand from a str path.
    assert load_hand(str(path)) == h


def test_left_side_and_defaults(tmp_path):
    text = """\
name: mixed
fingers:
  - side: left
    base: [-0.2, 0.0]
    joints:
      - {type: P, length: 0.2, angle: 0.5}
      - {type: R, length: 0.5}
      - {type: R, length: 0.3, torque: 2}
      - {type: P, length: 0.4, pinion_radius: 0.1}
"""
    f = load_hand(_write(tmp_path, text)).fingers[0]
    assert f.side == "left"
    # Defaults of SPEC section 1: proximal P [0, l], first R [0, pi], later R [0, pi/2], P [l/2, l].
    assert_allclose([j.range for j in f.joints], [(0.0, 0.2), (0.0, PI), (0.0, PI / 2), (0.2, 0.4)], atol=0)
    assert_allclose([j.transmission for j in f.joints], [1 / 0.15, 1.0, 1.0, 1 / 0.1], rtol=1e-15)
    assert_allclose([j.torque for j in f.joints], [1.0, 1.0, 2.0, 1.0], atol=0)
    assert_allclose(f.joints[0].angle, 0.5, atol=0)


def test_palm_width_shorthand(tmp_path):
    text = """\
name: sym
palm_width: 0.6
finger:
  joints:
    - {type: R, length: 0.5}
    - {type: R, length: 0.2}
"""
    h = load_hand(_write(tmp_path, text))
    assert [f.side for f in h.fingers] == ["right", "left"]
    assert_allclose([f.base for f in h.fingers], [(0.3, 0.0), (-0.3, 0.0)], atol=0)
    assert h.fingers[1] == h.fingers[0].mirrored()
    assert_allclose(h.palm_width, 0.6, atol=0)


def test_builtin_t42f():
    assert "t42f" in builtin_hands()
    h = load_hand("builtin:t42f")
    assert h.name == "t42f" and len(h.fingers) == 2
    right, left = h.fingers
    assert (right.side, left.side) == ("right", "left")
    assert_allclose([right.base, left.base], [(0.25, 0.0), (-0.25, 0.0)], atol=0)
    # Links 0.63 and 0.37 of the finger length; ranges [0, pi] and [0, pi/2]; unit torques.
    assert_allclose([j.length for j in right.joints], [0.63, 0.37], atol=0)
    assert_allclose([j.range for j in right.joints], [(0, PI), (0, PI / 2)], atol=1e-15)
    assert_allclose(h.u_max, 2 * (PI + PI / 2), rtol=1e-14)


def test_to_dict_round_trip(hand_t42f):
    assert hand_from_dict(hand_t42f.to_dict()) == hand_t42f


# --- validation errors -------------------------------------------------------------------------
GOOD_JOINT_1 = "{type: R, length: 0.6, range: [0.0, 3.14159265], torque: 1.0}"
GOOD_JOINT_2 = "{type: R, length: 0.4, range: [0.0, 1.57079633], torque: 1.0}"


def _hand(j1=GOOD_JOINT_1, j2=GOOD_JOINT_2, finger_extra="", top_extra=""):
    return f"""\
name: example
{top_extra}fingers:
  - side: right
    base: [0.25, 0.0]
{finger_extra}    joints:
      - {j1}
      - {j2}
"""


@pytest.mark.parametrize("text,field,allowed", [
    (_hand(j2="{type: R, range: [0.0, 1.5], torque: 1.0}"), "fingers[0].joints[1].length", "required"),
    (_hand(j1="{type: Q, length: 0.6}"), "fingers[0].joints[0].type", "'R' (revolute) or 'P' (prismatic)"),
    (_hand(j1="{length: 0.6}"), "fingers[0].joints[0].type", "'R' (revolute) or 'P' (prismatic)"),
    (_hand(j1="{type: R, length: 0.6, range: [1.0, 0.5]}"), "fingers[0].joints[0].range", "lo < hi"),
    (_hand(j1="{type: R, length: 0.6, range: [0.5, 0.5]}"), "fingers[0].joints[0].range", "lo < hi"),
    (_hand(j1="{type: R, length: 0.6, range: [0.5]}"), "fingers[0].joints[0].range", "[lo, hi]"),
    (_hand(j1="{type: R, length: 0.6, range: [0, .inf]}"), "fingers[0].joints[0].range[1]", "finite"),
    (_hand(j1="{type: R, length: 0.6, torque: .nan}"), "fingers[0].joints[0].torque", "finite"),
    (_hand(j1="{type: R, length: 0.6, torque: -1}"), "fingers[0].joints[0].torque", "> 0"),
    (_hand(j1="{type: R, length: 0.6, torque: strong}"), "fingers[0].joints[0].torque", "number"),
    (_hand(j1="{type: R, length: 0}"), "fingers[0].joints[0].length", "> 0"),
    (_hand(j1="{type: R, length: true}"), "fingers[0].joints[0].length", "number"),
    (_hand(j2="{type: R, lenght: 0.4}"), "fingers[0].joints[1]", "unknown key(s) lenght; allowed: angle, length,"),
    (_hand(j1="{type: R, length: 0.6, angle: 0.3}"), "fingers[0].joints[0]", "prismatic joints only"),
    (_hand(j1="{type: P, length: 0.6, range: [-0.1, 0.3]}"), "fingers[0].joints[0].range", "cannot be negative"),
    (_hand(j1="{type: P, length: 0.6, pinion_radius: 0}"), "fingers[0].joints[0].pinion_radius", "> 0"),
    (_hand(finger_extra="    palm: 3\n"), "fingers[0]", "unknown key(s) palm; allowed: base,"),
    (_hand(top_extra="colour: red\n"), "(top level)", "unknown key(s) colour; allowed: description, finger, fingers"),
    (_hand().replace("side: right", "side: middle"), "fingers[0].side", "'right' or 'left'"),
    (_hand().replace("    base: [0.25, 0.0]\n", ""), "fingers[0].base", "required"),
    (_hand().replace("[0.25, 0.0]", "[0.25]"), "fingers[0].base", "[x, y]"),
    ("name: x\nfingers: []\n", "fingers", "non-empty list"),
    ("name: x\nfingers:\n  - {side: right, base: [0, 0], joints: []}\n", "fingers[0].joints", "non-empty list"),
    ("name: x\nfinger: {joints: [{type: R, length: 1}]}\n", "palm_width", "required"),
    ("name: x\n", "fingers", "either 'fingers'"),
    ("- just\n- a list\n", "(top level)", "mapping"),
])
def test_validation_error_names_file_and_field(tmp_path, text, field, allowed):
    path = _write(tmp_path, text)
    with pytest.raises(UserError) as exc:
        load_hand(path)
    err = exc.value
    assert err.source == str(path)
    assert err.field == field
    msg = str(err)
    assert msg.startswith(f"{path}: {field}: ")
    assert allowed in msg


def test_bad_yaml_names_file_and_line(tmp_path):
    path = _write(tmp_path, "name: x\nfingers: [\n  {side: right\n")
    with pytest.raises(UserError) as exc:
        load_hand(path)
    assert exc.value.source == str(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: invalid YAML at line ")


def test_missing_file_names_file(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(UserError) as exc:
        load_hand(path)
    assert exc.value.source == str(path)
    msg = str(exc.value)
    assert "not found" in msg and "builtin:NAME" in msg and "t42f" in msg  # says what is allowed


def test_unknown_builtin_lists_builtins():
    with pytest.raises(UserError) as exc:
        load_hand("builtin:nope")
    assert exc.value.source == "builtin:nope"
    assert "t42f" in str(exc.value)


def test_user_error_is_value_error():
    # The CLI catches UserError; library users may catch ValueError.
    assert issubclass(UserError, ValueError)


def test_yaml_12_floats():
    from cagekit.kinematics.filefields import load_yaml

    d = load_yaml("a: 1e-3\nb: [0, 1e-12]\nc: 1E5\nd: -2e+4\ne: 2.5e3\nf: 1.5\ng: 3\n"
                  "s1: pi/2\ns2: '1e-3'\ns3: 1e\ns4: e5\ns5: R\n")
    assert d["a"] == 0.001 and d["b"] == [0, 1e-12] and d["c"] == 1e5 and d["d"] == -2e4 and d["e"] == 2500.0
    assert d["f"] == 1.5 and d["g"] == 3 and isinstance(d["g"], int)
    assert [d[k] for k in ("s1", "s2", "s3", "s4", "s5")] == ["pi/2", "1e-3", "1e", "e5", "R"]
    import yaml

    assert yaml.safe_load("a: 1e-3")["a"] == "1e-3"  # the global SafeLoader is left alone


def test_hand_file_reads_exponent_numbers(tmp_path):
    p = tmp_path / "h.yaml"
    p.write_text("name: e\npalm_width: 0.5\nfinger:\n  joints:\n    - {type: R, length: 1e-3, range: [0, 1e-12]}\n"
                 "    - {type: R, length: 1e-3}\n  coupling: {pulley_radii: [1e-1, 7.5e-2], stiffness: [1e-2, 1e-2]}\n")
    h = load_hand(str(p))
    assert h.fingers[0].joints[0].length == 1e-3 and h.fingers[0].joints[0].range == (0.0, 1e-12)
    assert h.fingers[0].coupling.stiffness == (0.01, 0.01)


def test_revolute_range_at_most_one_turn(tmp_path):
    base = "name: r\nfingers:\n  - base: [0.25, 0]\n    joints:\n      - {type: R, length: 1, range: [%s]}\n"
    p = tmp_path / "r.yaml"
    p.write_text(base % "0, 100")
    with pytest.raises(UserError, match="2\\*pi") as exc:
        load_hand(str(p))
    assert exc.value.field == "fingers[0].joints[0].range"
    p.write_text(base % "-3.141592653589793, 3.141592653589793")
    assert load_hand(str(p)).fingers[0].joints[0].range[1] == pytest.approx(math.pi)


def test_spatial_hands_rejected_with_a_pointer(tmp_path):
    with pytest.raises(UserError, match="spatial hand") as exc:
        load_hand("spatial:t42f")
    assert "rank spatial" in str(exc.value) and "not found" not in str(exc.value)
    p = tmp_path / "s.yaml"
    p.write_text("kind: spatial\nname: s\nfingers: []\n")
    with pytest.raises(UserError, match="spatial hand"):
        load_hand(str(p))
    with pytest.raises(UserError, match="kind"):
        hand_from_dict({"kind": "weird", "name": "x", "fingers": []})
    # kind: planar is accepted
    h = hand_from_dict({"kind": "planar", "palm_width": 0.5, "finger": {"joints": [{"type": "R", "length": 1}]}})
    assert len(h.fingers) == 2
