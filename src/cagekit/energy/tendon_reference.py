"""The reference solver of tendon-driven, under-actuated fingers (docs: The model, The energy forward model;
Under-actuated fingers and passive caging).

The energy model and its derivation, and the fast engine (:func:`~cagekit.energy.tendon.finger_energy`), live in
:mod:`cagekit.energy.tendon`; this module holds the reference :func:`solve_finger`, which solves the smooth
program in (x, a) of that docstring directly
with SLSQP, one non-penetration constraint per link, from the best coarse cells of the labelled component
(as :mod:`cagekit.energy.reference`).  Tests hold the two together.
"""

from __future__ import annotations

import math

import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.cspace import config_gap
from cagekit.energy.tendon import tendon_energy
from cagekit.kinematics.model import Finger
from cagekit.kinematics.tendon import tendon_range, unobstructed

__all__ = ["solve_finger"]


def solve_finger(finger: Finger, shape, pose, setpoint, *, starts: int = 6):
    """Reference solution for one coupled finger, pose and input (module docstring).

    SLSQP on (x_p, x_d, a): minimise T (S - a) + Q(x) subject to a <= S, a <= e(x), the joint stops
    and one non-penetration constraint per link, from the best cells of the open component of a
    labelled coarse grid; an optimum counts only when collision-free and joined to its seed by a
    collision-free straight path.

    Returns
    -------
    cagekit.energy.reference.FingerSolution
    """
    from scipy import ndimage, optimize

    from cagekit.energy.cspace import free_mask, link_gaps
    from cagekit.energy.refprogram import FingerSolution, coarse_sizes

    cp = finger.coupling
    (rp, rd), (kp, kd) = cp.pulley_radii, cp.stiffness
    T = cp.tension
    u = float(np.asarray(setpoint, dtype=float).reshape(-1)[0])
    S = u * tendon_range(finger)
    lo, hi = finger.lo, finger.hi
    k = finger.kernel_arrays()
    sk = shape.kernel_arrays
    px, py = float(pose[0]), float(pose[1])
    cb, sb = math.cos(pose[2]), math.sin(pose[2])
    buf = np.empty(2)

    def gap(a):
        return config_gap(np.asarray(a, dtype=float), *k, *sk, px, py, cb, sb)

    def gaps(a):
        link_gaps(np.asarray(a, dtype=float), *k, *sk, px, py, cb, sb, buf)
        return buf.copy()

    def path_free(a, b, n=64):
        return all(gap(a + (b - a) * t) >= -TOL_CONTACT for t in np.linspace(0.0, 1.0, n))

    def f(x):
        return float(tendon_energy(finger, x, u))

    nan = np.full(2, np.nan)
    if gap(lo) < -TOL_CONTACT:
        return FingerSolution(False, math.nan, nan, False)
    rest = unobstructed(finger, u)
    f_rest = f(rest)
    free, G = free_mask(finger, shape, pose, coarse_sizes(finger))
    labels, _ = ndimage.label(free, structure=ndimage.generate_binary_structure(2, 1))
    comp = labels == labels[0, 0]
    grids = [G[j, : free.shape[j]] for j in range(2)]
    mesh = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1)
    if gap(rest) >= -TOL_CONTACT:
        i1 = np.clip(np.searchsorted(grids[0], rest[0]) - 1, 0, free.shape[0] - 1)
        i2 = np.clip(np.searchsorted(grids[1], rest[1]) - 1, 0, free.shape[1] - 1)
        for d1 in (0, 1):
            for d2 in (0, 1):
                q = (min(i1 + d1, free.shape[0] - 1), min(i2 + d2, free.shape[1] - 1))
                if comp[q] and path_free(mesh[q], rest):
                    return FingerSolution(True, 0.0, rest.copy(), False)
    cand = np.argwhere(comp)
    vals = tendon_energy(finger, mesh[tuple(cand.T)], u)
    order = np.argsort(vals, kind="stable")
    best_x = mesh[tuple(cand[order[0]])].copy()
    best_v = float(vals[order[0]])
    seeds: list[np.ndarray] = []
    for i in order:
        cc = cand[i]
        if all(np.max(np.abs(cc - s0)) >= 3 for s0 in seeds):
            seeds.append(cc)
        if len(seeds) >= starts:
            break
    ex = np.array([rp, rd, -1.0])
    cons = [{"type": "ineq", "fun": lambda z: float(ex[0] * (z[0] - lo[0]) + ex[1] * (z[1] - lo[1]) - z[2]),
             "jac": lambda z: ex.copy()}]
    cons += [{"type": "ineq", "fun": lambda z, j=j: gaps(z[:2])[j]} for j in range(2)]
    bounds = [(lo[0], hi[0]), (lo[1], hi[1]), (0.0, S)]

    def obj(z):
        x1, x2 = z[0] - lo[0], z[1] - lo[1]
        return T * (S - z[2]) + 0.5 * kp * x1 ** 2 + 0.5 * kd * x2 ** 2

    def jac(z):
        return np.array([kp * (z[0] - lo[0]), kd * (z[1] - lo[1]), -T])

    for cc in seeds:
        x0 = mesh[tuple(cc)]
        a0 = min(S, rp * (x0[0] - lo[0]) + rd * (x0[1] - lo[1]))
        res = optimize.minimize(obj, np.array([x0[0], x0[1], a0]), jac=jac, method="SLSQP", bounds=bounds,
                                constraints=cons, options={"ftol": 1e-13, "maxiter": 300})
        x = np.clip(res.x[:2], lo, hi)
        if gap(x) < -1e-7 or not path_free(x0, x):
            continue
        v = f(x)
        if v < best_v:
            best_v, best_x = v, x
    energy = max(0.0, best_v - f_rest)
    return FingerSolution(True, energy, best_x, energy > 0.0)
