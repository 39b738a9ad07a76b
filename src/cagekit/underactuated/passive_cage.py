"""Compiled (Numba) cage test and scoring loops of the passive-caging study (:mod:`cagekit.underactuated.passive`):
c_q and the cage region of each starting position from both fingers' stops, and c_T over a design batch."""

from __future__ import annotations

import numba as nb
import numpy as np

from cagekit.caging.grasp import first_crossing, grasp_polygon, min_opening
from cagekit.caging.polygon import point_in_polygon
from cagekit.constants import TOL_CONTACT
from cagekit.underactuated.passive_contact import _design_contacts


@nb.njit(cache=True)
def _cage_region(A, B, tol, poly, xbuf):
    """The cage region of a two-finger configuration in ``poly``; returns its vertex count.

    When the fingers cross, the grasp polygon truncated at their first crossing
    (:func:`cagekit.caging.grasp.grasp_polygon`).  Otherwise the part of the grasp polygon cut off
    by the minimum opening: the segment from the fingertip that realises L_open to its closest
    point on the other finger (tip-to-tip is the case where that point is the other tip).
    """
    na = A.shape[0] - 1
    nb_ = B.shape[0] - 1
    i, _ = first_crossing(A, B, tol, xbuf)
    if i >= 0:
        grasp_polygon(A, B, tol, poly)
        return na + nb_ + 2
    best = np.inf
    which = 0  # 0: tip of B to a link of A; 1: tip of A to a link of B
    link = 0
    px = 0.0
    py = 0.0
    for side in range(2):
        P = A if side == 0 else B
        Q = B if side == 0 else A
        nq = nb_ if side == 0 else na
        np_ = na if side == 0 else nb_
        tx = Q[nq, 0]
        ty = Q[nq, 1]
        for k in range(np_):
            ax = P[k, 0]
            ay = P[k, 1]
            ex = P[k + 1, 0] - ax
            ey = P[k + 1, 1] - ay
            den = ex * ex + ey * ey
            t = 0.0 if den <= 0.0 else min(max(((tx - ax) * ex + (ty - ay) * ey) / den, 0.0), 1.0)
            cx = ax + t * ex
            cy = ay + t * ey
            d = (tx - cx) ** 2 + (ty - cy) ** 2
            if d < best:
                best = d
                which = side
                link = k
                px = cx
                py = cy
    # A0..A_ka, foot, B_kb..B0: B's tip to A's link `link` (A0..A_link, foot, B_tip..B0) or A's tip
    # to B's link `link` (A0..A_tip, foot, B_link..B0).
    ka = link if which == 0 else na
    kb = nb_ if which == 0 else link
    m = 0
    for v in range(ka + 1):
        poly[m, 0] = A[v, 0]
        poly[m, 1] = A[v, 1]
        m += 1
    poly[m, 0] = px
    poly[m, 1] = py
    m += 1
    for v in range(kb, -1, -1):
        poly[m, 0] = B[v, 0]
        poly[m, 1] = B[v, 1]
        m += 1
    return m


@nb.njit(cache=True)
def _pair_quality(bx, ox, oy, r, tr, tl, cr, cl, require_contact, A, B, poly, xbuf):
    """c_q of one starting position from both fingers' stops (right: ``tr``, ``cr``; left: the
    right finger's on the mirrored centre, ``tl``, ``cl``).  NaN: not a starting position (or, with
    ``require_contact``, a finger untouched); inf: the centre lies outside the cage region."""
    if tr == -2.0 or tl == -2.0:
        return np.nan  # the circle overlaps the palm: not a starting position
    if require_contact and (tr < 0.0 or tl < 0.0):
        return np.nan
    A[0, 0] = bx
    A[0, 1] = 0.0
    A[1, 0] = cr[0]
    A[1, 1] = cr[1]
    A[2, 0] = cr[2]
    A[2, 1] = cr[3]
    # The left finger on (x, y) is the mirror image of the right finger on (-x, y).
    B[0, 0] = -bx
    B[0, 1] = 0.0
    B[1, 0] = -cl[0]
    B[1, 1] = cl[1]
    B[2, 0] = -cl[2]
    B[2, 1] = cl[3]
    cq = min_opening(A, B, TOL_CONTACT) / (2.0 * r)
    if cq > 1.0:
        return cq
    m = _cage_region(A, B, TOL_CONTACT, poly, xbuf)
    if not point_in_polygon(ox, oy, poly[:m]):
        return np.inf  # beyond the opening (or touched from outside): no cage
    return cq


@nb.njit(cache=True)
def _score_from_contacts(pw, radii, xs, ys, tc, cfg, require_contact, parts, counts, cq_out):
    bx = 0.5 * pw
    A = np.empty((3, 2))
    B = np.empty((3, 2))
    poly = np.empty((6, 2))
    xbuf = np.empty(2)
    for ir in range(radii.shape[0]):
        parts[ir] = 0.0
        counts[ir] = 0
    for i in range(xs.shape[0]):
        for j in range(ys.shape[0]):
            for ir in range(radii.shape[0]):
                cq = _pair_quality(bx, xs[i], ys[j], radii[ir], tc[0, i, j, ir], tc[1, i, j, ir], cfg[0, i, j, ir],
                                   cfg[1, i, j, ir], require_contact, A, B, poly, xbuf)
                cq_out[i, j, ir] = cq
                if cq <= 1.0:
                    parts[ir] += 1.0 - cq
                    counts[ir] += 1


@nb.njit(cache=True)
def _qualities(pw, ox, oy, radii, t_r, c_r, t_l, c_l, require_contact, out):
    A = np.empty((3, 2))
    B = np.empty((3, 2))
    poly = np.empty((6, 2))
    xbuf = np.empty(2)
    for m in range(ox.shape[0]):
        for ir in range(radii.shape[0]):
            out[m, ir] = _pair_quality(0.5 * pw, ox[m], oy[m], radii[ir], t_r[m, ir], t_l[m, ir], c_r[m, ir],
                                       c_l[m, ir], require_contact, A, B, poly, xbuf)


@nb.njit(cache=True)
def _score_one(lp, ld, pw, c, radii, xs, ys, graze, require_contact, trig, parts, counts):
    nx = xs.shape[0]
    ny = ys.shape[0]
    nr = radii.shape[0]
    tc = np.empty((2, nx, ny, nr))
    cfg = np.empty((2, nx, ny, nr, 4))
    cq = np.empty((nx, ny, nr))
    _design_contacts(lp, ld, pw, c, radii, xs, ys, graze, trig, tc, cfg)
    _score_from_contacts(pw, radii, xs, ys, tc, cfg, require_contact, parts, counts, cq)


@nb.njit(cache=True, parallel=True)
def _score_batch(P, radii, xs, ys, graze, require_contact, trig, parts, counts):
    """P (n, 7) designs (r_p, r_d, k_p, k_d, l_p, l_d, p_w); parts / counts (n, nr), radii descending."""
    for k in nb.prange(P.shape[0]):
        c = (P[k, 2] * P[k, 1]) / (P[k, 3] * P[k, 0])
        _score_one(P[k, 4], P[k, 5], P[k, 6], c, radii, xs, ys, graze, require_contact, trig, parts[k], counts[k])


@nb.njit(cache=True)
def _score_serial(P, radii, xs, ys, graze, require_contact, trig, parts, counts):
    for k in range(P.shape[0]):
        c = (P[k, 2] * P[k, 1]) / (P[k, 3] * P[k, 0])
        _score_one(P[k, 4], P[k, 5], P[k, 6], c, radii, xs, ys, graze, require_contact, trig, parts[k], counts[k])
