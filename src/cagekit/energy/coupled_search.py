"""The searches of the tendon-coupled engine (:mod:`cagekit.energy.coupled`), for any registered model: moves
to first contact (bisection on the model's ``config_free``), golden-section minimisation along a tendon
joint with the other one following, the open component's flood fill and a sampled path test.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.energy.hooks import config_free, free_grid
from cagekit.energy.moves import bisect_contact

__all__ = ["move", "coupled_f", "line_min", "next_seed", "free_cells", "component", "path_free", "axis_index",
           "keep_better"]

_GOLD = 0.5 * (math.sqrt(5.0) - 1.0)


@nb.njit(cache=True, inline="always")
def keep_better(fv, best, alpha, cand):
    """min(fv, best); when fv is lower, ``cand`` is copied into ``alpha`` (the best configuration so far)."""
    if fv < best:
        for m in range(alpha.shape[0]):
            alpha[m] = cand[m]
        return fv
    return best



@nb.njit(cache=True)
def move(alpha, j, target, model, scene, ctx, iters):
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
    bisect_contact(alpha, j, prev, blocked, iters, model, scene, ctx)


@nb.njit(cache=True, inline="always")
def coupled_f(alpha, theta, w, nl, lo, S, c):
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
    move(out, o, tgt, model, scene, ctx, iters)
    return coupled_f(out, theta, w, nl, lo, S, c)


@nb.njit(cache=True)
def line_min(alpha, j, steps, theta, w, nl, lo, hi, S, c, model, scene, ctx, iters, work, cand):
    """Golden-section minimisation over tendon joint j within its free interval (1.5 grid steps around
    alpha[j]), with the other tendon joint following (:func:`_phi`); updates alpha when f drops."""
    for m in range(alpha.shape[0]):
        work[m] = alpha[m]
    move(work, j, max(lo[j], alpha[j] - 1.5 * steps[j]), model, scene, ctx, iters)
    a = work[j]
    work[j] = alpha[j]
    move(work, j, min(hi[j], alpha[j] + 1.5 * steps[j]), model, scene, ctx, iters)
    b = work[j]
    o = 2 * nl + 1 - j
    reach = 1.5 * steps[o]
    best = coupled_f(alpha, theta, w, nl, lo, S, c)
    for m in range(alpha.shape[0]):
        work[m] = alpha[m]
    x1 = b - _GOLD * (b - a)
    x2 = a + _GOLD * (b - a)
    f1 = _phi(x1, j, work, cand, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters)
    best = keep_better(f1, best, alpha, cand)
    f2 = _phi(x2, j, work, cand, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters)
    best = keep_better(f2, best, alpha, cand)
    for _ in range(30):
        if b - a < 1e-9 * (1.0 + abs(a)):
            break
        if f1 <= f2:
            b = x2
            x2 = x1
            f2 = f1
            x1 = b - _GOLD * (b - a)
            f1 = _phi(x1, j, work, cand, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters)
            best = keep_better(f1, best, alpha, cand)
        else:
            a = x1
            x1 = x2
            f1 = f2
            x2 = a + _GOLD * (b - a)
            f2 = _phi(x2, j, work, cand, theta, w, nl, lo, hi, S, c, reach, model, scene, ctx, iters)
            best = keep_better(f2, best, alpha, cand)
    return best


@nb.njit(cache=True, inline="always")
def next_seed(vals, seed, k, sizes, strides):
    """(value, cell) of the smallest of ``vals`` among the cells at least 3 grid steps (max norm) from the
    earlier seeds ``seed[:k]``; cell -1 when there is none below inf."""
    n = sizes.shape[0]
    sv = np.inf
    arg = -1
    for idx in range(vals.shape[0]):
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
    return sv, arg


@nb.njit(cache=True, inline="always")
def free_cells(G, sizes, total, model, scene, ctx):
    """The free mask of the joint grid (the model's ``free_grid``), with an empty component mask and a
    flood-fill queue (:func:`component`), each (total,)."""
    free = np.empty(total, dtype=np.bool_)
    free_grid(G, sizes, model, scene, ctx, free)
    return free, np.zeros(total, dtype=np.bool_), np.empty(total, dtype=np.int64)


@nb.njit(cache=True)
def component(free, comp, queue, sizes, strides, box, nl):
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
def path_free(a, b, q, model, scene, ctx):
    """The straight move a -> b is free at 8 even samples (a assumed free); ``q`` (n,) work buffer."""
    n = a.shape[0]
    for k in range(1, 9):
        t = k / 8.0
        for j in range(n):
            q[j] = a[j] + t * (b[j] - a[j])
        if not config_free(q, model, scene, ctx):
            return False
    return True


@nb.njit(cache=True, inline="always")
def axis_index(G, sizes, j, x):
    """Index of the last value of joint j's (sorted, possibly non-uniform) axis at most x (+ slack)."""
    span = G[j, sizes[j] - 1] - G[j, 0]
    k = 0
    while k + 1 < sizes[j] and G[j, k + 1] <= x + 1e-9 * span:
        k += 1
    return k
