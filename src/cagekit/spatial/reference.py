"""Reference solver for spatial fingers: the minimum-energy program of the documentation (The model, The energy forward model) solved directly.

As the planar reference (:mod:`cagekit.energy.reference`): for one finger, set point and object pose,

    U* = min_alpha sum_i w_i (theta_i - alpha_i)  s.t.  lo <= alpha <= theta, no link capsule overlaps the
    solid, alpha in the open component,

solved with scipy's SLSQP with one non-penetration constraint per link (the signed capsule-solid gap of
:mod:`cagekit.spatial.kernels`), made global by a coarse pass: the component of the open configuration
among the free grid configurations inside the box [lo, theta] (uniform axes with the set point inserted;
two neighbours joined only when provably collision-free: their gaps exceed the largest link motion
between them; ``scipy.sparse.csgraph``), whose best few configurations seed SLSQP; an optimum counts only
when it is collision-free and joined to its seed by a collision-free straight path.  As the planar
reference, it allows any path within the box, the fast engine only closing moves.  Slow by design; the fast engine is tested
against it (tests/spatial).

**Tendon-coupled fingers** (``finger.coupling``; :mod:`cagekit.spatial.tendon`) are solved by the program of
the planar under-actuated reference (:func:`cagekit.energy.tendon_reference.solve_finger`, whose module
docstring derives it), extended by the lead joints with their own motors as :mod:`cagekit.energy.coupled`
states it: for lead set points theta and tendon input u (S = u e_max), over z = (alpha, a) with the tendon
motor position a as an actuated coordinate,

    min  sum_lead w_j (theta_j - alpha_j) + T (S - a) + Q(x)
    s.t. lo_lead <= alpha_lead <= theta,  lo <= alpha_tendon <= hi,  0 <= a <= S,  a <= e(x),
         no link capsule overlaps the solid (one gap constraint per colliding link),

and U* = that minimum minus the same function at the unobstructed rest (theta, the tendon rest of
:func:`cagekit.kinematics.tendon.unobstructed`).  Admissibility as the planar under-actuated reference:
the open configuration's face-connected component of the free cells of a coarse grid (the lead axes cut at
their set points, which are inserted; the tendon axes over their whole stops); the rest counts as reached
(energy 0) when it is free and joined by a free straight path to a component corner of its cell; else the
best few component cells (3 cells apart) seed SLSQP, and an optimum counts only when collision-free and
joined to its seed by a collision-free straight path.  It shares no code with the fast coupled engine
(:mod:`cagekit.energy.coupled`), only the tendon physics of :mod:`cagekit.kinematics.tendon` and the
capsule kernels.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from scipy import optimize

from cagekit.constants import TOL_CONTACT
from cagekit.energy.refprogram import (SPATIAL_COARSE, FingerSolution, GapProblem, coarse_axes_through, grid_component,
                                       solve_box_program, spread_seeds)
from cagekit.spatial.engine import dh_chain, link_gaps, rotation_ctx
from cagekit.spatial.model import SpatialFinger

__all__ = ["FingerSolution", "solve_finger", "link_gaps", "coarse_sizes", "open_component", "tendon_potential"]

def coarse_sizes(finger: SpatialFinger) -> tuple[int, ...]:
    """Points per joint of the reference solver's coarse joint grid for ``finger`` (one int per joint).

    Fixed by the number of joints: (721,) for one joint, (181, 91) for two, (61, 41, 41) for three,
    (21, 17, 15, 15) for four, 11 each beyond; used by :func:`coarse_axes` (the set point is added to each).
    """
    return SPATIAL_COARSE.get(finger.n_joints, (11,) * finger.n_joints)


def coarse_axes(finger: SpatialFinger, theta, sizes=None) -> list[np.ndarray]:
    """Uniform axes over the joint ranges with the set point inserted on each."""
    sizes = coarse_sizes(finger) if sizes is None else sizes
    return coarse_axes_through(finger.lo, finger.hi, theta, sizes[:finger.n_joints])


def open_component(finger: SpatialFinger, solid, pose, axes, mesh, below) -> np.ndarray:
    """Grid configurations in the open configuration's component of the free set within the box ``below``.

    Two neighbouring free cells are joined only when the straight motion between them is provably
    collision-free: every link point moves at most the grid step times the joint's lever
    (:func:`cagekit.spatial.engine.chain_levers`), so gap_a + gap_b >= that suffices.
    """
    from cagekit.spatial.engine import chain_levers

    gap = _mesh_gaps(finger, solid, pose, mesh)
    ok = (gap >= -TOL_CONTACT) & below
    return grid_component(ok, gap, axes, chain_levers(finger))


def _mesh_gaps(finger: SpatialFinger, solid, pose, mesh) -> np.ndarray:
    """The least signed capsule-solid gap of the links at each grid configuration ``mesh`` (..., n) -> (...)."""
    from cagekit.spatial.distance import capsule_gap
    from cagekit.spatial.fk import finger_segments

    segs = finger_segments(finger, mesh)  # (..., 2 n, 2, 3)
    gap = capsule_gap(solid, np.asarray(pose, dtype=float), segs, finger.link_radius)
    seglen = np.linalg.norm(segs[..., 1, :] - segs[..., 0, :], axis=-1)
    collide = np.repeat([j.collide for j in finger.joints], 2)  # two parts per joint
    return np.where((seglen > 0) & collide, gap, np.inf).min(axis=-1)  # zero-length parts are no links


class _Problem(GapProblem):
    def __init__(self, finger, solid, pose):
        self.model = dh_chain(finger)
        self.scene = solid.params
        self.ctx = rotation_ctx(np.asarray(pose, dtype=float), solid.params, float(finger.link_radius))
        self.buf = np.empty(finger.n_joints)

    def gaps(self, a) -> np.ndarray:
        link_gaps(np.asarray(a, dtype=float), self.model, self.scene, self.ctx, self.buf)
        return np.minimum(self.buf, 10.0)

    def gap(self, a) -> float:
        return float(self.gaps(a).min())


def solve_finger(finger: SpatialFinger, solid, pose, setpoint, *, starts: int = 6) -> FingerSolution:
    """Minimum-energy displaced configuration of one spatial finger (module docstring).

    ``setpoint``: the joint set points (n_joints,) of a fully actuated finger, or the inputs
    (lead set points..., u) (n_actuators,) of a tendon-coupled one.
    """
    if finger.coupling is not None:
        return _solve_coupled(finger, solid, pose, setpoint, starts=starts)
    return solve_box_program(finger, solid, pose, setpoint, starts=starts, problem=_Problem,
                             coarse_axes=coarse_axes, open_component=open_component, result=FingerSolution)


# --- tendon-coupled fingers -----------------------------------------------------------------------------
def tendon_potential(finger: SpatialFinger, alpha, inputs) -> np.ndarray:
    """f(alpha) = sum_lead w_j (theta_j - alpha_j) + T max(0, S - e(x)) + Q(x) of a coupled finger.

    The absolute potential of the module docstring for configurations (..., n_joints) at one input
    (lead set points..., u); U* subtracts its value at the unobstructed rest.
    """
    from cagekit.kinematics.tendon import tendon_range

    cp = finger.coupling
    (rp, rd), (kp, kd) = cp.pulley_radii, cp.stiffness
    nl = finger.n_lead
    inp = np.asarray(inputs, dtype=float).reshape(-1)
    S = float(np.clip(inp[nl], 0.0, 1.0)) * tendon_range(finger.planar_tendon_finger())
    a = np.asarray(alpha, dtype=float)
    lo = finger.lo
    x1 = a[..., nl] - lo[nl]
    x2 = a[..., nl + 1] - lo[nl + 1]
    lead = ((inp[:nl] - a[..., :nl]) * finger.weights[:nl]).sum(-1)
    return lead + cp.tension * np.maximum(0.0, S - rp * x1 - rd * x2) + 0.5 * kp * x1 ** 2 + 0.5 * kd * x2 ** 2


def _solve_coupled(finger: SpatialFinger, solid, pose, inputs, *, starts: int = 6) -> FingerSolution:
    """Reference solution of one tendon-coupled spatial finger, pose and input (module docstring)."""
    from scipy import ndimage

    from cagekit.kinematics.tendon import tendon_range, unobstructed

    cp = finger.coupling
    (rp, rd), (kp, kd) = cp.pulley_radii, cp.stiffness
    T = cp.tension
    n, nl = finger.n_joints, finger.n_lead
    inp = np.asarray(inputs, dtype=float).reshape(-1)
    if inp.shape[0] != finger.n_actuators:
        raise ValueError(f"a coupled finger takes {finger.n_actuators} inputs (lead set points, then u)")
    lo, hi, w = finger.lo, finger.hi, finger.weights
    theta = np.clip(inp[:nl], lo[:nl], hi[:nl])
    u = float(np.clip(inp[nl], 0.0, 1.0))
    pf = finger.planar_tendon_finger()
    S = u * tendon_range(pf)
    inp = np.append(theta, u)
    prob = _Problem(finger, solid, pose)
    nan = np.full(n, np.nan)
    if not prob.free(lo):
        return FingerSolution(False, math.nan, nan, False)
    rest = np.concatenate([theta, unobstructed(pf, u)])
    f_rest = float(tendon_potential(finger, rest, inp))

    # Coarse pass: the lead axes cut at their set points (inserted), the tendon axes over their stops.
    sizes = coarse_sizes(finger)
    axes = coarse_axes_through(lo, hi, theta, sizes[:nl])  # theta is clipped already
    axes = [a[a <= theta[j]] for j, a in enumerate(axes)]
    axes += [np.linspace(lo[j], hi[j], sizes[j]) for j in range(nl, n)]
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    free = _mesh_gaps(finger, solid, pose, mesh) >= -TOL_CONTACT
    labels, _ = ndimage.label(free, structure=ndimage.generate_binary_structure(n, 1))
    comp = labels == labels[(0,) * n]

    if prob.free(rest):
        base = [len(axes[j]) - 1 for j in range(nl)]  # the set point is each lead axis's last value
        base += [int(np.clip(np.searchsorted(axes[j], rest[j]) - 1, 0, len(axes[j]) - 1)) for j in range(nl, n)]
        for m in range(1 << n):
            q = tuple(min(base[j] + ((m >> j) & 1), len(axes[j]) - 1) for j in range(n))
            if comp[q] and prob.path_free(mesh[q], rest):
                return FingerSolution(True, 0.0, rest, False)

    cand = np.argwhere(comp)
    vals = tendon_potential(finger, mesh[tuple(cand.T)], inp)
    order = np.argsort(vals, kind="stable")
    best_x = mesh[tuple(cand[order[0]])].copy()
    best_v = float(vals[order[0]])
    seeds = spread_seeds(cand, order, starts)

    # SLSQP over z = (alpha, a): a the tendon motor's position (module docstring).
    ex = np.zeros(n + 1)
    ex[nl], ex[nl + 1], ex[n] = rp, rd, -1.0
    off = float(rp * lo[nl] + rd * lo[nl + 1])
    links = [j for j in range(n) if finger.joints[j].collide]
    cons = [{"type": "ineq", "fun": lambda z: float(ex @ z) - off, "jac": lambda z: ex.copy()}]
    cons += [{"type": "ineq", "fun": lambda z, j=j: prob.gaps(z[:n])[j]} for j in links]
    bounds = [(lo[j], theta[j]) for j in range(nl)] + [(lo[j], hi[j]) for j in range(nl, n)] + [(0.0, S)]
    wl = w[:nl]

    def obj(z):
        x1, x2 = z[nl] - lo[nl], z[nl + 1] - lo[nl + 1]
        return float(wl @ (theta - z[:nl])) + T * (S - z[n]) + 0.5 * kp * x1 ** 2 + 0.5 * kd * x2 ** 2

    def jac(z):
        g = np.zeros(n + 1)
        g[:nl] = -wl
        g[nl] = kp * (z[nl] - lo[nl])
        g[nl + 1] = kd * (z[nl + 1] - lo[nl + 1])
        g[n] = -T
        return g

    box_lo = lo
    box_hi = np.concatenate([theta, hi[nl:]])
    for c in seeds:
        x0 = mesh[tuple(c)]
        a0 = min(S, rp * (x0[nl] - lo[nl]) + rd * (x0[nl + 1] - lo[nl + 1]))
        res = optimize.minimize(obj, np.append(x0, a0), jac=jac, method="SLSQP", bounds=bounds, constraints=cons,
                                options={"ftol": 1e-13, "maxiter": 300})
        x = np.clip(res.x[:n], box_lo, box_hi)
        if prob.gap(x) < -1e-7 or not prob.path_free(x0, x):
            continue
        v = float(tendon_potential(finger, x, inp))
        if v < best_v:
            best_v, best_x = v, x
    energy = max(0.0, best_v - f_rest)
    return FingerSolution(True, energy, best_x, energy > 0.0)
