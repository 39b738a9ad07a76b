"""Kinematic trees read from model files, and the rules that turn one into a cagekit spatial hand.

The readers (:mod:`.mjcf`, :mod:`.urdf`) produce a :class:`Tree`: links (frames with collision geoms)
joined by joints (URDF form: the child link frame is ``parent link frame @ origin @ motion(axis, q)``).
:func:`hand_dict` applies the import rules, each stated here:

1. **Palm**: the root link, or the link named by ``palm``.  Every chain from the palm to a leaf is a
   finger (its name: the leaf's); a jointed link with two jointed branches below it is refused (fingers
   are independent chains).
2. **Joints**: revolute (hinge) and prismatic (slide) with their axes and ranges (a joint without a range:
   [-pi, pi] for R, refused for P); fixed joints and jointless bodies are folded into the transforms and
   their geoms into the parent link.  Other joint types (ball, free, planar) are refused.
3. **Couplings** (MJCF joint equality, URDF mimic): a linear coupling q_a = offset + ratio q_b of two joints
   of one finger makes the later one follow the earlier (no motor of its own, :mod:`cagekit.spatial.chain`);
   of two fingers, with ratio 1 and no offset, one shared input (``shared_inputs``).  Other couplings
   (across fingers with another ratio, chained couplings, nonlinear polynomials, actuated fixed tendons)
   are refused with a message naming the joints; a closed loop (MJCF connect / weld equality) is refused
   naming the joints on the loop.
4. **Torques**: from the actuator limits (MJCF: |gear| x the largest |forcerange| of a force-limited
   actuator on the joint, or the joint's actuatorfrcrange; URDF: effort > 0); otherwise
   :data:`DEFAULT_TORQUE` and a warning.
5. **Links**: one capsule per link, from its joint's anchor to the next joint's anchor (the leaf: to the
   fingertip), radius the largest over the link's collision geoms of: a sphere's, capsule's or cylinder's
   radius; a box's mean half-size across the link direction (its two axes least aligned with it).  Mesh
   geoms are skipped (mesh files may be absent).  A link without primitive collision geoms gets
   :data:`DEFAULT_RADIUS` (m).
6. **Fingertip**: the point of the leaf link's collision geoms farthest from its joint anchor, each geom
   taken as its axis segment (capsule, cylinder: its two ends; sphere: its centre; box: its centre +- its
   half-size along its axis most aligned with the link).  The capsule's radius covers the rest.
7. **Hand frame** (docs: The model, Spatial hands: palm in the x-y plane, z toward the object): from the
   palm's largest collision box: z along its thinnest axis, toward the side where the fingertips are with
   every joint at its upper limit; origin at the centre of that face; x the box's in-plane axis nearest the
   direction to the mean finger base, pointing to it; the palm's half-extents are the box's along x and y.
   Without a palm box: the palm link frame, palm half-extents from the finger bases, and a warning.
8. **Units**: the file's metres, or with ``normalise`` lengths divided by the longest finger's length
   (the sum of its anchor-to-anchor-to-tip distances at zero joint values), or by ``unit`` metres.
   Torques are kept (N m, or N for a prismatic joint).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from cagekit.errors import CagekitWarning, UserError

__all__ = ["Geom", "Link", "Joint", "Tree", "hand_dict", "DEFAULT_TORQUE", "DEFAULT_RADIUS",
           "ModelImportWarning"]

#: Joint torque (N m; N for a prismatic joint) where the file gives no actuator limit (rule 4).
DEFAULT_TORQUE = 1.0
#: Capsule radius (m) of a link without primitive collision geoms (rule 5).
DEFAULT_RADIUS = 0.01


class ModelImportWarning(CagekitWarning):
    """A rule of the import fell back to a default (the message says which)."""


@dataclass
class Geom:
    """A collision geom in its link frame: ``kind`` box (size = half-sizes), sphere (radius,), capsule or
    cylinder (radius, half-length along its z)."""

    kind: str
    T: np.ndarray
    size: tuple


@dataclass
class Link:
    name: str
    geoms: list = field(default_factory=list)


@dataclass
class Joint:
    """``type`` R, P or F (fixed); ``origin`` the joint frame in the parent link frame; ``axis`` in it."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    range: tuple | None = None
    torque: float | None = None


@dataclass
class Tree:
    """Links and joints (each child link has exactly one joint from its parent), the root link, the
    couplings ``(joint a, joint b, ratio, offset)`` meaning q_a = offset + ratio q_b, the closed loops
    ``(description, joint names)``, and the source."""

    links: dict
    joints: list
    root: str
    couplings: list = field(default_factory=list)
    loops: list = field(default_factory=list)
    source: str = ""


def _warn(msg: str, source: str) -> None:
    warnings.warn(f"{source}: {msg}", ModelImportWarning, stacklevel=3)


def _fold(tree: Tree, palm: str):
    """Children map after folding fixed joints: {link: [(joint, child)]} over R/P joints only; the folded
    links' geoms move to their movable ancestor (rule 2)."""
    by_parent: dict = {}
    for j in tree.joints:
        by_parent.setdefault(j.parent, []).append(j)
    links = {n: Link(n, list(l.geoms)) for n, l in tree.links.items()}
    out: dict = {}

    def walk(owner: str, at: str, T: np.ndarray):
        for j in by_parent.get(at, []):
            TT = T @ j.origin
            if j.type == "F":
                for g in tree.links[j.child].geoms:
                    links[owner].geoms.append(Geom(g.kind, TT @ g.T, g.size))
                walk(owner, j.child, TT)
            else:
                jj = Joint(j.name, j.type, owner, j.child, TT, j.axis, j.range, j.torque)
                out.setdefault(owner, []).append(jj)
                walk(j.child, j.child, np.eye(4))

    walk(palm, palm, np.eye(4))
    return out, links


def _cross_radius(g: Geom, d: np.ndarray) -> float:
    if g.kind in ("sphere", "capsule", "cylinder"):
        return float(g.size[0])
    R = g.T[:3, :3]
    align = np.abs(R.T @ d) if np.linalg.norm(d) > 0 else np.array([0.0, 0.0, 1.0])
    k = int(np.argmax(align))
    return float(np.mean([g.size[i] for i in range(3) if i != k]))


def _axis_points(g: Geom, d: np.ndarray) -> np.ndarray:
    c, R = g.T[:3, 3], g.T[:3, :3]
    if g.kind == "sphere":
        return c[None]
    if g.kind in ("capsule", "cylinder"):
        return np.array([c - g.size[1] * R[:, 2], c + g.size[1] * R[:, 2]])
    align = np.abs(R.T @ d) if np.linalg.norm(d) > 0 else np.array([0.0, 0.0, 1.0])
    k = int(np.argmax(align))
    return np.array([c - g.size[k] * R[:, k], c + g.size[k] * R[:, k]])


def _chains(children: dict, palm: str, source: str) -> list:
    """Per finger, its joints palm -> leaf (rule 1)."""
    fingers = []
    for j0 in children.get(palm, []):
        chain = [j0]
        while True:
            nxt = children.get(chain[-1].child, [])
            if not nxt:
                break
            if len(nxt) > 1:
                raise UserError(f"link {chain[-1].child!r} branches into {len(nxt)} jointed chains "
                                f"({', '.join(j.name for j in nxt)}); cagekit's fingers are independent serial "
                                "chains from the palm (choose the palm with --palm)", source=source)
            chain.append(nxt[0])
        fingers.append(chain)
    return fingers


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _leaf_tip(chain, links, source: str) -> np.ndarray:
    leaf = links[chain[-1].child]
    gs = [g for g in leaf.geoms]
    if not gs:
        _warn(f"finger {chain[-1].child!r}: the leaf link has no primitive collision geoms; the fingertip is "
              "its joint anchor", source)
        return np.zeros(3)
    c = np.mean([g.T[:3, 3] for g in gs], axis=0)
    d = c / np.linalg.norm(c) if np.linalg.norm(c) > 0 else np.array([0.0, 0.0, 1.0])
    pts = np.concatenate([_axis_points(g, d) for g in gs])
    return pts[int(np.argmax(np.linalg.norm(pts, axis=1)))]


def _chain_fk(chain, q) -> list:
    """Link frames (4x4, palm-link frame) of a chain at joint values q."""
    from cagekit.spatial.chain import axis_rotation

    T = np.eye(4)
    out = []
    for j, v in zip(chain, q):
        M = np.eye(4)
        if j.type == "R":
            M[:3, :3] = axis_rotation(_unit(j.axis), v)
        else:
            M[:3, 3] = v * _unit(j.axis)
        T = T @ j.origin @ M
        out.append(T)
    return out


def _hand_frame(palm_link: Link, chains, tips, source: str):
    """(4x4 hand frame in the palm-link frame, palm half-extents (x, y)) (rule 7)."""
    bases = np.array([c[0].origin[:3, 3] for c in chains])
    closed = []
    for c, tip in zip(chains, tips):
        hi = [j.range[1] for j in c]
        T = _chain_fk(c, hi)[-1]
        closed.append(T[:3, :3] @ tip + T[:3, 3])
    closed = np.array(closed)
    boxes = [g for g in palm_link.geoms if g.kind == "box"]
    if boxes:
        g = max(boxes, key=lambda g: np.prod(g.size))
        R, c, h = g.T[:3, :3], g.T[:3, 3], np.asarray(g.size, dtype=float)
        k = int(np.argmin(h))
        z = R[:, k]
        if np.mean((closed - c) @ z) < 0:
            z = -z
        origin = c + h[k] * z
        inplane = [i for i in range(3) if i != k]
        m = np.mean(bases, axis=0) - origin
        m = m - (m @ z) * z
        if np.linalg.norm(m) < 1e-9:
            x = R[:, inplane[int(np.argmax(h[inplane]))]]
        else:  # the box's in-plane axis nearest the direction to the mean finger base
            i = inplane[int(np.argmax([abs(R[:, i] @ m) for i in inplane]))]
            x = R[:, i] * np.sign(R[:, i] @ m)
        y = np.cross(z, x)
        half = (float(max(abs(h[i] * (R[:, i] @ x)) for i in inplane)),
                float(max(abs(h[i] * (R[:, i] @ y)) for i in inplane)))
    else:
        _warn(f"the palm link {palm_link.name!r} has no collision box; the hand frame is the palm link's frame "
              "(z: its z axis) and the palm half-extents span the finger bases", source)
        origin, x, z = np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
        y = np.cross(z, x)
        ext = np.abs(bases[:, :2]).max(axis=0) if len(bases) else np.array([0.05, 0.05])
        half = (float(max(ext[0], 1e-3)), float(max(ext[1], 1e-3)))
    H = np.eye(4)
    H[:3, 0], H[:3, 1], H[:3, 2], H[:3, 3] = x, y, z, origin
    return H, half


def hand_dict(tree: Tree, *, palm: str | None = None, normalise: bool = False, unit: float | None = None,
              name: str | None = None) -> dict:
    """The spatial hand file (a dict, :mod:`cagekit.spatial.handfile`) of ``tree`` (module docstring)."""
    src = tree.source
    palm = palm or tree.root
    if palm not in tree.links:
        raise UserError(f"--palm: no body/link named {palm!r}; the model has: {', '.join(sorted(tree.links))}",
                        source=src)
    for c in tree.loops:
        raise UserError(f"closed kinematic loop ({c[0]}) through joints {', '.join(c[1])}: cagekit models serial "
                        "chains only", source=src)
    children, links = _fold(tree, palm)
    chains = _chains(children, palm, src)
    if not chains:
        raise UserError(f"no revolute or prismatic joints below the palm {palm!r}", source=src)
    where = {j.name: (k, i) for k, c in enumerate(chains) for i, j in enumerate(c)}
    shared_names, follows = [], {}
    for c in tree.couplings:
        a, b, ratio, offset = c
        if a not in where or b not in where:
            continue
        (fa, ja), (fb, jb) = where[a], where[b]
        what = f"joints {a} and {b} are coupled (q_{a} = {offset:g} + {ratio:g} q_{b})"
        if fa != fb:
            if abs(ratio - 1.0) > 1e-12 or abs(offset) > 1e-12:
                raise UserError(f"{what}; across fingers cagekit imports only ratio 1 and no offset (one shared "
                                "input)", source=src)
            shared_names.append((b, a))
            continue
        if ratio == 0:
            raise UserError(f"{what}: a zero ratio holds {a} fixed; not imported", source=src)
        if jb < ja:  # a follows the earlier b
            follower, driver, r, o = a, b, ratio, offset
        else:  # b follows the earlier a: q_b = (q_a - offset) / ratio
            follower, driver, r, o = b, a, 1.0 / ratio, -offset / ratio
        if follower in follows or driver in follows:
            raise UserError(f"{what}: chained or repeated couplings in one finger are not imported", source=src)
        follows[follower] = (where[driver][1], r, o)
    if set(follows) & {n for pair in shared_names for n in pair}:
        raise UserError("a joint both coupled within its finger and shared with another finger is not imported",
                        source=src)

    def coordinate(name):  # chain index -> the finger's coordinate (motorised joints before it)
        k, i = where[name]
        return [k, sum(1 for j in chains[k][:i] if j.name not in follows)]

    shared = [[coordinate(b), coordinate(a)] for b, a in shared_names]
    tips, radii = [], []
    for c in chains:
        tip = _leaf_tip(c, links, src)
        tips.append(tip)
        rs = []
        for i, j in enumerate(c):
            d = c[i + 1].origin[:3, 3] if i + 1 < len(c) else tip
            gs = links[j.child].geoms
            if gs:
                rs.append(max(_cross_radius(g, _unit(d) if np.linalg.norm(d) > 0 else d) for g in gs))
            else:
                rs.append(DEFAULT_RADIUS)
                _warn(f"link {j.child!r} has no primitive collision geoms: capsule radius {DEFAULT_RADIUS} m", src)
        radii.append(rs)
    unlimited = []
    for c in chains:
        for j in c:
            if j.range is None:
                if j.type == "P":
                    raise UserError(f"prismatic joint {j.name!r} has no range (limits)", source=src)
                j.range = (-math.pi, math.pi)
            if j.torque is None:
                unlimited.append(j.name)
                j.torque = DEFAULT_TORQUE
    if unlimited:
        _warn(f"{len(unlimited)} joint(s) have no actuator force / effort limit ({', '.join(unlimited)}): torque "
              f"{DEFAULT_TORQUE} N m (N for prismatic joints) each", src)
    H, half = _hand_frame(links[palm], chains, tips, src)
    lengths = []
    for c, tip in zip(chains, tips):
        L = sum(float(np.linalg.norm(j.origin[:3, 3])) for j in c[1:]) + float(np.linalg.norm(tip))
        lengths.append(L)
    s = 1.0
    if unit is not None:
        s = float(unit)
    elif normalise:
        s = max(lengths)
    Hinv = np.linalg.inv(H)
    fingers = []
    for k, (c, tip, rs) in enumerate(zip(chains, tips, radii)):
        js = []
        for i, j in enumerate(c):
            F = Hinv @ j.origin if i == 0 else j.origin
            lo, hi = j.range
            if j.type == "P":
                lo, hi = lo / s, hi / s
            js.append({"type": j.type, "name": j.name,
                       "frame": {"origin": (F[:3, 3] / s).tolist(), "x": F[:3, 0].tolist(), "z": F[:3, 2].tolist()},
                       "axis": _unit(j.axis).tolist(), "range": [float(lo), float(hi)],
                       "torque": float(j.torque), "radius": float(rs[i] / s)})
            if j.name in follows:
                k0, r, o = follows[j.name]
                sf, sd = (s if j.type == "P" else 1.0), (s if c[k0].type == "P" else 1.0)  # lengths scale, angles not
                js[-1]["follows"] = {"joint": k0, "ratio": r * sd / sf, "offset": o / sf}
        fingers.append({"name": c[-1].child, "tip": (np.asarray(tip) / s).tolist(), "joints": js})
    d = {"kind": "spatial", "name": name or "imported",
         "description": f"imported from {src} (palm {palm!r}; {'metres' if s == 1.0 else f'unit {s:.6g} m'})",
         "palm": [half[0] / s, half[1] / s], "fingers": fingers}
    if shared:
        d["shared_inputs"] = shared
    return d
