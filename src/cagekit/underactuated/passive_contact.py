"""Compiled (Numba) contact search of the passive-caging study: where the right finger of a design,
closing along its free-swing path, first touches circles (:mod:`cagekit.underactuated.passive`).

**Contact search** (the method of :mod:`cagekit.underactuated.closing`, specialised to circles).
Per design the free-swing path is tabulated once, 2048 steps of theta_p over [0, pi] (h = pi / 2048;
no trigonometry inside the search: angles within a step are turned by Taylor series, exact in
double precision).  For each centre the distance d(t) to the links is sampled on 64 coarse
intervals; an interval is searched only if the Lipschitz bound (d(a) + d(b)) / 2 - V (b - a) / 2,
per link, does not exclude a contact (V: the fastest point of the link, l_p for the proximal one,
``|l_p e'(t) + L e'(a_d)|`` at the tip for the distal one); searched intervals are split on the
table, left half first, and a table step with no sign change is split continuously until
V w / 2 < 1e-9.  In the first table step whose end touches, the crossing is taken as the step's only
one and found by regula falsi to |d - r| < 1e-10.  So a contact is missed only if it is shallower
than 1e-9, or if the circle is entered and left again within that one step before the contact found
(a graze shallower than about (V h)^2 / (8 r) < 5e-5).  The radii are searched from the largest down,
each starting where the last one touched (a larger circle is touched first).  Tests hold the kernel
to dense sampling of the path.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.underactuated.bracket import (falsi_point, illinois_update, pop_interval, push_interval,
                                           split_interval)

_COARSE = 32  # table steps per coarse interval (64 coarse intervals)
_PROX_STOP = math.pi
_DIST_STOP = math.pi / 2
#: Continuous splitting of a table step stops when V w / 2 falls below this (a shallower graze is missed).
_GRAZE = 1e-9

# Design constants travel in one vector ``dp``: base x, link lengths, free-swing ratio, the links'
# inverse squared lengths, the table step, where the distal joint reaches its stop, and the
# Lipschitz constant of the proximal link's distance.
_BX, _LP, _LD, _C, _INV1, _INV2, _H, _TSTOP, _V1 = range(9)
_NDP = 9
#: A contact is found when the distance is within this of the radius (touching: |gap| < 1e-10).
_TOL_G = 1e-10


@nb.njit(cache=True, inline="always")
def _psd(px, py, ax, ay, ex, ey, inv):
    """Distance from p to the segment a -> a + e, with inv = 1 / |e|^2 (no division)."""
    t = ((px - ax) * ex + (py - ay) * ey) * inv
    t = min(max(t, 0.0), 1.0)
    dx = px - ax - t * ex
    dy = py - ay - t * ey
    return math.sqrt(dx * dx + dy * dy)


@nb.njit(cache=True, inline="always")
def _table_d(ox, oy, tab, k, dp):
    """Distances from O to the proximal and distal links at table step k (no trigonometry)."""
    bx = dp[_BX]
    jx = tab[0, k]
    jy = tab[1, k]
    return (_psd(ox, oy, bx, 0.0, jx - bx, jy, dp[_INV1]),
            _psd(ox, oy, jx, jy, tab[2, k], tab[3, k], dp[_INV2]))


@nb.njit(cache=True, inline="always")
def _cached_d(ox, oy, tab, k, dp, cache, stamp, pid):
    """:func:`_table_d` remembered per point (``stamp[k] == pid``): the radii revisit the same steps."""
    if stamp[k] == pid:
        return cache[0, k], cache[1, k]
    d1, d2 = _table_d(ox, oy, tab, k, dp)
    cache[0, k] = d1
    cache[1, k] = d2
    stamp[k] = pid
    return d1, d2


@nb.njit(cache=True, inline="always")
def _rot(cs, sn, d):
    """(cos, sin) of an angle turned by a small d (|d| < 0.01): Taylor series, exact in double."""
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))))
    return cs * cd - sn * sd, sn * cd + cs * sd


@nb.njit(cache=True, inline="always")
def _distal_angle(t, c):
    return t + min(c * t, _DIST_STOP)


@nb.njit(cache=True, inline="always")
def _pose_local(t, ka, tab, dp):
    """Joint (jx, jy) and distal link vector (ex, ey) at t within table step ka: no trigonometry."""
    ta = ka * dp[_H]
    c1, s1 = _rot(tab[4, ka], tab[5, ka], t - ta)
    c2, s2 = _rot(tab[6, ka], tab[7, ka], _distal_angle(t, dp[_C]) - _distal_angle(ta, dp[_C]))
    return dp[_BX] + dp[_LP] * c1, dp[_LP] * s1, dp[_LD] * c2, dp[_LD] * s2


@nb.njit(cache=True, inline="always")
def _local_d(t, ka, ox, oy, tab, dp):
    jx, jy, ex, ey = _pose_local(t, ka, tab, dp)
    bx = dp[_BX]
    return _psd(ox, oy, bx, 0.0, jx - bx, jy, dp[_INV1]), _psd(ox, oy, jx, jy, ex, ey, dp[_INV2])


@nb.njit(cache=True)
def _illinois(a, b, ga, gb, r, ox, oy, ka, tab, dp):
    """Root of g = (min-link distance - r) in [a, b] (ga > 0 >= gb) within table step ka.

    Regula falsi with the Illinois modification; stops when |g| < :data:`_TOL_G` (touching, well
    inside TOL_CONTACT) or the bracket is narrower than 1e-12 rad, and returns that parameter.
    """
    side = 0
    for _ in range(60):
        m = falsi_point(a, b, ga, gb)
        d1, d2 = _local_d(m, ka, ox, oy, tab, dp)
        gm = min(d1, d2) - r
        if abs(gm) < _TOL_G:
            return m
        a, b, ga, gb, side = illinois_update(a, b, ga, gb, m, gm, side)
        if b - a <= 1e-12:
            break
    return a


@nb.njit(cache=True)
def _continuous(a, b, d1a, d2a, d1b, d2b, r, ox, oy, ka, tab, dp, v2, graze, st):
    """First contact in [a, b] (one table step) by Lipschitz-certified bisection; -1 if none.

    ``st`` (cap, 6): the stack, rows (a, b, d1a, d2a, d1b, d2b) (:mod:`cagekit.underactuated.bracket`).
    """
    v1 = dp[_V1]
    dists = st[:, 2:]
    top = push_interval(st, dists, 0, a, b, d1a, d2a, d1b, d2b)
    while top > 0:
        top, a, b, d1a, d2a, d1b, d2b = pop_interval(st, dists, top)
        w = b - a
        if min(d1b, d2b) <= r:
            # Within one table step the first crossing is the only one (module docstring).
            return _illinois(a, b, min(d1a, d2a) - r, min(d1b, d2b) - r, r, ox, oy, ka, tab, dp)
        lb = min(0.5 * (d1a + d1b) - 0.5 * v1 * w, 0.5 * (d2a + d2b) - 0.5 * v2 * w)
        if lb > r or 0.5 * max(v1, v2) * w <= graze or top + 2 > st.shape[0]:
            continue
        m = 0.5 * (a + b)
        e1, e2 = _local_d(m, ka, ox, oy, tab, dp)
        top = split_interval(st, dists, top, a, m, b, d1a, d2a, e1, e2, d1b, d2b, min(e1, e2) <= r)
    return -1.0


@nb.njit(cache=True)
def _search_table(ia, ib, d1a, d2a, d1b, d2b, r, ox, oy, tab, dp, v2, graze, sti, stc, cache, stamp, pid):
    """First contact within table steps [ia, ib] (one coarse interval): (t, step) or (-1, 0).

    The stack is ``sti`` (step indices) with ``stc`` (distances); ``_continuous`` stacks on
    ``stc[16:]``.
    """
    v1 = dp[_V1]
    h = dp[_H]
    top = push_interval(sti, stc, 0, ia, ib, d1a, d2a, d1b, d2b)
    while top > 0:
        top, ia, ib, d1a, d2a, d1b, d2b = pop_interval(sti, stc, top)
        w = (ib - ia) * h
        if min(d1b, d2b) > r:
            lb = min(0.5 * (d1a + d1b) - 0.5 * v1 * w, 0.5 * (d2a + d2b) - 0.5 * v2 * w)
            if lb > r:
                continue
        if ib - ia == 1:
            t = _continuous(ia * h, ib * h, d1a, d2a, d1b, d2b, r, ox, oy, ia, tab, dp, v2, graze, stc[16:])
            if t >= 0.0:
                return t, ia
            continue
        im = (ia + ib) // 2
        e1, e2 = _cached_d(ox, oy, tab, im, dp, cache, stamp, pid)
        top = split_interval(sti, stc, top, ia, im, ib, d1a, d2a, e1, e2, d1b, d2b, min(e1, e2) <= r)
    return -1.0, ia


@nb.njit(cache=True)
def _point_contacts(p, ox, oy, tab, dp, v2c, cd1, cd2, radii, graze, out, cfg, sti, stc, cache, stamp):
    """Contacts of the right finger with circles centred at O = point p, every radius (descending).

    ``out[ir]``: contact parameter, -1 when the finger reaches its stop untouched, -2 when the
    circle overlaps the palm; ``cfg[ir]``: (jx, jy, tx, ty) where the finger stops.  ``cd1``,
    ``cd2`` (nc + 1, n_points) hold the distances at the coarse samples.
    """
    n = tab.shape[1] - 1
    nc = cd1.shape[0] - 1
    kc = 0
    for ir in range(radii.shape[0]):
        r = radii[ir]
        cfg[ir, 0] = tab[0, n]
        cfg[ir, 1] = tab[1, n]
        cfg[ir, 2] = tab[0, n] + tab[2, n]
        cfg[ir, 3] = tab[1, n] + tab[3, n]
        if oy < r:
            out[ir] = -2.0
            continue
        found = -1.0
        if kc == 0 and min(cd1[0, p], cd2[0, p]) <= r:
            found = 0.0
            cfg[ir, 0] = tab[0, 0]
            cfg[ir, 1] = tab[1, 0]
            cfg[ir, 2] = tab[0, 0] + tab[2, 0]
            cfg[ir, 3] = tab[1, 0] + tab[3, 0]
            out[ir] = found
            continue
        while kc < nc:
            a1 = cd1[kc, p]
            a2 = cd2[kc, p]
            b1 = cd1[kc + 1, p]
            b2 = cd2[kc + 1, p]
            w = _COARSE * dp[_H]
            v2 = v2c[kc]
            if min(b1, b2) <= r or min(0.5 * (a1 + b1) - 0.5 * dp[_V1] * w, 0.5 * (a2 + b2) - 0.5 * v2 * w) <= r:
                t, ka = _search_table(kc * _COARSE, (kc + 1) * _COARSE, a1, a2, b1, b2, r, ox, oy, tab, dp, v2,
                                      graze, sti, stc, cache, stamp, p)
                if t >= 0.0:
                    found = t
                    jx, jy, ex, ey = _pose_local(t, ka, tab, dp)
                    cfg[ir, 0] = jx
                    cfg[ir, 1] = jy
                    cfg[ir, 2] = jx + ex
                    cfg[ir, 3] = jy + ey
                    break
            kc += 1
        out[ir] = found


@nb.njit(cache=True)
def _tabulate(dp, trig, tab, v2c):
    """Fill tab (8, n + 1) -- joint (x, y), distal link vector (x, y), (cos, sin) of the proximal
    and distal angles -- and v2c (nc,), the distal link's Lipschitz constant per coarse interval.

    ``trig`` (2, n + 1) holds cos and sin of the table's proximal angles (design independent); the
    distal angles are turned step by step (:func:`_rot`), re-anchored with trigonometry every 64
    steps so that rounding cannot accumulate.
    """
    n = tab.shape[1] - 1
    h = dp[_H]
    bx, lp, ld, c = dp[_BX], dp[_LP], dp[_LD], dp[_C]
    cs = 1.0
    sn = 0.0
    for k in range(n + 1):
        t = k * h
        if k % 64 == 0:
            a2 = _distal_angle(t, c)
            cs = math.cos(a2)
            sn = math.sin(a2)
        else:
            cs, sn = _rot(cs, sn, _distal_angle(t, c) - _distal_angle(t - h, c))
        tab[0, k] = bx + lp * trig[0, k]
        tab[1, k] = lp * trig[1, k]
        tab[2, k] = ld * cs
        tab[3, k] = ld * sn
        tab[4, k] = trig[0, k]
        tab[5, k] = trig[1, k]
        tab[6, k] = cs
        tab[7, k] = sn
    # A distal point at distance u from the joint moves at |l_p e'(t) + u w e'(a2)|, w = 1 + c before
    # the distal stop and 1 after; over the link the largest is at the tip, sqrt(l_p^2 + L^2 +
    # 2 l_p L cos x_d) with L = w l_d, largest where the distal closing x_d is smallest.
    for kc in range(v2c.shape[0]):
        ta = kc * _COARSE * h
        L = ld * (1.0 + c) if ta < dp[_TSTOP] else ld
        xd = min(c * ta, _DIST_STOP)
        v2c[kc] = math.sqrt(lp * lp + L * L + 2.0 * lp * L * math.cos(xd)) * (1.0 + 1e-12)


@nb.njit(cache=True, fastmath=True)
def _coarse_pass(ox, oy, tab, dp, cd1, cd2):
    """Distances at every coarse sample for every point (vectorisable: points innermost)."""
    bx = dp[_BX]
    i1 = dp[_INV1]
    i2 = dp[_INV2]
    for kc in range(cd1.shape[0]):
        k = kc * _COARSE
        jx = tab[0, k]
        jy = tab[1, k]
        ex = tab[2, k]
        ey = tab[3, k]
        for p in range(ox.shape[0]):
            cd1[kc, p] = _psd(ox[p], oy[p], bx, 0.0, jx - bx, jy, i1)
            cd2[kc, p] = _psd(ox[p], oy[p], jx, jy, ex, ey, i2)


@nb.njit(cache=True)
def _design_constants(lp, ld, pw, c, n):
    dp = np.empty(_NDP)
    dp[_BX] = 0.5 * pw
    dp[_LP] = lp
    dp[_LD] = ld
    dp[_C] = c
    dp[_INV1] = 1.0 / (lp * lp)
    dp[_INV2] = 1.0 / (ld * ld)
    dp[_H] = _PROX_STOP / n
    dp[_TSTOP] = _DIST_STOP / c
    dp[_V1] = lp * (1.0 + 1e-12)
    return dp


@nb.njit(cache=True)
def _design_table(lp, ld, pw, c, trig):
    """Per-design search data: (dp, tab, v2c).

    dp (_NDP,): :func:`_design_constants`; tab (8, n + 1) and v2c (nc,): :func:`_tabulate`, with
    n = trig.shape[1] - 1 table steps and nc = n // _COARSE coarse intervals.  Lengths in finger
    lengths, c the free-swing ratio (distal / proximal closing), trig (2, n + 1) from :func:`_trig`.
    """
    n = trig.shape[1] - 1
    dp = _design_constants(lp, ld, pw, c, n)
    tab = np.empty((8, n + 1))
    v2c = np.empty(n // _COARSE)
    _tabulate(dp, trig, tab, v2c)
    return dp, tab, v2c


@nb.njit(cache=True)
def _design_contacts(lp, ld, pw, c, radii, xs, ys, graze, trig, tc, cfg):
    """tc (2, nx, ny, nr), cfg (2, nx, ny, nr, 4): the right finger on centres (+-x_i, y_j)."""
    n = trig.shape[1] - 1
    nc = n // _COARSE
    dp, tab, v2c = _design_table(lp, ld, pw, c, trig)
    nx = xs.shape[0]
    ny = ys.shape[0]
    r_min = radii[radii.shape[0] - 1]
    j0 = 0
    while j0 < ny and ys[j0] < r_min:
        j0 += 1
    m = ny - j0
    ox = np.empty(2 * nx * m)
    oy = np.empty(2 * nx * m)
    for s in range(2):
        sg = 1.0 if s == 0 else -1.0
        for i in range(nx):
            for j in range(m):
                q = (s * nx + i) * m + j
                ox[q] = sg * xs[i]
                oy[q] = ys[j0 + j]
    cd1 = np.empty((nc + 1, ox.shape[0]))
    cd2 = np.empty((nc + 1, ox.shape[0]))
    _coarse_pass(ox, oy, tab, dp, cd1, cd2)
    sti = np.empty((64, 2), dtype=np.int64)
    stc = np.empty((64 + 16 + 128, 6))
    cache = np.empty((2, n + 1))
    stamp = np.full(n + 1, -1, dtype=np.int64)
    for s in range(2):
        for i in range(nx):
            for j in range(j0):
                for ir in range(radii.shape[0]):
                    tc[s, i, j, ir] = -2.0
                    for q in range(4):
                        cfg[s, i, j, ir, q] = np.nan
            for j in range(m):
                q = (s * nx + i) * m + j
                _point_contacts(q, ox[q], oy[q], tab, dp, v2c, cd1, cd2, radii, graze, tc[s, i, j0 + j],
                                cfg[s, i, j0 + j], sti, stc, cache, stamp)
