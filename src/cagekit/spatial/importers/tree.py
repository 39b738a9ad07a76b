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
      largest (a warning when they differ).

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
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from cagekit.errors import CagekitWarning, UserError

__all__ = ["Geom", "Link", "Joint", "Tendon", "Tree", "hand_dict", "DEFAULT_TORQUE", "DEFAULT_RADIUS",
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
                jj = replace(j, parent=owner, origin=TT)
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


def _tendons(tree: Tree, chains, where: dict, follows: dict, shared_names: list, src: str) -> dict:
    """Rule 3, actuated fixed tendons: transmissions set their coordinate's torque here; the tendon pairs of
    under-actuated fingers are returned, {finger index: {name, what, coef, tendon}}."""
    joint = {j.name: j for c in chains for j in c}
    group = {}
    for b, a in shared_names:
        group[a] = group[b] = ("shared", b)

    def driver(n):  # the motorised joint a joint's value follows
        return chains[where[n][0]][follows[n][0]].name if n in follows else n

    pairs: dict = {}
    for t in tree.tendons:
        coef: dict = {}
        for n, c in t.joints:
            coef[n] = coef.get(n, 0.0) + c
        names = list(coef)
        what = f"actuator {t.actuator} drives the fixed tendon {t.name} over joints {', '.join(names)}"
        outside = [n for n in names if n not in where]
        if len(outside) == len(names):
            continue
        if outside:
            raise UserError(f"{what}, {', '.join(outside)} outside the palm's fingers: not imported", source=src)
        if len({group.get(n, ("joint", driver(n))) for n in names}) == 1:
            # one coordinate (one joint, a follows group, a shared input): a transmission of its servo
            arm: dict = {}
            for n, c in coef.items():
                d = driver(n)
                arm[d] = arm.get(d, 0.0) + c * (follows[n][1] if n in follows else 1.0)
            for n, a in arm.items():
                if abs(a) < 1e-12:
                    raise UserError(f"{what}: its coefficients cancel on joint {n}; not imported", source=src)
                if joint[n].actuated:
                    raise UserError(f"{what}, and joint {n} has an actuator of its own: two motors on one "
                                    "coordinate are not imported", source=src)
                if t.force is not None:
                    joint[n].torque = abs(t.gear * a) * max(abs(f) for f in t.force)
            continue
        fingers = sorted({where[n][0] for n in names})
        if len(fingers) > 1:
            raise UserError(f"{what}: it spans fingers {', '.join(chains[k][-1].child for k in fingers)}; a cagekit "
                            "tendon closes two joints of one finger (two fingers' joints share one input only "
                            "through a joint equality)", source=src)
        k = fingers[0]
        c = chains[k]
        if len(names) > 2:
            raise UserError(f"{what}: cagekit's tendon model closes two joints (a finger's last two, against their "
                            f"springs), not {len(names)}", source=src)
        if sorted(where[n][1] for n in names) != [len(c) - 2, len(c) - 1]:
            raise UserError(f"{what}: cagekit's tendon closes a finger's last two joints ({c[-2].name}, "
                            f"{c[-1].name}); not imported", source=src)
        if k in pairs:
            raise UserError(f"{what}: the fixed tendon {pairs[k]['name']} already closes them; not imported",
                            source=src)
        coupled = [j.name for j in c if j.name in follows or j.name in group]
        if coupled:
            raise UserError(f"{what}: the finger also has coupled joints ({', '.join(coupled)}); a tendon finger "
                            "with joint couplings is not imported", source=src)
        slides = [j.name for j in c if j.type != "R"]
        if slides:
            raise UserError(f"{what}: the finger has slide joints ({', '.join(slides)}); cagekit's tendon fingers "
                            "are imported as chains of hinges", source=src)
        own = [j.name for j in c[-2:] if j.actuated]
        if own:
            raise UserError(f"{what}, and {', '.join(own)} also has an actuator of its own: not imported", source=src)
        cp, cd = coef[c[-2].name], coef[c[-1].name]
        if not cp * cd > 0:
            raise UserError(f"{what}: its coefficients ({cp:g}, {cd:g}) differ in sign (or one is 0): closing "
                            "one joint would pay the tendon out; cagekit's tendon closes both joints", source=src)
        if t.stiffness > 0:
            raise UserError(f"{what}: the tendon's own stiffness ({t.stiffness:g}) couples the joints through a "
                            "spring, which cagekit's tendon model does not have; not imported", source=src)
        if t.limited:
            _warn(f"the fixed tendon {t.name}: its length limit is ignored (the joint stops bound its travel)", src)
        pairs[k] = {"name": t.name, "what": what, "coef": (cp, cd), "tendon": t}
    return pairs


#: Largest distance (rad) of a tendon joint's spring rest (MJCF springref) from its open stop (rule 3).
SPRINGREF_TOL = 1e-6


def _tendon_coupling(pr: dict, pair, src: str) -> None:
    """Rule 3: the coupling of a tendon pair (pulley radii |coef|, the joints' springs, the actuator's pull),
    into ``pr["coupling"]``; the pair's joint torques become T r."""
    from cagekit.kinematics.tendon import TENSION_MARGIN, default_tension

    t, what, (cp, cd) = pr["tendon"], pr["what"], pr["coef"]
    for j in pair:
        if not j.stiffness > 0:
            raise UserError(f"{what}: joint {j.name} has no spring (stiffness 0); cagekit's tendon model balances "
                            "the tendon against a spring at each joint (give it stiffness, and springref at its "
                            "lower limit)", source=src)
        if j.springref is None or abs(j.springref - j.range[0]) > SPRINGREF_TOL:
            raise UserError(f"{what}: joint {j.name}'s spring rests at {j.springref:g} (springref), not at its "
                            f"open stop {j.range[0]:g} (the lower limit), where cagekit's tendon springs rest; not "
                            "imported", source=src)
    radii = (abs(cp), abs(cd))
    stiff = (pair[0].stiffness, pair[1].stiffness)
    if t.force is None:
        T = default_tension(radii, stiff, tuple(j.range[1] - j.range[0] for j in pair))
        _warn(f"{what}: the actuator has no force limit; tendon tension {T:.6g} N ({TENSION_MARGIN:g} x the largest "
              "the free swing needs, cagekit's default)", src)
    else:
        sign = 1.0 if cp > 0 else -1.0  # the tendon force that closes the joints (the open stop: the lower limit)
        T = max(sign * t.gear * f for f in t.force)
        if not T > 0:
            raise UserError(f"{what}: its force range [{t.force[0]:g}, {t.force[1]:g}] (gear {t.gear:g}) never "
                            "pulls the joints closed; not imported", source=src)
    pr["coupling"] = {"pulley_radii": [float(r) for r in radii], "stiffness": [float(k) for k in stiff],
                      "tension": float(T)}
    for j, r in zip(pair, radii):
        j.torque = float(T * r)  # the tendon's largest torque on the joint (unused by the energy model)


#: Largest deviation, in finger lengths, of a tendon finger's geometry from its DH form (rule 3).
DH_TOL = 1e-6


def _frame_of(fr: dict) -> np.ndarray:
    x, z = _unit(fr["x"]), _unit(fr["z"])
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, fr["origin"]
    return T


def _perp(z: np.ndarray) -> np.ndarray:
    e = np.eye(3)[int(np.argmin(np.abs(z)))]
    return _unit(e - (e @ z) * z)


def dh_finger(fd: dict, pr: dict, length: float, src: str) -> dict:
    """The DH form (:mod:`cagekit.spatial.model`) of the general-chain finger dict ``fd`` with the tendon
    coupling of ``pr`` (rule 3): cagekit's tendon fingers are DH chains with one link radius.

    At zero joint values: frame 0 at the first joint's anchor, z its axis, x the first common normal (theta_1
    = 0); frame i on joint i + 1's axis at the foot of the common normal with joint i's (parallel axes: the
    perpendicular from the previous origin, d = 0); the last frame at the fingertip.  The chain's links are
    straight capsules anchor to anchor, the DH links polylines d along the axis then a across, so the form is
    exact only when every anchor lies on the common normal and every link has d = 0 or a = 0 (within
    :data:`DH_TOL` finger lengths); otherwise the finger is refused.  Links of different radii get the
    largest (a warning)."""
    js = fd["joints"]
    tol = DH_TOL * length
    B = np.eye(4)
    P, Z = [], []
    for jd in js:
        B = B @ _frame_of(jd["frame"])
        P.append(B[:3, 3].copy())
        Z.append(B[:3, :3] @ _unit(jd["axis"]))
    tip = B[:3, :3] @ np.asarray(fd["tip"], dtype=float) + B[:3, 3]
    what = pr["what"]
    rows = []
    O, z, x_prev, x0 = P[0], Z[0], None, None
    for i in range(len(js)):
        last = i == len(js) - 1
        cz, sn = np.zeros(3), 0.0
        if not last:
            pB, zB = P[i + 1], Z[i + 1]
            cz = np.cross(z, zB)
            sn = float(np.linalg.norm(cz))
            if sn < 1e-9:  # parallel axes: the perpendicular from O
                fA, fB = O, pB + ((O - pB) @ zB) * zB
            else:
                w0 = O - pB
                b, dd, e = z @ zB, z @ w0, zB @ w0
                fA = O + ((b * e - dd) / (1 - b * b)) * z
                fB = pB + ((e - b * dd) / (1 - b * b)) * zB
            off = float(np.linalg.norm(fB - pB))
            if off > tol:
                raise UserError(f"{what}: cagekit's tendon fingers are DH chains, and joint {js[i + 1]['name']}'s "
                                f"anchor lies {off:.3g} off the common normal of its axis and joint {js[i]['name']}'s",
                                source=src)
            end, z_new = fB, zB
        else:
            fA, end, z_new = O + ((tip - O) @ z) * z, tip, z
        dvec = end - fA
        a = float(np.linalg.norm(dvec))
        d = float((fA - O) @ z)
        if a > tol:
            x = dvec / a
        else:  # no common normal length: the axes' cross product, else the previous x
            x = cz / sn if sn >= 1e-9 else (x_prev if x_prev is not None else _perp(z))
            a = float(dvec @ x)
        if min(abs(d), abs(a)) > tol:
            to = "the fingertip" if last else f"joint {js[i + 1]['name']}"
            raise UserError(f"{what}: cagekit's tendon fingers are DH chains with straight links, and the link from "
                            f"joint {js[i]['name']} to {to} bends ({abs(d):.3g} along the joint axis, then "
                            f"{abs(a):.3g} across)", source=src)
        alpha = math.atan2(float(np.cross(z, z_new) @ x), float(z @ z_new))
        if x_prev is None:
            x0, theta = x, 0.0
        else:
            theta = math.atan2(float(np.cross(x_prev, x) @ z), float(x_prev @ x))
        a, d = (0.0 if abs(v) < 1e-12 * length else v for v in (a, d))  # rounding residue: exact zeros
        alpha, theta = (0.0 if abs(v) < 1e-12 else v for v in (alpha, theta))
        rows.append({"type": "R", "a": a, "alpha": alpha, "d": d, "theta": theta, "range": js[i]["range"],
                     "torque": js[i]["torque"]})
        O, z, x_prev = end, z_new, x
    rs = [float(jd["radius"]) for jd in js]
    if max(rs) - min(rs) > tol:
        _warn(f"finger {fd['name']!r} (tendon {pr['name']}): cagekit's tendon fingers have one link radius; its "
              f"links' radii {', '.join(f'{r:.4g}' for r in rs)} become the largest, {max(rs):.4g}", src)
    return {"name": fd["name"], "base": {"origin": P[0].tolist(), "x": x0.tolist(), "z": Z[0].tolist()},
            "link_radius": max(rs), "joints": rows, "coupling": pr["coupling"]}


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
