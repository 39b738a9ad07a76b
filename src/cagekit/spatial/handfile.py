"""Spatial hand files (YAML) and the built-in spatial hands (docs: The model, Spatial hands).

A spatial hand file, in the style of the planar ones::

    kind: spatial                 # marks a spatial hand file
    name: t42f
    description: ...
    palm: [0.35, 0.2]             # palm half-extents (x, y), both > 0 (for figures and the workspace)
    link_radius: 0.0              # capsule radius of every link (default 0: segments); per finger too
    fingers:
      - name: right
        base:                     # frame 0 of the DH chain (joint 1 turns about its z axis)
          origin: [0.25, 0.0, 0.0]
          x: [1, 0, 0]            # its x and z axes in the hand frame (y = z cross x)
          z: [0, -1, 0]
        mirror: false             # true: the mirror image (y -> -y) of the chain described
        joints:
          - {type: R, a: 0.63, alpha: 0, d: 0, theta: 0, range: [0, pi], torque: 1.0}
          - {type: R, a: 0.37, range: [0, pi/2]}
        coupling:                 # optional: the last two joints tendon-driven (cagekit.underactuated)
          pulley_radii: [0.10, 0.075]
          stiffness: [0.025, 0.025]
          tension: 1.57           # optional (default: twice the largest free-swing tension)

Numbers may be written as short expressions of ``pi`` (``pi/2``, ``-pi/6``, ``2*pi/3``).  Joint keys:
``type`` (R or P), ``a``, ``alpha``, ``d``, ``theta`` (DH, default 0; for a P joint ``d`` is the nominal
slider length and is required), ``range`` (default [0, pi/2] for R; [d/2, d] for P, [0, d] for a
proximal P), ``torque`` (> 0, default 1), ``transmission`` (> 0; default 1 for R, 1 / pinion_radius for
P), ``pinion_radius`` (P only, default 0.15), ``collide`` (default true; false for a link that is part of
the palm and never touches objects).  Built-in hands are named ``spatial:NAME``.
A finger may instead be written as a general chain (joints with a ``frame`` and an ``axis``, and a finger
``tip``; :mod:`cagekit.spatial.chainfile`), and ``mjcf:FILE.xml`` / ``urdf:FILE.urdf`` load model files
(:mod:`cagekit.spatial.importers`).

A finger needs at least one link of non-zero length (some joint with ``a`` or ``d`` not 0); a
revolute range spans at most 2 pi.  A file without ``kind: spatial`` that has the planar keys
(``finger``, ``palm_width``, or fingers with ``side`` or joints with ``length``) is reported as a
planar hand file.  Numbers follow YAML 1.2 (``1e-3`` is a number).
"""

from __future__ import annotations

import ast
import math
import operator
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cagekit.constants import DEFAULT_PINION_RADIUS
from cagekit.errors import UserError
from cagekit.kinematics.filefields import check_keys, joint_range, load_yaml, read_hand_yaml
from cagekit.kinematics.model import Coupling
from cagekit.spatial.chainfile import chain_finger_from_dict, is_chain_finger
from cagekit.spatial.model import DHJoint, SpatialFinger, SpatialHand

__all__ = ["load_spatial_hand", "spatial_hand_from_dict", "builtin_spatial_hands", "is_spatial_ref"]

_HAND_KEYS = {"kind", "name", "description", "palm", "link_radius", "fingers", "source", "shared_inputs"}
_FINGER_KEYS = {"name", "base", "mirror", "joints", "coupling", "link_radius", "tip"}  # tip: general chains
_BASE_KEYS = {"origin", "x", "z"}
_JOINT_KEYS = {"type", "a", "alpha", "d", "theta", "range", "torque", "transmission", "pinion_radius", "collide"}
_COUPLING_KEYS = {"pulley_radii", "stiffness", "tension"}
_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}


def builtin_spatial_hands() -> list[str]:
    """Names of the built-in spatial hands (use as ``spatial:NAME``)."""
    files = resources.files("cagekit.spatial") / "hands"
    return sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".yaml"))


def is_spatial_ref(ref) -> bool:
    """True for ``spatial:NAME`` or a YAML file declaring ``kind: spatial``."""
    if isinstance(ref, SpatialHand) or str(ref).startswith(("spatial:", "mjcf:", "urdf:")):
        return True
    p = Path(str(ref))
    if p.is_file() and p.suffix in (".yaml", ".yml"):
        try:
            d = load_yaml(p.read_text())
        except (OSError, yaml.YAMLError, UnicodeDecodeError):
            return False
        return isinstance(d, dict) and d.get("kind") == "spatial"
    return False


def load_spatial_hand(ref) -> SpatialHand:
    """Load a spatial hand from ``spatial:NAME`` or a YAML file (``kind: spatial``).

    Examples
    --------
    >>> allegro = load_spatial_hand("spatial:allegro")
    >>> len(allegro.fingers), allegro.n_actuators
    (4, 16)
    """
    if isinstance(ref, SpatialHand):
        return ref
    ref = str(ref)
    if ref.startswith(("mjcf:", "urdf:")):  # a MuJoCo / URDF model, normalised (cagekit.spatial.importers)
        from cagekit.spatial.importers import load_model_ref

        return load_model_ref(ref)
    return spatial_hand_from_dict(read_hand_yaml(ref, "spatial", "cagekit.spatial", builtin_spatial_hands,
                                                 "spatial hand"), source=ref)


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
    jt = d.get("type")
    if jt not in ("R", "P"):
        raise UserError(f"must be 'R' (revolute) or 'P' (prismatic), got {jt!r}", source=source, field=f"{field}.type")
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
    collide = d.get("collide", True)
    if not isinstance(collide, bool):
        raise UserError(f"must be true or false, got {collide!r}", source=source, field=f"{field}.collide")
    return DHJoint(jt, a, alpha, dd, theta, (lo, hi), torque, trans, collide)


def _coupling(d: Any, joints, source: str, field: str) -> Coupling:
    from cagekit.underactuated.tendon import default_tension

    d = check_keys(d, _COUPLING_KEYS, source, field)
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
        vals[key] = tuple(_number(x, source, f"{field}.{key}[{i}]", positive=True) for i, x in enumerate(v))
    spans = tuple(j.range[1] - j.range[0] for j in joints[-2:])
    if "tension" in d:
        T = _number(d["tension"], source, f"{field}.tension", positive=True)
    else:
        T = default_tension(vals["pulley_radii"], vals["stiffness"], spans)
    return Coupling(vals["pulley_radii"], vals["stiffness"], float(T))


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
    name = d.get("name", Path(source).stem if source else "hand")
    if not isinstance(name, str) or not name:
        raise UserError(f"must be a non-empty string, got {name!r}", source=source, field="name")
    radius = _number(d.get("link_radius", 0.0), source, "link_radius")
    if radius < 0:
        raise UserError(f"must be >= 0, got {radius}", source=source, field="link_radius")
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
            fingers.append(chain_finger_from_dict(fd, i, radius, source, _number, _vec, _base))
            continue
        joints = tuple(_joint(jd, k, source, f"{field}.joints[{k}]") for k, jd in enumerate(js))
        base = _base(fd.get("base", {}), source, f"{field}.base")
        if all(j.a == 0 and j.d == 0 for j in joints):
            raise UserError("every link of the finger has zero length (a = 0 and d = 0 on every joint): give at "
                            "least one joint a link length a != 0 or offset d != 0", source=source,
                            field=f"{field}.joints")
        mirror = fd.get("mirror", False)
        if not isinstance(mirror, bool):
            raise UserError(f"must be true or false, got {mirror!r}", source=source, field=f"{field}.mirror")
        r = _number(fd.get("link_radius", radius), source, f"{field}.link_radius")
        if r < 0:
            raise UserError(f"must be >= 0, got {r}", source=source, field=f"{field}.link_radius")
        coupling = _coupling(fd["coupling"], joints, source, f"{field}.coupling") if "coupling" in fd else None
        fingers.append(SpatialFinger(joints, base, mirror, r, coupling, str(fd.get("name", f"finger {i + 1}"))))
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
