"""Certified joint-space moves and the contact refinement of :mod:`cagekit.energy.engine` (steps 4 and the
certified moves of its docstring), for any registered model.

A move is certified collision-free by the links' gap bounds (:func:`cagekit.energy.hooks.gap_from`): the
interval is halved on a small explicit stack (:func:`_interval_stack`, :func:`_split`) until each piece's
end gaps cover the largest link motion over it.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.hooks import config_free, gap_from

__all__ = ["PUSH_STEPS", "CERT_DEPTH", "EDGE_DEPTH", "push", "move_free", "refine", "bisect_contact"]

#: Refinement pushes reach this many grid steps past the grid optimum: the conservative
#: reachability pass can stop a cell or two short of a contact, and the push recovers it exactly.
PUSH_STEPS = 3.0
#: Straight joint-space moves (pushes, moves between neighbouring grid cells) are certified
#: collision-free by the links' gap bounds: a move whose end gaps add up to at least the largest
#: link motion along it cannot collide, otherwise it is halved, down to 2**-CERT_DEPTH of a push
#: (2**-EDGE_DEPTH of a grid edge).  Only an interval at that depth that is still close to the
#: object is taken on its end samples, so an overlap shallower than about half the link motion
#: over such an interval (~1e-3 finger lengths per push, ~2e-4 per grid edge) could slip through.
CERT_DEPTH = 8
EDGE_DEPTH = 5


@nb.njit(cache=True, inline="always")
def _interval_stack(depth, t0, t1, g0, g1):
    """Stack of (t0, t1, gap at t0, gap at t1, depth) intervals for ``depth`` halvings, holding [t0, t1]."""
    t0s = np.empty(depth + 2)
    t1s = np.empty(depth + 2)
    g0s = np.empty(depth + 2)
    g1s = np.empty(depth + 2)
    ds = np.empty(depth + 2, dtype=np.int64)
    t0s[0] = t0
    t1s[0] = t1
    g0s[0] = g0
    g1s[0] = g1
    ds[0] = 0
    return t0s, t1s, g0s, g1s, ds


@nb.njit(cache=True, inline="always")
def bisect_contact(alpha, j, lo_, hi_, iters, model, scene, ctx):
    """alpha[j] free at ``lo_``, not at ``hi_`` (either order): ``iters`` bisection steps, alpha[j] left at the
    free end."""
    for _ in range(iters):
        mid = 0.5 * (lo_ + hi_)
        alpha[j] = mid
        if config_free(alpha, model, scene, ctx):
            lo_ = mid
        else:
            hi_ = mid
    alpha[j] = lo_


@nb.njit(cache=True, inline="always")
def _split(t0s, t1s, g0s, g1s, ds, sp, t0, tm, t1, g0, gm, g1, d):
    """Push the halves of [t0, t1] (gaps g0, gm, g1 at t0, tm, t1) at depth d + 1; returns the new top.

    The right half goes below the left one: the left half is searched first.
    """
    t0s[sp] = tm
    t1s[sp] = t1
    g0s[sp] = gm
    g1s[sp] = g1
    ds[sp] = d + 1
    t0s[sp + 1] = t0
    t1s[sp + 1] = tm
    g0s[sp + 1] = g0
    g1s[sp + 1] = gm
    ds[sp + 1] = d + 1
    return sp + 2


@nb.njit(cache=True)
def push(alpha, j, limit, model, scene, ctx, iters, lever):
    """Increase alpha[j] toward ``limit`` until first contact (alpha stays admissible).

    The interval is halved, left half first, until each piece is certified collision-free by its
    end gaps (links j.. move at most lever[j] per unit of joint j) or reaches CERT_DEPTH; the first
    piece at that depth whose right end collides holds the first contact, found by bisection.
    """
    a0 = alpha[j]
    if limit <= a0:
        return
    L = lever[j]
    g0 = gap_from(alpha, j, model, scene, ctx)
    alpha[j] = limit
    g1 = gap_from(alpha, j, model, scene, ctx)
    t0s, t1s, g0s, g1s, ds = _interval_stack(CERT_DEPTH, a0, limit, g0, g1)
    sp = 1
    while sp > 0:
        sp -= 1
        t0, t1, ga, gb, d = t0s[sp], t1s[sp], g0s[sp], g1s[sp], ds[sp]
        if gb >= -TOL_CONTACT and ga + gb >= L * (t1 - t0):
            continue
        if d >= CERT_DEPTH:
            if gb >= -TOL_CONTACT:
                continue
            bisect_contact(alpha, j, t0, t1, iters, model, scene, ctx)
            return
        tm = 0.5 * (t0 + t1)
        alpha[j] = tm
        gm = gap_from(alpha, j, model, scene, ctx)
        sp = _split(t0s, t1s, g0s, g1s, ds, sp, t0, tm, t1, ga, gm, gb, d)
    alpha[j] = limit


@nb.njit(cache=True)
def move_free(a, b, lever, depth, model, scene, ctx):
    """The straight joint-space move a -> b is collision-free (a assumed free), certified by gaps.

    Links from the first joint that moves on can move at most ``sum_j lever[j] |b_j - a_j|``; the
    move is halved until each piece's end gaps add up to its share of that bound, and pieces at
    ``depth`` halvings are taken on their end samples.
    """
    n = a.shape[0]
    j0 = n
    mv = 0.0
    for j in range(n):
        dj = abs(b[j] - a[j])
        if dj > 0.0:
            j0 = min(j0, j)
            mv += lever[j] * dj
    if j0 == n:
        return True
    q = np.empty(n)
    ga = gap_from(a, j0, model, scene, ctx)
    gb = gap_from(b, j0, model, scene, ctx)
    if gb < -TOL_CONTACT:
        return False
    t0s, t1s, g0s, g1s, ds = _interval_stack(depth, 0.0, 1.0, ga, gb)
    sp = 1
    while sp > 0:
        sp -= 1
        t0, t1, g0, g1, d = t0s[sp], t1s[sp], g0s[sp], g1s[sp], ds[sp]
        if g0 + g1 >= mv * (t1 - t0) or d >= depth:
            continue
        tm = 0.5 * (t0 + t1)
        for j in range(n):
            q[j] = a[j] + tm * (b[j] - a[j])
        gm = gap_from(q, j0, model, scene, ctx)
        if gm < -TOL_CONTACT:
            return False
        sp = _split(t0s, t1s, g0s, g1s, ds, sp, t0, tm, t1, g0, gm, g1, d)
    return True


@nb.njit(cache=True)
def refine(alpha, theta, steps, lo, w, model, scene, ctx, iters, lever, pmax):
    """Two sweeps of single-joint pushes toward theta (distal joint first), then trade moves.

    ``pmax`` receives the componentwise largest configuration on the path from the start (the
    pushes only close joints, so that is the result or a state a trade move backed away from).
    """
    n = alpha.shape[0]
    for sweep in range(2):
        for j in range(n - 1, -1, -1):
            lim = min(theta[j], alpha[j] + PUSH_STEPS * steps[j])
            push(alpha, j, lim, model, scene, ctx, iters, lever)
    for m in range(n):
        pmax[m] = alpha[m]
    _trade(alpha, theta, steps, lo, w, model, scene, ctx, iters, lever, pmax)
    for m in range(n):
        pmax[m] = max(pmax[m], alpha[m])


@nb.njit(cache=True)
def _trade(alpha, theta, steps, lo, w, model, scene, ctx, iters, lever, pmax):
    """Trade moves along the contact.

    Single-joint pushes stop where each joint alone is blocked, but the optimum often lies further
    along the contact: backing one joint off lets another (more heavily weighted) one close further.
    For each ordered pair (k, j), joint k backs off by one grid step (collision-free at half and full
    step), j is pushed toward theta, then k is pushed back; the move is kept when w . alpha grows.
    Without it the error is about one grid cell (p99 ~1% of U_max on random 3-joint R/P fingers);
    with it, a few tenths of a percent, for ~20% more refinement time.
    """
    n = alpha.shape[0]
    trial = np.empty(n)
    for k in range(n):
        for j in range(n):
            if j == k or alpha[j] >= theta[j]:
                continue
            back = max(alpha[k] - steps[k], lo[k])
            if back >= alpha[k]:
                continue
            for m in range(n):
                trial[m] = alpha[m]
            trial[k] = 0.5 * (alpha[k] + back)
            if not config_free(trial, model, scene, ctx):
                continue
            trial[k] = back
            if not config_free(trial, model, scene, ctx):
                continue
            push(trial, j, min(theta[j], trial[j] + PUSH_STEPS * steps[j]), model, scene, ctx, iters, lever)
            push(trial, k, min(theta[k], trial[k] + PUSH_STEPS * steps[k]), model, scene, ctx, iters, lever)
            v0 = 0.0
            v1 = 0.0
            for m in range(n):
                v0 += w[m] * alpha[m]
                v1 += w[m] * trial[m]
            if v1 > v0:
                for m in range(n):
                    pmax[m] = max(pmax[m], alpha[m])
                    alpha[m] = trial[m]
