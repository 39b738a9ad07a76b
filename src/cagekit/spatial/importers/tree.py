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
3. **Couplings** (MJCF joint equality, MJCF tendon equality over fixed tendons, URDF mimic): a linear coupling
   q_a = offset + ratio q_b of two joints of one finger makes the later one follow the earlier (no motor of its
   own, :mod:`cagekit.spatial.chain`); of two fingers, with ratio 1 and no offset, one shared input
   (``shared_inputs``).  MuJoCo's equalities hold q_1 - q_1(qpos0) = a0 + a1 (q_2 - q_2(qpos0)) (tendon
   lengths likewise), so the offset includes the joints' ``ref``; a tendon equality is one linear equation over
   its tendons' joints, a coupling when it involves exactly two.  Other couplings (across fingers with another
   ratio, chained couplings, nonlinear polynomials, more or fewer than two joints) are refused with a message
   naming the joints; a closed loop (MJCF connect / weld equality) is refused naming the joints on the loop.
   **Actuated fixed tendons** (length L = sum_i c_i q_i, an actuator on it, force gear x its force):

   a. all its joints one coordinate (one joint, a joint with those that follow it, one shared input): a
      *transmission* of that coordinate's servo, torque |gear| x |moment arm| x the largest |forcerange|
      (moment arm dL/dq: c_i, or c_k + sum c_f ratio_f over a follows group);
   b. the last two hinges of one finger, not coupled otherwise: cagekit's *tendon* (an under-actuated finger,
      :mod:`cagekit.spatial.tendon`), balanced by the joints' springs: pulley radii |c_p|, |c_d|; spring
      stiffness the joints' ``stiffness``, resting at their open stops (``springref`` must be the lower limit,
      within :data:`SPRINGREF_TOL`); tension T the largest force with which the actuator closes the joints,
      max over its force range of sign(c) x gear x force (its pushing side is dropped: cagekit's tendon goes
      slack), or without a force limit cagekit's default (:data:`~cagekit.kinematics.tendon.TENSION_MARGIN`
      x the largest free-swing tension) and a warning.  Its ``kp`` is not used (cagekit's motor is the ideal
      force-limited servo); the input u in [0, 1] spans the tendon's whole travel (not ``ctrlrange``).  Pulley
      radii and tension keep the file's units (m, N: their products, the joint torques T r, are kept, as
      rule 8 keeps torques).  The finger is written in DH form (:func:`dh_finger`: cagekit's tendon fingers
      are DH chains), exact when every joint anchor lies on the common normal of its axis and the previous
      one and every link is straight (within :data:`DH_TOL` finger lengths); its links get one radius, the
      largest (a warning when they differ); its joints keep their names (``joint_names``).

   Refused, with the tendon and its joints named: a tendon spanning fingers (other than one shared input),
   over more than two joints, over joints other than a finger's last two, with coefficients of opposite
   signs, a tendon joint without a spring or with its spring resting off its open stop, an actuator that
   cannot pull the joints closed, the tendon's own stiffness, slide joints or joint couplings in the finger,
   a tendon joint with its own actuator, a finger without an exact DH form; actuated spatial tendons (over
   sites) and actuated tendons whose length an equality holds.  Unactuated tendons are ignored (a warning
   when they have a stiffness or a length limit).
4. **Torques**: from the actuator limits (MJCF: |gear| x the largest |forcerange| of a force-limited
   actuator on the joint, or on a fixed tendon that transmits to it (rule 3a), or the joint's
   actuatorfrcrange; URDF: effort > 0); otherwise :data:`DEFAULT_TORQUE` and a warning.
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
   Torques are kept (N m, or N for a prismatic joint), and so are a tendon's pulley radii and tension.

This module holds the tree's data classes, rules 1-2 (fingers, folded fixed joints) and :func:`hand_dict`; the
other rules live in :mod:`.couplings` (rule 3: couplings, closed loops), :mod:`.tendons` (rule 3: actuated fixed
tendons, :func:`dh_finger`) and :mod:`.geometry` (rules 5-7: capsules, fingertips, hand frame), its warning in
:mod:`.warning`; their public names are importable from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from cagekit.errors import UserError
from cagekit.spatial.importers.couplings import _couplings, _refuse_loops, _shared_inputs
from cagekit.spatial.importers.geometry import _cross_radius, _hand_frame, _leaf_tip, _unit
from cagekit.spatial.importers.tendons import DH_TOL, SPRINGREF_TOL, _tendon_coupling, _tendons, dh_finger  # noqa: F401
from cagekit.spatial.importers.warning import ModelImportWarning, _warn

__all__ = ["Geom", "Link", "Joint", "Tendon", "Tree", "hand_dict", "DEFAULT_TORQUE", "DEFAULT_RADIUS",
           "ModelImportWarning"]

#: Joint torque (N m; N for a prismatic joint) where the file gives no actuator limit (rule 4).
DEFAULT_TORQUE = 1.0
#: Capsule radius (m) of a link without primitive collision geoms (rule 5).
DEFAULT_RADIUS = 0.01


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
    stiffness: float = 0.0
    springref: float | None = None
    actuated: bool = False


@dataclass
class Tendon:
    """An actuated fixed tendon: length L = sum coef_i q_i over ``joints`` [(name, coef)], driven by the actuator
    ``actuator`` through ``gear`` (force on the tendon: gear x the actuator's force, limited to ``force`` (lo,
    hi), None: not force-limited); its own ``stiffness`` and length ``limited`` flag."""

    name: str
    actuator: str
    joints: list
    gear: float = 1.0
    force: tuple | None = None
    stiffness: float = 0.0
    limited: bool = False


@dataclass
class Tree:
    """Links and joints (each child link has exactly one joint from its parent), the root link, the
    couplings ``(joint a, joint b, ratio, offset)`` meaning q_a = offset + ratio q_b, the closed loops
    ``(description, joint names)``, the source and the actuated fixed tendons (:class:`Tendon`)."""

    links: dict
    joints: list
    root: str
    couplings: list = field(default_factory=list)
    loops: list = field(default_factory=list)
    source: str = ""
    tendons: list = field(default_factory=list)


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
                jj = replace(j, parent=owner, origin=TT)
                out.setdefault(owner, []).append(jj)
                walk(j.child, j.child, np.eye(4))

    walk(palm, palm, np.eye(4))
    return out, links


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


def hand_dict(tree: Tree, *, palm: str | None = None, normalise: bool = False, unit: float | None = None,
              name: str | None = None) -> dict:
    """The spatial hand file (a dict, :mod:`cagekit.spatial.handfile`) of ``tree`` (module docstring)."""
    src = tree.source
    palm = palm or tree.root
    if palm not in tree.links:
        raise UserError(f"--palm: no body/link named {palm!r}; the model has: {', '.join(sorted(tree.links))}",
                        source=src)
    _refuse_loops(tree.loops, src)
    children, links = _fold(tree, palm)
    chains = _chains(children, palm, src)
    if not chains:
        raise UserError(f"no revolute or prismatic joints below the palm {palm!r}", source=src)
    where = {j.name: (k, i) for k, c in enumerate(chains) for i, j in enumerate(c)}
    shared_names, follows = _couplings(tree.couplings, where, src)
    shared = _shared_inputs(shared_names, chains, where, follows)
    pairs = _tendons(tree, chains, where, follows, shared_names, src)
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
    for k, c in enumerate(chains):
        for i, j in enumerate(c):
            if j.range is None:
                if j.type == "P":
                    raise UserError(f"prismatic joint {j.name!r} has no range (limits)", source=src)
                if k in pairs and i >= len(c) - 2:
                    raise UserError(f"joint {j.name} of the fixed tendon {pairs[k]['name']} has no range: its open "
                                    "stop (the lower limit) is where its spring rests in cagekit's tendon model",
                                    source=src)
                j.range = (-math.pi, math.pi)
            if j.torque is None and not (k in pairs and i >= len(c) - 2):
                unlimited.append(j.name)
                j.torque = DEFAULT_TORQUE
    if unlimited:
        _warn(f"{len(unlimited)} joint(s) have no actuator force / effort limit ({', '.join(unlimited)}): torque "
              f"{DEFAULT_TORQUE} N m (N for prismatic joints) each", src)
    for k, pr in pairs.items():
        _tendon_coupling(pr, chains[k][-2:], src)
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
        fd = {"name": c[-1].child, "tip": (np.asarray(tip) / s).tolist(), "joints": js}
        if k in pairs:
            fd = dh_finger(fd, pairs[k], lengths[k] / s, src)
        fingers.append(fd)
    d = {"kind": "spatial", "name": name or "imported",
         "description": f"imported from {src} (palm {palm!r}; {'metres' if s == 1.0 else f'unit {s:.6g} m'})",
         "palm": [half[0] / s, half[1] / s], "fingers": fingers}
    if shared:
        d["shared_inputs"] = shared
    return d
