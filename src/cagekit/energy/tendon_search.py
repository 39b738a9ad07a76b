"""The one-dimensional searches of the planar tendon engine (:mod:`cagekit.energy.tendon`): a move to first
contact by regula falsi on the signed gap, and Brent's method along one joint with the other following.

The finger is a :class:`~cagekit.energy.planar.PlanarChain` with its scene and pose context (the hooks of
:mod:`cagekit.energy.planar`); the gaps are the exact ones of :func:`cagekit.energy.cspace.config_gap`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.coupled_search import keep_better
from cagekit.energy.cspace import config_gap

__all__ = ["tendon_f", "line_min"]

_GOLDEN = 0.5 * (math.sqrt(5.0) - 1.0)


@nb.njit(cache=True, inline="always")
def _gap(alpha, model, scene, ctx):
    """Exact smallest signed link gap of ``alpha`` at the pose of ``ctx`` (px, py, cos, sin, rho)."""
    return config_gap(alpha, model.types, model.lengths, model.angles, model.base_r, model.sign, scene[0], scene[1],
                      scene[2], ctx[0], ctx[1], ctx[2], ctx[3])


@nb.njit(cache=True, inline="always")
def tendon_f(x1, x2, S, T, rp, rd, kp, kd):
    """f_S of closings (x1, x2) (:mod:`cagekit.energy.tendon`)."""
    return T * max(0.0, S - rp * x1 - rd * x2) + 0.5 * kp * x1 * x1 + 0.5 * kd * x2 * x2


@nb.njit(cache=True, inline="always")
def _best_other(xo, S, T, r_this, r_other, k_this, span):
    """Closed-form minimiser of f over one joint's closing with the other fixed at xo (convex, 1-D)."""
    kink = (S - r_other * xo) / r_this
    if kink <= 0.0:
        v = 0.0
    else:
        v = min(T * r_this / k_this, kink)
    return min(max(v, 0.0), span)


@nb.njit(cache=True)
def _move(alpha, j, target, model, scene, ctx, iters):
    """Move alpha[j] toward ``target`` until first contact (alpha stays collision-free).

    Four sub-steps find the first blocked one; regula falsi (Illinois) on the signed gap then finds
    the contact to |gap| < 1e-11 (``iters`` iterations at most).
    """
    a0 = alpha[j]
    if target == a0:
        return
    g_prev = _gap(alpha, model, scene, ctx)
    prev = a0
    blocked = np.nan
    g_blk = 0.0
    nsub = 4
    for i in range(1, nsub + 1):
        t = a0 + (target - a0) * i / nsub
        alpha[j] = t
        g = _gap(alpha, model, scene, ctx)
        if g >= -TOL_CONTACT:
            prev = t
            g_prev = g
        else:
            blocked = t
            g_blk = g
            break
    if not math.isfinite(blocked):
        alpha[j] = target
        return
    # Root of the gap between prev (free) and blocked; keep the free end.
    fa = g_prev
    fb = g_blk
    xa = prev
    xb = blocked
    side = 0
    for _ in range(iters):
        m = xb - fb * (xb - xa) / (fb - fa)
        if not ((xa < m < xb) or (xb < m < xa)):
            m = 0.5 * (xa + xb)
        alpha[j] = m
        gm = _gap(alpha, model, scene, ctx)
        if gm >= -TOL_CONTACT:
            xa = m
            fa = gm
            if side == -1:
                fb *= 0.5
            side = -1
            if gm < 1e-11:
                break
        else:
            xb = m
            fb = gm
            if side == 1:
                fa *= 0.5
            side = 1
        if abs(xb - xa) < 1e-13:
            break
    alpha[j] = xa


@nb.njit(cache=True)
def _phi(v, j, oc, reach, out, lo, hi, S, T, rp, rd, kp, kd, model, scene, ctx, iters):
    """f after setting joint j to v (other joint at oc) and moving the other joint toward its
    closed-form best value, at most ``reach`` (short moves cannot tunnel through the object), until
    contact; the configuration is left in ``out``."""
    o = 1 - j
    out[j] = v
    out[o] = oc
    if j == 0:
        xo = _best_other(v - lo[0], S, T, rd, rp, kd, hi[1] - lo[1]) + lo[1]
    else:
        xo = _best_other(v - lo[1], S, T, rp, rd, kp, hi[0] - lo[0]) + lo[0]
    xo = min(max(xo, oc - reach), oc + reach)
    _move(out, o, xo, model, scene, ctx, iters)
    return tendon_f(out[0] - lo[0], out[1] - lo[1], S, T, rp, rd, kp, kd)


@nb.njit(cache=True)
def line_min(alpha, j, radius, reach, lo, hi, S, T, rp, rd, kp, kd, model, scene, ctx, iters, work):
    """One refinement step: Brent's minimisation over joint j (within its free interval around
    alpha[j], at most ``radius`` away), the other joint moved toward its closed-form best value (at
    most ``reach``) until contact (:func:`_phi`).

    Updates ``alpha`` when that lowers f; returns f at alpha.
    """
    o = 1 - j
    x0 = alpha[j]
    oc = alpha[o]
    # The free interval of joint j along the current value of the other joint.
    work[0] = alpha[0]
    work[1] = alpha[1]
    _move(work, j, max(lo[j], x0 - radius), model, scene, ctx, iters)
    a = work[j]
    work[j] = x0
    _move(work, j, min(hi[j], x0 + radius), model, scene, ctx, iters)
    b = work[j]
    cand = work
    best = tendon_f(alpha[0] - lo[0], alpha[1] - lo[1], S, T, rp, rd, kp, kd)
    # Brent's method (golden section with parabolic steps), started at x0.
    x = x0
    fx = _phi(x, j, oc, reach, cand, lo, hi, S, T, rp, rd, kp, kd, model, scene, ctx, iters)
    best = keep_better(fx, best, alpha, cand)
    w = x
    v = x
    fw = fx
    fv = fx
    d = 0.0
    e = 0.0
    cg = 1.0 - _GOLDEN
    for _ in range(40):
        xm = 0.5 * (a + b)
        tol1 = 1e-8 + 1e-10 * abs(x)
        tol2 = 2.0 * tol1
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            break
        use_golden = True
        if abs(e) > tol1:
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            pp = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                pp = -pp
            q = abs(q)
            if abs(pp) < abs(0.5 * q * e) and pp > q * (a - x) and pp < q * (b - x):
                e = d
                d = pp / q
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = tol1 if xm >= x else -tol1
                use_golden = False
        if use_golden:
            e = (a - x) if x >= xm else (b - x)
            d = cg * e
        u = x + d if abs(d) >= tol1 else x + (tol1 if d > 0 else -tol1)
        fu = _phi(u, j, oc, reach, cand, lo, hi, S, T, rp, rd, kp, kd, model, scene, ctx, iters)
        best = keep_better(fu, best, alpha, cand)
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v = w
            fv = fw
            w = x
            fw = fx
            x = u
            fx = fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v = w
                fv = fw
                w = u
                fw = fu
            elif fu <= fv or v == x or v == w:
                v = u
                fv = fu
    return best
