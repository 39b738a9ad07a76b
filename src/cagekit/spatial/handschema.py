"""The spatial form of the hand-file schema: a parsed spatial hand file (a dict) to a :class:`SpatialHand`.

The keys and their defaults are described in :mod:`cagekit.spatial.handfile` (reading files and the built-in
library); general-chain fingers in :mod:`cagekit.spatial.chainfile`; the planar form of the schema is
:mod:`cagekit.kinematics.handfile`, and the pieces both forms share (YAML reading, key checks, ranges,
couplings, messages naming the file, the field and what is allowed) are in :mod:`cagekit.kinematics.filefields`.
Model importers (:mod:`cagekit.spatial.importers`) build their hands through this module.
"""

from __future__ import annotations

import ast
import math
import operator
from typing import Any

import numpy as np

from cagekit.constants import DEFAULT_PINION_RADIUS
from cagekit.errors import UserError
from cagekit.kinematics.filefields import (COUPLING_KEYS, check_keys, coupling_of, flag, hand_name, joint_range,
                                          joint_type, nonnegative)
from cagekit.spatial.chainfile import chain_finger_from_dict, is_chain_finger
from cagekit.spatial.model import DHJoint, SpatialFinger, SpatialHand

__all__ = ["spatial_hand_from_dict"]

_HAND_KEYS = {"kind", "name", "description", "palm", "link_radius", "fingers", "source", "shared_inputs"}
_FINGER_KEYS = {"name", "base", "mirror", "joints", "coupling", "link_radius", "tip",  # tip: general chains
                "joint_names"}  # joint_names: DH fingers (a general chain names each joint with its own 'name')
_BASE_KEYS = {"origin", "x", "z"}
_JOINT_KEYS = {"type", "a", "alpha", "d", "theta", "range", "torque", "transmission", "pinion_radius", "collide"}
_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}


def _eval(node):
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id == "pi":
        return math.pi
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        v = _eval(node.operand)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_eval(node.left), _eval(node.right))
    raise ValueError("not allowed")


def _number(v: Any, source: str, field: str, *, positive: bool = False) -> float:
    if isinstance(v, str):
        try:
            x = _eval(ast.parse(v.strip(), mode="eval").body)
        except (SyntaxError, ValueError, ZeroDivisionError):
            raise UserError(f"must be a number or an expression of pi such as pi/2, got {v!r}", source=source,
                            field=field) from None
    elif isinstance(v, bool) or not isinstance(v, (int, float)):
        raise UserError(f"must be a number, got {v!r}", source=source, field=field)
    else:
        x = float(v)
    if not math.isfinite(x):
        raise UserError(f"must be finite, got {v!r}", source=source, field=field)
    if positive and x <= 0:
        raise UserError(f"must be > 0, got {v!r}", source=source, field=field)
    return x


def _vec(v: Any, n: int, source: str, field: str) -> np.ndarray:
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise UserError(f"must be a list of {n} numbers, got {v!r}", source=source, field=field)
    return np.array([_number(x, source, f"{field}[{i}]") for i, x in enumerate(v)])


def _base(d: Any, source: str, field: str) -> np.ndarray:
    d = check_keys(d, _BASE_KEYS, source, field)
    o = _vec(d.get("origin", [0, 0, 0]), 3, source, f"{field}.origin")
    x = _vec(d.get("x", [1, 0, 0]), 3, source, f"{field}.x")
    z = _vec(d.get("z", [0, 0, 1]), 3, source, f"{field}.z")
    nx, nz = np.linalg.norm(x), np.linalg.norm(z)
    if nx == 0 or nz == 0:
        raise UserError("base axes x and z must be non-zero vectors", source=source, field=field)
    x, z = x / nx, z / nz
    if abs(x @ z) > 1e-6:
        raise UserError(f"base axes x and z must be perpendicular (x . z = {x @ z:.3g})", source=source, field=field)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, o
    return T


def _joint(d: Any, idx: int, source: str, field: str) -> DHJoint:
    d = check_keys(d, _JOINT_KEYS, source, field)
    jt = joint_type(d, source, field)
    a = _number(d.get("a", 0.0), source, f"{field}.a")
    alpha = _number(d.get("alpha", 0.0), source, f"{field}.alpha")
    theta = _number(d.get("theta", 0.0), source, f"{field}.theta")
    torque = _number(d.get("torque", 1.0), source, f"{field}.torque", positive=True)
    if jt == "P":
        if "d" not in d:
            raise UserError("is required for a prismatic joint (its nominal slider length)", source=source,
                            field=f"{field}.d")
        dd = _number(d["d"], source, f"{field}.d", positive=True)
        default = (0.0, dd) if idx == 0 else (dd / 2, dd)
        r = _number(d.get("pinion_radius", DEFAULT_PINION_RADIUS), source, f"{field}.pinion_radius", positive=True)
        trans = _number(d.get("transmission", 1.0 / r), source, f"{field}.transmission", positive=True)
    else:
        if "pinion_radius" in d:
            raise UserError("'pinion_radius' applies to prismatic joints only", source=source, field=field)
        dd = _number(d.get("d", 0.0), source, f"{field}.d")
        default = (0.0, math.pi / 2)
        trans = _number(d.get("transmission", 1.0), source, f"{field}.transmission", positive=True)
    lo, hi = joint_range(d.get("range", list(default)), jt == "P", _number, source, field)
    return DHJoint(jt, a, alpha, dd, theta, (lo, hi), torque, trans, flag(d, "collide", True, source, field))


def _joint_names(v: Any, n: int, source: str, field: str) -> tuple[str, ...]:
    """A DH finger's ``joint_names``: one distinct non-empty string per joint, base to tip."""
    allowed = f"a list of {n} distinct non-empty strings, one name per joint, base to tip"
    if not isinstance(v, list):
        raise UserError(f"must be {allowed}, got {v!r}", source=source, field=field)
    if len(v) != n:
        raise UserError(f"has {len(v)} name(s) for the finger's {n} joint(s); allowed: {allowed}", source=source,
                        field=field)
    for k, x in enumerate(v):
        if not isinstance(x, str) or not x.strip():
            raise UserError(f"must be a non-empty string (a joint name), got {x!r}; allowed: {allowed}",
                            source=source, field=f"{field}[{k}]")
    dup = sorted({x for x in v if v.count(x) > 1})
    if dup:
        raise UserError(f"repeats {', '.join(map(repr, dup))}: each joint needs a name of its own; allowed: "
                        f"{allowed}", source=source, field=field)
    return tuple(v)


def _positive(v: Any, source: str, field: str) -> float:
    return _number(v, source, field, positive=True)


def _coupling(d: Any, joints, source: str, field: str):
    d = check_keys(d, COUPLING_KEYS, source, field)
    if len(joints) < 2 or any(j.type != "R" for j in joints[-2:]):
        raise UserError("a coupled finger's last two joints (proximal, distal) must be revolute", source=source,
                        field=field)
    vals = {}
    for key in ("pulley_radii", "stiffness"):
        if key not in d:
            raise UserError(f"is required: {key} = [proximal, distal]", source=source, field=f"{field}.{key}")
        v = d[key]
        if not isinstance(v, (list, tuple)) or len(v) != 2:
            raise UserError("must be [proximal, distal] (two numbers > 0)", source=source, field=f"{field}.{key}")
        vals[key] = tuple(_positive(x, source, f"{field}.{key}[{i}]") for i, x in enumerate(v))
    spans = tuple(j.range[1] - j.range[0] for j in joints[-2:])
    return coupling_of(d, vals["pulley_radii"], vals["stiffness"], spans, _positive, source, field)


_PLANAR_HAND_KEYS = {"finger", "palm_width"}


def _looks_planar(d: Any) -> bool:
    """A parsed file without ``kind: spatial`` that uses the planar hand-file keys."""
    if not isinstance(d, dict) or "kind" in d:
        return False
    if _PLANAR_HAND_KEYS & set(d):
        return True
    fl = d.get("fingers")
    if not isinstance(fl, list):
        return False
    for f in fl:
        if not isinstance(f, dict):
            continue
        if "side" in f:
            return True
        js = f.get("joints")
        if isinstance(js, list) and any(isinstance(j, dict) and "length" in j for j in js):
            return True
    return False


def spatial_hand_from_dict(d: Any, source: str = "<dict>") -> SpatialHand:
    """Validate a parsed spatial hand file and build the :class:`SpatialHand`."""
    if _looks_planar(d):
        raise UserError("this is a planar hand file (no 'kind: spatial'; it has planar keys such as finger, "
                        "palm_width, side or joint length); spatial hands need 'kind: spatial' and DH joints "
                        "(a, alpha, d, theta) with base frames, as in src/cagekit/spatial/hands/*.yaml (e.g. "
                        "spatial:t42f); planar hands work with 'cagekit energy', 'field', 'metric' and "
                        "'plot field'", source=source)
    d = check_keys(d, _HAND_KEYS, source, "")
    if d.get("kind", "spatial") != "spatial":
        raise UserError(f"must be 'spatial' for a spatial hand file, got {d.get('kind')!r}", source=source,
                        field="kind")
    name = hand_name(d, source)
    radius = nonnegative(d.get("link_radius", 0.0), _number, source, "link_radius")
    palm = tuple(float(v) for v in _vec(d.get("palm", [0.5, 0.5]), 2, source, "palm"))
    if not all(v > 0 for v in palm):
        raise UserError(f"palm half-extents [x, y] must both be > 0, got {list(palm)}", source=source, field="palm")
    fl = d.get("fingers")
    if not isinstance(fl, list) or not fl:
        raise UserError("must be a non-empty list of fingers", source=source, field="fingers")
    fingers = []
    for i, fd in enumerate(fl):
        field = f"fingers[{i}]"
        fd = check_keys(fd, _FINGER_KEYS, source, field)
        js = fd.get("joints")
        if not isinstance(js, list) or not js:
            raise UserError("must be a non-empty list of joints", source=source, field=f"{field}.joints")
        if is_chain_finger(fd):  # joints with frames and axes (cagekit.spatial.chainfile)
            if "joint_names" in fd:
                raise UserError("applies to DH fingers; a general-chain finger (joints with frame/axis) names each "
                                "joint with the joint's own 'name' key", source=source, field=f"{field}.joint_names")
            fingers.append(chain_finger_from_dict(fd, i, radius, source, _number, _vec, _base))
            continue
        joints = tuple(_joint(jd, k, source, f"{field}.joints[{k}]") for k, jd in enumerate(js))
        base = _base(fd.get("base", {}), source, f"{field}.base")
        if all(j.a == 0 and j.d == 0 for j in joints):
            raise UserError("every link of the finger has zero length (a = 0 and d = 0 on every joint): give at "
                            "least one joint a link length a != 0 or offset d != 0", source=source,
                            field=f"{field}.joints")
        mirror = flag(fd, "mirror", False, source, field)
        r = nonnegative(fd.get("link_radius", radius), _number, source, f"{field}.link_radius")
        coupling = _coupling(fd["coupling"], joints, source, f"{field}.coupling") if "coupling" in fd else None
        names = (_joint_names(fd["joint_names"], len(joints), source, f"{field}.joint_names")
                 if "joint_names" in fd else None)
        fingers.append(SpatialFinger(joints, base, mirror, r, coupling, str(fd.get("name", f"finger {i + 1}")),
                                     names))
    desc = d.get("description", "")
    shared = _shared_inputs(d.get("shared_inputs", []), fingers, source)
    return SpatialHand(name, tuple(fingers), palm, str(desc).strip(), source, shared)


def _shared_inputs(groups: Any, fingers, source: str) -> tuple:
    """``shared_inputs``: a list of groups, each a list of [finger index, joint index] pairs (0-based) driven
    by one actuator with one set point (e.g. the Model B's two spread joints on one servo)."""
    field = "shared_inputs"
    if not isinstance(groups, list):
        raise UserError(f"must be a list of groups of [finger, joint] index pairs, got {groups!r}", source=source,
                        field=field)
    out, seen = [], set()
    for g, group in enumerate(groups):
        where = f"{field}[{g}]"
        if not isinstance(group, list) or len(group) < 2:
            raise UserError(f"must list at least two [finger, joint] index pairs, got {group!r}", source=source,
                            field=where)
        pairs = []
        for pair in group:
            if (not isinstance(pair, list) or len(pair) != 2 or not all(isinstance(v, int) for v in pair)
                    or not 0 <= pair[0] < len(fingers)):
                raise UserError(f"each entry must be [finger index 0..{len(fingers) - 1}, joint index], got "
                                f"{pair!r}", source=source, field=where)
            k, j = pair
            f = fingers[k]
            if f.coupling is not None or not 0 <= j < f.n_joints:
                raise UserError(f"finger {k} has no independently actuated joint {j} (joints 0..{f.n_joints - 1}"
                                f"{'; tendon fingers cannot share inputs' if f.coupling is not None else ''})",
                                source=source, field=where)
            if k in seen or any(k == q for q, _ in pairs):
                raise UserError(f"finger {k} appears in more than one shared input (one per finger is supported)",
                                source=source, field=where)
            pairs.append((k, j))
        ranges = {tuple(float(v) for v in fingers[k].joints[j].range) for k, j in pairs}
        if len(ranges) != 1:
            raise UserError(f"joints driven by one actuator need the same range, got {sorted(ranges)}", source=source,
                            field=where)
        seen.update(k for k, _ in pairs)
        out.append(tuple(pairs))
    return tuple(out)
