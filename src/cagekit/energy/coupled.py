"""The shared engine for tendon-coupled (under-actuated) fingers, for any model registered with
:mod:`cagekit.energy.engine` (planar chains, DH chains).

The physics is that of :mod:`cagekit.underactuated.energy` (docs: The model, The energy forward model; Under-actuated fingers and passive caging), extended by any
number of *lead* joints with their own motors ahead of the tendon pair (a spread joint): the finger's
last two joints are revolute, closed by one tendon of excursion e = r_p x_p + r_d x_d (x = closing from
the open stops) against torsion springs Q = k_p x_p^2 / 2 + k_d x_d^2 / 2, its motor commanded to the
excursion S = u e_max (u in [0, 1]) and back-drivable with tension T.  For lead set points theta and a
tendon input u the finger settles at the admissible configuration alpha minimising

    f(alpha) = sum_lead w_j (theta_j - alpha_j) + T max(0, S - e(x)) + Q(x),   alpha_lead <= theta,

and U* = min f - f(rest), where rest = (theta, the unobstructed tendon rest of
:func:`cagekit.underactuated.tendon.unobstructed`) is the minimiser without an object.

Per pose, as in the linear engine: the free joint grid (the model's ``free_grid``) and the open
component (flood fill) -- over the tendon joints' whole ranges, as :mod:`cagekit.underactuated.energy`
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

import math

import numba as nb
import numpy as np

from cagekit.energy.engine import (borrow, config_free, free_grid, insert_setpoints, joint_grid, out_of_reach,
                                   pose_context, _IMPLS)

__all__ = ["solve_coupled_batch"]

_GOLD = 0.5 * (math.sqrt(5.0) - 1.0)


@nb.njit(cache=True)
def _move(alpha, j, target, model, scene, ctx, iters):
    """Move alpha[j] toward ``target`` (either direction) until first contact; alpha stays free."""
    a0 = alpha[j]
    if target == a0:
        return
    prev = a0
    blocked = np.nan
    for i in range(1, 5):
        t = a0 + (target - a0) * i / 4.0
        alpha[j] = t
        if config_free(alpha, model, scene, ctx):
            prev = t
        else:
            blocked = t
            break
    if not math.isfinite(blocked):
        alpha[j] = target
        return
    lo_ = prev
    hi_ = blocked
    for _ in range(iters):
        mid = 0.5 * (lo_ + hi_)
        alpha[j] = mid
        if config_free(alpha, model, scene, ctx):
            lo_ = mid
        else:
            hi_ = mid
    alpha[j] = lo_


@nb.njit(cache=True, inline="always")
def _f(alpha, theta, w, nl, lo, S, c):
    """f(alpha) of the module docstring; c = (r_p, r_d, k_p, k_d, T)."""
    v = 0.0
    for j in range(nl):
        v += w[j] * (theta[j] - alpha[j])
    x1 = alpha[nl] - lo[nl]
    x2 = alpha[nl + 1] - lo[nl + 1]
    return v + c[4] * max(0.0, S - c[0] * x1 - c[1] * x2) + 0.5 * c[2] * x1 * x1 + 0.5 * c[3] * x2 * x2


@nb.njit(cache=True, inline="always")
def _best_tendon(alpha, j, nl, lo, hi, S, c):
    """Closed-form minimiser of f over tendon joint j (nl or nl + 1) with the other one fixed."""
    o = 2 * nl + 1 - j
    xo = alpha[o] - lo[o]
    if j == nl:
        r_this, r_other, k_this = c[0], c[1], c[2]
    else:
        r_this, r_other, k_this = c[1], c[0], c[3]
    kink = (S - r_other * xo) / r_this
    v = 0.0 if kink <= 0.0 else min(c[4] * r_this / k_this, kink)
    return lo[j] + min(max(v, 0.0), hi[j] - lo[j])


@nb.njit(cache=True)
def _phi(v, j, base, out, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters):
    """f after setting tendon joint j to v and moving the other one toward its best value (at most
    ``reach``) until contact; the configuration is left in ``out``."""
    for m in range(base.shape[0]):
        out[m] = base[m]
    out[j] = v
    if not config_free(out, model, scene, ctx):
        return np.inf
    o = 2 * nl + 1 - j
    tgt = _best_tendon(out, o, nl, lo, hi, S, c)
    tgt = min(max(tgt, base[o] - reach), base[o] + reach)
    _move(out, o, tgt, model, scene, ctx, iters)
    return _f(out, theta, w, nl, lo, S, c)


@nb.njit(cache=True)
def _line_min(alpha, j, steps, theta, w, nl, lo, hi, S, c, model, scene, ctx, iters, work, cand):
    """Golden-section minimisation over tendon joint j within its free interval (1.5 grid steps around
    alpha[j]), with the other tendon joint following (:func:`_phi`); updates alpha when f drops."""
    for m in range(alpha.shape[0]):
        work[m] = alpha[m]
    _move(work, j, max(lo[j], alpha[j] - 1.5 * steps[j]), model, scene, ctx, iters)
    a = work[j]
    work[j] = alpha[j]
    _move(work, j, min(hi[j], alpha[j] + 1.5 * steps[j]), model, scene, ctx, iters)
    b = work[j]
    o = 2 * nl + 1 - j
    reach = 1.5 * steps[o]
    best = _f(alpha, theta, w, nl, lo, S, c)
    for m in range(alpha.shape[0]):
        work[m] = alpha[m]
    x1 = b - _GOLD * (b - a)
    x2 = a + _GOLD * (b - a)
    f1 = _phi(x1, j, work, cand, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters)
    if f1 < best:
        best = f1
        for m in range(alpha.shape[0]):
            alpha[m] = cand[m]
    f2 = _phi(x2, j, work, cand, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters)
    if f2 < best:
        best = f2
        for m in range(alpha.shape[0]):
            alpha[m] = cand[m]
    for _ in range(30):
        if b - a < 1e-9 * (1.0 + abs(a)):
            break
        if f1 <= f2:
            b = x2
            x2 = x1
            f2 = f1
            x1 = b - _GOLD * (b - a)
            f1 = _phi(x1, j, work, cand, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters)
            if f1 < best:
                best = f1
                for m in range(alpha.shape[0]):
                    alpha[m] = cand[m]
        else:
            a = x1
            x1 = x2
            f1 = f2
            x2 = a + _GOLD * (b - a)
            f2 = _phi(x2, j, work, cand, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters)
            if f2 < best:
                best = f2
                for m in range(alpha.shape[0]):
                    alpha[m] = cand[m]
    return best


@nb.njit(cache=True)
def _component(free, comp, queue, sizes, strides, box, nl):
    """Flood fill (face neighbours) from the open cell over free cells whose lead coordinates lie within
    ``box`` (the lead set points' cells); into ``comp``."""
    n = sizes.shape[0]
    total = free.shape[0]
    for idx in range(total):
        comp[idx] = False
    head = 0
    tail = 0
    if free[0]:
        comp[0] = True
        queue[0] = 0
        tail = 1
    while head < tail:
        idx = queue[head]
        head += 1
        for j in range(n):
            coord = (idx // strides[j]) % sizes[j]
            if coord > 0 and free[idx - strides[j]] and not comp[idx - strides[j]]:
                comp[idx - strides[j]] = True
                queue[tail] = idx - strides[j]
                tail += 1
            up = sizes[j] - 1 if j >= nl else box[j]
            if coord < up and free[idx + strides[j]] and not comp[idx + strides[j]]:
                comp[idx + strides[j]] = True
                queue[tail] = idx + strides[j]
                tail += 1


@nb.njit(cache=True)
def _path_free(a, b, q, model, scene, ctx):
    n = a.shape[0]
    for k in range(1, 9):
        t = k / 8.0
        for j in range(n):
            q[j] = a[j] + t * (b[j] - a[j])
        if not config_free(q, model, scene, ctx):
            return False
    return True


@nb.njit(cache=True, inline="always")
def _axis_index(G, sizes, j, x):
    """Index of the last value of joint j's (sorted, possibly non-uniform) axis at most x (+ slack)."""
    span = G[j, sizes[j] - 1] - G[j, 0]
    k = 0
    while k + 1 < sizes[j] and G[j, k + 1] <= x + 1e-9 * span:
        k += 1
    return k


@nb.njit(cache=True, parallel=True)
def _coupled_kernel(G, sizes, steps, lo, hi, w, nl, c, model, scene, poses, theta, kidx, S_arr, target, f_rest,
                    iters, rounds, seeds, energy, displaced):
    n = sizes.shape[0]
    total = 1
    for j in range(n):
        total *= sizes[j]
    strides = np.empty(n, dtype=np.int64)
    st = 1
    for j in range(n - 1, -1, -1):
        strides[j] = st
        st *= sizes[j]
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
    if not config_free(lo, model, scene, ctx):
        for i in range(NS):
            energy[i, p] = np.nan
            for j in range(n):
                displaced[i, p, j] = np.nan
        return
    if out_of_reach(model, scene, ctx, G, sizes):
        for i in range(NS):
            energy[i, p] = 0.0
            for j in range(n):
                displaced[i, p, j] = target[i, j]
        return
    free = np.empty(total, dtype=np.bool_)
    free_grid(G, sizes, model, scene, ctx, free)
    comp = np.zeros(total, dtype=np.bool_)
    queue = np.empty(total, dtype=np.int64)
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
            _component(free, comp, queue, sizes, strides, box, nl)
            have = True
        # (1) the unobstructed rest, admissible and joined to a component corner of its cell
        reached = False
        if config_free(target[i], model, scene, ctx):
            for m in range(1 << n):
                cell = 0
                for j in range(n):
                    k = _axis_index(G, sizes, j, target[i, j])
                    k = min(k + ((m >> j) & 1), sizes[j] - 1)
                    cell += k * strides[j]
                    corner[j] = G[j, k]
                if comp[cell] and _path_free(corner, target[i], q, model, scene, ctx):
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
                vals[idx] = _f(q, th, w, nl, lo, S, c)
            else:
                vals[idx] = np.inf
        best = np.inf
        for k in range(seeds):
            sv = np.inf
            arg = -1
            for idx in range(total):
                v = vals[idx]
                if v < sv:
                    far = True
                    for r in range(k):
                        near = True
                        for j in range(n):
                            if abs((idx // strides[j]) % sizes[j] - (seed[r] // strides[j]) % sizes[j]) >= 3:
                                near = False
                                break
                        if near:
                            far = False
                            break
                    if far:
                        sv = v
                        arg = idx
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
                    _move(cand, j, min(th[j], cand[j] + 1.5 * steps[j]), model, scene, ctx, iters)
                fc = _line_min(cand, nl + 1, steps, th, w, nl, lo, hi, S, c, model, scene, ctx, iters, work, cand2)
                fc = _line_min(cand, nl, steps, th, w, nl, lo, hi, S, c, model, scene, ctx, iters, work, cand2)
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
                        iters: int = 20, rounds: int = 3, seeds: int = 2):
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
        The unobstructed tendon rest per input (:func:`cagekit.underactuated.tendon.unobstructed`).
    sizes : (n,) int

    Returns
    -------
    energy : (S, P) float
    displaced : (S, P, n) float
    """
    if type(model) not in _IMPLS:
        raise TypeError(f"no engine model registered for {type(model).__name__}")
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
    G, sz = insert_setpoints(*joint_grid(lo, hi, sizes), theta)
    steps = np.array([np.max(np.diff(G[j, :sz[j]])) if sz[j] > 1 else 0.0 for j in range(n)])
    kidx = np.stack([np.searchsorted(G[j, :sz[j]], theta[:, j] + 1e-12, side="right") - 1 for j in range(n)],
                    axis=1).astype(np.int64)
    kidx = np.clip(kidx, 0, sz - 1)
    energy = np.empty((len(inputs), len(poses)))
    displaced = np.empty((len(inputs), len(poses), n))
    _coupled_kernel(G, sz, steps, lo, hi, np.ascontiguousarray(weights, dtype=float), nl, c, model, scene,
                    np.ascontiguousarray(poses, dtype=float), np.ascontiguousarray(theta), kidx, S_arr, target,
                    np.ascontiguousarray(f_rest), int(iters), int(rounds), int(seeds), energy, displaced)
    return energy, displaced
