"""The shared engine for tendon-coupled (under-actuated) fingers, for any model registered with
:mod:`cagekit.energy.engine` (planar chains, DH chains).

The physics is that of :mod:`cagekit.energy.tendon` (docs: The model, The energy forward model; Under-actuated fingers and passive caging), extended by any
number of *lead* joints with their own motors ahead of the tendon pair (a spread joint): the finger's
last two joints are revolute, closed by one tendon of excursion e = r_p x_p + r_d x_d (x = closing from
the open stops) against torsion springs Q = k_p x_p^2 / 2 + k_d x_d^2 / 2, its motor commanded to the
excursion S = u e_max (u in [0, 1]) and back-drivable with tension T.  For lead set points theta and a
tendon input u the finger settles at the admissible configuration alpha minimising

    f(alpha) = sum_lead w_j (theta_j - alpha_j) + T max(0, S - e(x)) + Q(x),   alpha_lead <= theta,

and U* = min f - f(rest), where rest = (theta, the unobstructed tendon rest of
:func:`cagekit.kinematics.tendon.unobstructed`) is the minimiser without an object.

Per pose, as in the linear engine: the free joint grid (the model's ``free_grid``) and the open
component (flood fill) -- over the tendon joints' whole ranges, as :mod:`cagekit.energy.tendon`
does, and within the lead joints' set points (a motor joint is never driven past its set point, the
admissibility of :mod:`cagekit.energy.engine`); then per input (1) the rest, when admissible and joined to the component,
gives 0; else (2) the best component cells (a few, 3 grid steps apart) seed (3) a continuous
refinement: lead joints are pushed toward their set points until contact; each tendon joint in turn is
minimised over its free interval (within 1.5 grid steps) by golden-section search, the other tendon
joint being moved toward its closed-form best value (f is convex along each axis) until it touches, so
the search slides along a contact.  Every move is axis-aligned and stops at first contact (bisection on
the model's ``config_free``), so the result stays admissible.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from cagekit.energy.closing import grid_strides, trivial_pose
from cagekit.energy.coupled_search import (axis_index, component, coupled_f, free_cells, line_min, move, next_seed,
                                           path_free)
from cagekit.energy.hooks import borrow, check_registered, config_free, pose_context
from cagekit.energy.jointgrids import joint_grid, setpoint_axes

__all__ = ["solve_coupled_batch"]


@nb.njit(cache=True, parallel=True)
def _coupled_kernel(G, sizes, steps, lo, hi, w, nl, c, model, scene, poses, theta, kidx, S_arr, target, f_rest,
                    iters, rounds, seeds, energy, displaced):
    total, strides = grid_strides(sizes)
    for p in nb.prange(poses.shape[0]):
        _coupled_pose(p, G, sizes, strides, total, steps, lo, hi, w, nl, c, model, scene, poses, theta, kidx, S_arr,
                      target, f_rest, iters, rounds, seeds, energy, displaced)


@nb.njit(cache=True)
def _coupled_pose(p, G, sizes, strides, total, steps, lo, hi, w, nl, c, model, scene, poses, theta, kidx, S_arr,
                  target, f_rest, iters, rounds, seeds, energy, displaced):
    model = borrow(model)
    scene = borrow(scene)
    G, sizes, strides, steps, lo, hi, w, c, theta, kidx, target = borrow((G, sizes, strides, steps, lo, hi, w, c,
                                                                          theta, kidx, target))
    n = sizes.shape[0]
    NS = S_arr.shape[0]
    ctx = pose_context(model, scene, poses[p])
    if trivial_pose(p, lo, G, sizes, model, scene, ctx, target, energy, displaced):
        return
    free, comp, queue = free_cells(G, sizes, total, model, scene, ctx)
    box = np.empty(max(nl, 1), dtype=np.int64)
    have = False
    alpha = np.empty(n)
    cand = np.empty(n)
    work = np.empty(n)
    cand2 = np.empty(n)
    corner = np.empty(n)
    q = np.empty(n)
    vals = np.empty(total)
    seed = np.empty(max(seeds, 1), dtype=np.int64)
    for i in range(NS):
        S = S_arr[i]
        th = theta[i]
        # The open component within the box of the lead set points (a motor joint is never driven past
        # its set point; the tendon joints range over their stops): recomputed when they change.
        same = have
        for j in range(nl):
            if kidx[i, j] != box[j]:
                same = False
        if not same:
            for j in range(nl):
                box[j] = kidx[i, j]
            component(free, comp, queue, sizes, strides, box, nl)
            have = True
        # (1) the unobstructed rest, admissible and joined to a component corner of its cell
        reached = False
        if config_free(target[i], model, scene, ctx):
            for m in range(1 << n):
                cell = 0
                for j in range(n):
                    k = axis_index(G, sizes, j, target[i, j])
                    k = min(k + ((m >> j) & 1), sizes[j] - 1)
                    cell += k * strides[j]
                    corner[j] = G[j, k]
                if comp[cell] and path_free(corner, target[i], q, model, scene, ctx):
                    reached = True
                    break
        if reached:
            energy[i, p] = 0.0
            for j in range(n):
                displaced[i, p, j] = target[i, j]
            continue
        # (2) component cells below the lead set points, by f
        for idx in range(total):
            ok = comp[idx]
            if ok:
                for j in range(nl):
                    if (idx // strides[j]) % sizes[j] > kidx[i, j]:
                        ok = False
                        break
            if ok:
                for j in range(n):
                    q[j] = G[j, (idx // strides[j]) % sizes[j]]
                vals[idx] = coupled_f(q, th, w, nl, lo, S, c)
            else:
                vals[idx] = np.inf
        best = np.inf
        for k in range(seeds):
            sv, arg = next_seed(vals, seed, k, sizes, strides)
            if arg < 0:
                break
            seed[k] = arg
            for j in range(n):
                cand[j] = G[j, (arg // strides[j]) % sizes[j]]
            fc = sv
            # (3) refinement
            for _ in range(rounds):
                prev = fc
                for j in range(nl - 1, -1, -1):
                    move(cand, j, min(th[j], cand[j] + 1.5 * steps[j]), model, scene, ctx, iters)
                fc = line_min(cand, nl + 1, steps, th, w, nl, lo, hi, S, c, model, scene, ctx, iters, work, cand2)
                fc = line_min(cand, nl, steps, th, w, nl, lo, hi, S, c, model, scene, ctx, iters, work, cand2)
                if prev - fc < 1e-13:
                    break
            if fc < best:
                best = fc
                for j in range(n):
                    alpha[j] = cand[j]
        energy[i, p] = max(best - f_rest[i], 0.0)
        for j in range(n):
            displaced[i, p, j] = alpha[j]


def solve_coupled_batch(model, scene, lo, hi, weights, n_lead: int, coupling, poses, inputs, rest, sizes, *,
                        iters: int = 20, rounds: int = 3, seeds: int = 2, independent: bool = False):
    """Energies of a tendon-coupled finger over poses x inputs (module docstring).

    Parameters
    ----------
    model, scene
        As for :func:`cagekit.energy.engine.solve_batch` (a registered model).
    lo, hi, weights : (n,) float
        Joint stops; motor weights tau K of the lead joints (the tendon pair's entries are unused).
    n_lead : int
        Joints ahead of the tendon pair (the last two joints).
    coupling : Coupling
    inputs : (S, n_lead + 1) float
        Lead set points, then the normalised tendon input u in [0, 1].
    rest : (S, 2) float
        The unobstructed tendon rest per input (:func:`cagekit.kinematics.tendon.unobstructed`).
    sizes : (n,) int
    independent : bool
        The lead set points are not inserted into their axes (plain uniform axes of ``sizes``), so each
        input's U* is a function of that input and the pose alone, not of the batch (every input is
        already solved on its own; the open component within its lead box depends only on its own lead
        cells).  As in :func:`cagekit.energy.engine.solve_batch` (``independent``); the cost here is
        larger: the component is cut at the lead grid value below a lead set point, so a set point
        between lead grid values can err far more than :data:`cagekit.spatial.tendon.SPREAD_TOL_MAX` (the
        case of tests/spatial/test_tendon.py::test_spread_set_point_between_grid_values: 0.15 U_max).
        Default False (the batch-dependent mode, unchanged).

    Returns
    -------
    energy : (S, P) float
    displaced : (S, P, n) float
    """
    check_registered(model)
    lo = np.ascontiguousarray(lo, dtype=float)
    hi = np.ascontiguousarray(hi, dtype=float)
    n = len(lo)
    nl = int(n_lead)
    inputs = np.asarray(inputs, dtype=float).reshape(-1, nl + 1)
    (rp, rd), (kp, kd) = coupling.pulley_radii, coupling.stiffness
    c = np.array([rp, rd, kp, kd, coupling.tension])
    e_max = rp * (hi[nl] - lo[nl]) + rd * (hi[nl + 1] - lo[nl + 1])
    S_arr = np.ascontiguousarray(np.clip(inputs[:, nl], 0.0, 1.0) * e_max)
    rest = np.asarray(rest, dtype=float).reshape(-1, 2)
    x = rest - lo[nl:]
    f_rest = coupling.tension * np.maximum(0.0, S_arr - rp * x[:, 0] - rd * x[:, 1]) + 0.5 * kp * x[:, 0] ** 2 \
        + 0.5 * kd * x[:, 1] ** 2
    theta = np.zeros((len(inputs), n))
    theta[:, :nl] = inputs[:, :nl]
    theta[:, nl:] = hi[nl:]  # unused: the tendon joints are bounded by their stops only
    target = np.ascontiguousarray(np.concatenate([inputs[:, :nl], rest], axis=1))
    # The lead set points join their axes (as in the linear engine), so a set point between two grid
    # values is not cut back to the one below; the tendon joints' theta (their upper stops) already are.
    # independent: no insertion, so the grid and each input's cells do not depend on the batch.
    G, sz, steps, kidx = setpoint_axes(*joint_grid(lo, hi, sizes), theta, insert=not independent)
    energy = np.empty((len(inputs), len(poses)))
    displaced = np.empty((len(inputs), len(poses), n))
    _coupled_kernel(G, sz, steps, lo, hi, np.ascontiguousarray(weights, dtype=float), nl, c, model, scene,
                    np.ascontiguousarray(poses, dtype=float), np.ascontiguousarray(theta), kidx, S_arr, target,
                    np.ascontiguousarray(f_rest), int(iters), int(rounds), int(seeds), energy, displaced)
    return energy, displaced
