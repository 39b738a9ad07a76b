"""Hand files (YAML) and the built-in hands.

Two forms are accepted::

    name: example                 # explicit fingers
    fingers:
      - side: right               # right (default) or left = mirror image about the y axis
        base: [0.25, 0.0]         # joint 1 position in the hand frame (for either side: a left finger
                                  # opposite this one has base [-0.25, 0.0]; fingers on one base are warned about)
        joints:
          - {type: R, length: 0.6, range: [0.0, 3.14159265], torque: 1.0}
          - {type: R, length: 0.4, range: [0.0, 1.57079633], torque: 1.0}

    name: symmetric               # shorthand: one right finger at x = palm_width / 2, mirrored
    palm_width: 0.5
    finger:
      joints: [...]

Joint keys: ``type`` (R or P), ``length`` (from 1e-4 to 1e6 in the hand's length unit, see
:data:`LENGTH_RANGE`), ``range`` ([lo, hi], optional: defaults follow
the documentation (The model, Fingers, joints and set points): first revolute joint [0, pi], later revolute joints [0, pi/2], prismatic [l/2, l],
proximal prismatic [0, l]), ``torque`` (> 0, default 1), ``transmission`` (> 0, default 1 for R,
1 / pinion_radius for P), ``pinion_radius`` (P only, default 0.15) and ``angle`` (P only: phi, rad,
default 0).

A finger (explicit or shorthand) may declare a ``coupling`` section: it is then a tendon-driven,
under-actuated finger (docs: The model, Under-actuated fingers and passive caging) with exactly two revolute joints and one actuator, the
tendon, whose input is normalised to [0, 1] (see :mod:`cagekit.underactuated`)::

    finger:
      joints:
        - {type: R, length: 0.63}         # proximal, range [0, pi]
        - {type: R, length: 0.37}         # distal, range [0, pi/2] relative
      coupling:
        pulley_radii: [0.10, 0.075]       # r_p, r_d (> 0, length units)
        stiffness: [0.025, 0.025]         # k_p, k_d (> 0, torque per rad; springs at rest at the open stops)
        tension: 1.57                     # optional: the motor's largest tendon tension (> 0, force units);
                                          # default twice the largest free-swing tension (see
                                          # cagekit.kinematics.tendon.default_tension)

The joints' ``torque`` and ``transmission`` do not apply to a coupled finger (its only motor is the
tendon's) and are rejected there.

An optional ``units: {length: m, torque: N m}`` names the units of the file's lengths and torques (default:
normalised units, total finger length 1); it only labels figures (axes in metres, energies in N m x rad).

A revolute joint's ``range`` spans at most 2 pi.  An optional top-level ``kind: planar`` marks a planar
hand file; spatial hands (``spatial:NAME``, or files with ``kind: spatial``, see
:mod:`cagekit.spatial.handfile`) are rejected here with a message naming the commands that take them.
Numbers follow YAML 1.2 (``1e-3`` is a number; :class:`~cagekit.kinematics.filefields.HandFileLoader`).
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Any

from cagekit.constants import DEFAULT_PINION_RADIUS
from cagekit.errors import UserError
from cagekit.kinematics.filefields import (COUPLING_KEYS, check_keys, coupling_of, hand_name, joint_range, joint_type,
                                          read_hand_yaml)
from cagekit.kinematics.model import Finger, Hand, Joint

__all__ = ["load_hand", "hand_from_dict", "builtin_hands", "LENGTH_RANGE"]

#: Allowed link lengths (and pinion radii), in the hand's own length unit.  The engine's geometric
#: tolerances are absolute (:data:`cagekit.constants.TOL_CONTACT`, 1e-9), so much shorter links lose
#: accuracy (energies off by ~1 % at 1e-6, zero at 1e-9), and lengths near 1e300 overflow (squared
#: distances become inf, the energy silently 0).  The range covers hands in normalised units (~0.5),
#: metres (~0.06) and millimetres (~60); base coordinates may be at most ``LENGTH_RANGE[1]`` in size.
LENGTH_RANGE = (1e-4, 1e6)

_HAND_KEYS = {"kind", "name", "fingers", "finger", "palm_width", "description", "units"}
_FINGER_KEYS = {"side", "base", "joints", "coupling"}
_JOINT_KEYS = {"type", "length", "range", "torque", "transmission", "pinion_radius", "angle"}


def builtin_hands() -> list[str]:
    """Names of the hands shipped with cagekit (use as ``builtin:NAME``)."""
    files = resources.files("cagekit.kinematics") / "hands"
    return sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".yaml"))


def load_hand(ref: str | Path | Hand) -> Hand:
    """Load a hand from a YAML file path or a built-in name ``builtin:NAME``.

    Raises
    ------
    UserError
        Naming the file, the field and what is allowed.

    Examples
    --------
    >>> hand = load_hand("builtin:t42f")
    >>> hand.name, len(hand.fingers), hand.n_actuators
    ('t42f', 2, 4)
    >>> round(hand.u_max, 4)  # sum of tau_i K_i (hi_i - lo_i): the most energy the motors can store
    9.4248
    """
    if isinstance(ref, Hand):
        return ref
    ref = str(ref)
    if ref.startswith("spatial:"):
        raise UserError(_SPATIAL_HAND_MESSAGE, source=ref)
    return hand_from_dict(read_hand_yaml(ref, "builtin", "cagekit.kinematics", builtin_hands, "hand"), source=ref)


_SPATIAL_HAND_MESSAGE = ("this is a spatial hand; this command needs a planar hand (a planar YAML hand file or "
                         "builtin:NAME, e.g. builtin:t42f); spatial hands work with 'cagekit rank spatial', "
                         "'cagekit metric' and 'cagekit plot spatial'")


def _number(value: Any, source: str, field: str, *, positive: bool = False, allow_zero: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(f"must be a number, got {value!r}", source=source, field=field)
    v = float(value)
    if not math.isfinite(v):
        raise UserError(f"must be finite (no NaN or inf), got {value!r}", source=source, field=field)
    if positive and (v < 0 or (v == 0 and not allow_zero)):
        raise UserError(f"must be {'> 0' if not allow_zero else '>= 0'}, got {value!r}", source=source, field=field)
    return v


def _length(value: Any, source: str, field: str) -> float:
    """A length in :data:`LENGTH_RANGE` (a UserError stating the range otherwise)."""
    v = _number(value, source, field, positive=True, allow_zero=False)
    lo, hi = LENGTH_RANGE
    if not lo <= v <= hi:
        raise UserError(f"must be between {lo:g} and {hi:g} (in the hand's length unit; the engine's tolerances "
                        f"are absolute, so shorter links lose accuracy and far longer ones overflow), got {value!r}",
                        source=source, field=field)
    return v


def _joint(d: Any, idx: int, first_rev: bool, source: str, field: str) -> Joint:
    d = check_keys(d, _JOINT_KEYS, source, field)
    jtype = joint_type(d, source, field)
    if "length" not in d:
        raise UserError("is required (link length > 0)", source=source, field=f"{field}.length")
    length = _length(d["length"], source, f"{field}.length")
    torque = _number(d.get("torque", 1.0), source, f"{field}.torque", positive=True, allow_zero=False)
    if jtype == "R":
        if "angle" in d or "pinion_radius" in d:
            raise UserError("'angle' and 'pinion_radius' apply to prismatic joints only", source=source, field=field)
        default = (0.0, math.pi) if first_rev else (0.0, math.pi / 2)
        trans_default = 1.0
    else:
        default = (0.0, length) if idx == 0 else (length / 2, length)
        r = _length(d.get("pinion_radius", DEFAULT_PINION_RADIUS), source, f"{field}.pinion_radius")
        trans_default = 1.0 / r
    trans = _number(d.get("transmission", trans_default), source, f"{field}.transmission", positive=True,
                    allow_zero=False)
    lo, hi = joint_range(d.get("range", list(default)), jtype == "P", _number, source, field)
    angle = _number(d.get("angle", 0.0), source, f"{field}.angle") if jtype == "P" else 0.0
    return Joint(jtype, length, (lo, hi), torque, trans, angle)


def _finger(d: Any, source: str, field: str, side_default: str = "right", base_default=None) -> Finger:
    d = check_keys(d, _FINGER_KEYS, source, field)
    side = d.get("side", side_default)
    if side not in ("right", "left"):
        raise UserError(f"must be 'right' or 'left', got {side!r}", source=source, field=f"{field}.side")
    base = d.get("base", base_default)
    if base is None:
        raise UserError("is required: [x, y] of joint 1 in the hand frame", source=source, field=f"{field}.base")
    if not isinstance(base, (list, tuple)) or len(base) != 2:
        raise UserError(f"must be [x, y], got {base!r}", source=source, field=f"{field}.base")
    bx = _number(base[0], source, f"{field}.base[0]")
    by = _number(base[1], source, f"{field}.base[1]")
    for i, b in enumerate((bx, by)):
        if abs(b) > LENGTH_RANGE[1]:
            raise UserError(f"must be at most {LENGTH_RANGE[1]:g} in size (the hand's length unit), got {b!r}",
                            source=source, field=f"{field}.base[{i}]")
    joints = d.get("joints")
    if not isinstance(joints, list) or not joints:
        raise UserError("must be a non-empty list of joints", source=source, field=f"{field}.joints")
    out, seen_rev = [], False
    for i, jd in enumerate(joints):
        j = _joint(jd, i, not seen_rev, source, f"{field}.joints[{i}]")
        seen_rev = seen_rev or j.type == "R"
        out.append(j)
    coupling = None
    if "coupling" in d:
        coupling = _coupling(d["coupling"], joints, tuple(out), source, f"{field}.coupling")
    return Finger(tuple(out), (bx, by), side, coupling)


def _pair_of_positive(v: Any, source: str, field: str) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise UserError(f"must be [proximal, distal] (two numbers > 0), got {v!r}", source=source, field=field)
    return tuple(_positive(x, source, f"{field}[{i}]") for i, x in enumerate(v))


def _positive(value: Any, source: str, field: str) -> float:
    return _number(value, source, field, positive=True, allow_zero=False)


def _coupling(d: Any, raw_joints: list, joints: tuple, source: str, field: str):
    d = check_keys(d, COUPLING_KEYS, source, field)
    if len(joints) != 2 or any(j.type != "R" for j in joints):
        raise UserError("a coupled (tendon-driven) finger needs exactly two revolute joints (proximal, distal), "
                        f"got {''.join(j.type for j in joints)}", source=source, field=field)
    for i, jd in enumerate(raw_joints):
        bad = sorted(k for k in ("torque", "transmission") if k in jd)
        if bad:
            raise UserError(f"{', '.join(bad)} do(es) not apply to a joint of a coupled finger (its motor is the "
                            "tendon's: give coupling.tension)", source=source, field=field.rsplit(".", 1)[0]
                            + f".joints[{i}]")
    for key in ("pulley_radii", "stiffness"):
        if key not in d:
            raise UserError(f"is required: {key} = [proximal, distal]", source=source, field=f"{field}.{key}")
    radii = _pair_of_positive(d["pulley_radii"], source, f"{field}.pulley_radii")
    stiff = _pair_of_positive(d["stiffness"], source, f"{field}.stiffness")
    spans = (joints[0].range[1] - joints[0].range[0], joints[1].range[1] - joints[1].range[0])
    return coupling_of(d, radii, stiff, spans, _positive, source, field)


def hand_from_dict(d: Any, source: str = "<dict>") -> Hand:
    """Validate a parsed hand file and build the :class:`Hand`."""
    if isinstance(d, dict) and d.get("kind") == "spatial":
        raise UserError(_SPATIAL_HAND_MESSAGE + " (the file declares 'kind: spatial')", source=source)
    d = check_keys(d, _HAND_KEYS, source, "")
    if d.get("kind", "planar") != "planar":
        raise UserError(f"must be 'planar' (or left out) in a planar hand file, or 'spatial' for a spatial hand; "
                        f"got {d.get('kind')!r}", source=source, field="kind")
    name = hand_name(d, source)
    palm = d.get("palm_width")
    if palm is not None:
        palm = _number(palm, source, "palm_width", positive=True)
    if ("fingers" in d) == ("finger" in d):
        raise UserError("give either 'fingers' (a list) or 'finger' with 'palm_width' (a mirrored pair)",
                        source=source, field="fingers")
    if "finger" in d:
        if palm is None:
            raise UserError("is required with the 'finger' shorthand (the right finger sits at palm_width / 2)",
                            source=source, field="palm_width")
        fd = d["finger"]
        if isinstance(fd, dict) and ("side" in fd or "base" in fd):
            raise UserError("the 'finger' shorthand takes only 'joints' and 'coupling' (side and base follow from "
                            "palm_width)",
                            source=source, field="finger")
        right = _finger(fd, source, "finger", base_default=[palm / 2, 0.0])
        fingers = (right, right.mirrored())
    else:
        fl = d["fingers"]
        if not isinstance(fl, list) or not fl:
            raise UserError("must be a non-empty list of fingers", source=source, field="fingers")
        fingers = tuple(_finger(f, source, f"fingers[{i}]") for i, f in enumerate(fl))
        _warn_coinciding(fingers, source)
    return Hand(name, fingers, palm, source, units=_units(d.get("units"), source))


def _units(v: Any, source: str) -> tuple[str, str] | None:
    """The optional ``units: {length: m, torque: N m}`` of a hand file (figure labels only)."""
    if v is None:
        return None
    if not isinstance(v, dict) or set(v) != {"length", "torque"} or not all(
            isinstance(x, str) and x.strip() for x in v.values()):
        raise UserError(f"must be a mapping with the unit names of 'length' and 'torque', e.g. {{length: m, torque: "
                        f"N m}}; got {v!r}", source=source, field="units")
    return v["length"].strip(), v["torque"].strip()


def _warn_coinciding(fingers, source: str) -> None:
    """A :class:`~cagekit.errors.CagekitWarning` for each pair of fingers on the same base point.

    ``base`` is in the hand frame for both sides (``side: left`` mirrors the chain, not the base), so
    a left finger written with the right finger's base, e.g. ``base: [0.2, 0]`` for both, sits on the
    same pivot; with the same side and joints one finger lies exactly on the other.
    """
    import warnings

    from cagekit.errors import CagekitWarning

    scale = max(max(abs(c) for f in fingers for c in f.base), max(j.length for f in fingers for j in f.joints))
    for i in range(len(fingers)):
        for k in range(i + 1, len(fingers)):
            a, b = fingers[i], fingers[k]
            if math.hypot(a.base[0] - b.base[0], a.base[1] - b.base[1]) > 1e-9 * scale:
                continue
            where = f"fingers[{i}] and fingers[{k}] have the same base ({a.base[0]:g}, {a.base[1]:g})"
            if a.side == b.side and a.joints == b.joints and a.coupling == b.coupling:
                msg = f"{where}, side and joints: the two fingers coincide (one lies on the other)"
            else:
                msg = where + " (one pivot for two fingers)"
            if a.side != b.side:
                msg += ("; base is in the hand frame for both sides ('side: left' mirrors the chain, not the "
                        f"base): a left finger opposite the right one has base [{-a.base[0]:g}, {a.base[1]:g}], "
                        "or use the 'finger' + 'palm_width' shorthand")
            warnings.warn(f"{source}: {msg}", CagekitWarning, stacklevel=2)
