"""Rule 3 of :mod:`.tree`, actuated fixed tendons: transmissions of one coordinate's servo, the tendon pairs of
under-actuated fingers with their coupling (pulley radii, springs, tension), and the DH form of a tendon finger
(:func:`dh_finger`)."""

from __future__ import annotations

import math

import numpy as np

from cagekit.errors import UserError
from cagekit.spatial.importers.geometry import _unit
from cagekit.spatial.importers.warning import _warn

__all__ = ["dh_finger", "SPRINGREF_TOL", "DH_TOL"]


def _tendons(tree, chains, where: dict, follows: dict, shared_names: list, src: str) -> dict:
    """Rule 3, actuated fixed tendons of ``tree`` (a :class:`~.tree.Tree`): transmissions set their coordinate's
    torque here; the tendon pairs of under-actuated fingers are returned, {finger index: {name, what, coef, tendon}}."""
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
    largest (a warning).  The joints keep their names (the finger's ``joint_names``)."""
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
            "link_radius": max(rs), "joints": rows, "joint_names": [jd["name"] for jd in js],
            "coupling": pr["coupling"]}
