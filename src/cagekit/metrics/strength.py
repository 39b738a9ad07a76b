"""Compiled (Numba) cage strengths of a two-finger hand's inputs at one pose (docs: The model, Caging and the
cage strength), with per-finger tables so that each pair costs tens of nanoseconds."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.caging.grasp import fill_polygon, first_crossing
from cagekit.caging.polygon import point_in_polygon, ray_crosses


@nb.njit(cache=True)
def _chain_parity(px, py, P):
    """Parity of the crossings of the ray from (px, py) toward +x with the links of chain P."""
    inside = False
    for k in range(P.shape[0] - 1):
        ax, ay = P[k, 0], P[k, 1]
        bx, by = P[k + 1, 0], P[k + 1, 1]
        if ray_crosses(px, py, ax, ay, bx, by):
            inside = not inside
    return inside


@nb.njit(cache=True)
def pose_strengths(PA, PB, q, index, diameter, contain, px, py, tol, need, s):
    """Cage strengths s[i] of every hand input at pose q: the cage strength of the documentation (The model, Caging and the cage strength)
    (L_open as in :mod:`cagekit.caging.grasp`), optionally contained (0 unless the object's reference
    point lies inside the grasp polygon).

    Per-finger work is done once per finger set point, not once per pair: link vectors with their
    inverse squared lengths (distances without divisions), bounding boxes (a pair whose boxes are
    apart cannot cross), and the even-odd parity of each finger's links for the containment ray
    (the pair adds only the fingertip segment and the palm edge).  Inputs with ``need[i]`` False
    are skipped (s[i] = 0): the caller uses it for inputs whose force is zero, where s is irrelevant.
    """
    SA = PA.shape[0]
    SB = PB.shape[0]
    na = PA.shape[2] - 1
    nbl = PB.shape[2] - 1
    # Per-finger tables: links (ax, ay, ex, ey, 1/|e|^2), tips, boxes, parities.
    LA = np.empty((SA, na, 5))
    LB = np.empty((SB, nbl, 5))
    TA = np.empty((SA, 2))
    TB = np.empty((SB, 2))
    BA = np.empty((SA, 4))
    BB = np.empty((SB, 4))
    RA = np.empty(SA, dtype=np.bool_)
    RB = np.empty(SB, dtype=np.bool_)
    for k in range(SA):
        _tables(PA[k, q], LA[k], TA[k], BA[k])
        RA[k] = _chain_parity(px, py, PA[k, q])
    for k in range(SB):
        _tables(PB[k, q], LB[k], TB[k], BB[k])
        RB[k] = _chain_parity(px, py, PB[k, q])
    # The palm edge base_B -> base_A is the same for every input.
    palm = ray_crosses(px, py, PB[0, q, 0, 0], PB[0, q, 0, 1], PA[0, q, 0, 0], PA[0, q, 0, 1])
    m = na + nbl + 2
    poly = np.empty((m, 2))
    xbuf = np.empty(2)
    for i in range(index.shape[0]):
        if not need[i]:
            s[i] = 0.0
            continue
        ia = index[i, 0]
        ib = index[i, 1]
        # Finger bounding boxes: apart, the fingers cannot cross, and their distance bounds L_open
        # from below (every tip and link lies in its box); the containment parity is tabulated.
        gx = max(BB[ib, 0] - BA[ia, 1], BA[ia, 0] - BB[ib, 1])
        gy = max(BB[ib, 2] - BA[ia, 3], BA[ia, 2] - BB[ib, 3])
        boxes = gx <= 0.0 and gy <= 0.0
        tax, tay = TA[ia, 0], TA[ia, 1]
        tbx, tby = TB[ib, 0], TB[ib, 1]
        if not boxes:
            if contain and not (RA[ia] ^ RB[ib] ^ palm ^ ray_crosses(px, py, tax, tay, tbx, tby)):
                s[i] = 0.0
                continue
            gx = max(gx, 0.0)
            gy = max(gy, 0.0)
            if gx * gx + gy * gy >= diameter * diameter:
                s[i] = 0.0
                continue
        d2 = (tax - tbx) ** 2 + (tay - tby) ** 2
        for k in range(nbl):
            d2 = min(d2, _psd2_tab(tax, tay, LB[ib, k]))
        for k in range(na):
            d2 = min(d2, _psd2_tab(tbx, tby, LA[ia, k]))
        lo = math.sqrt(d2)
        if lo >= diameter and not boxes:
            s[i] = 0.0
            continue
        ci = -1
        cj = -1
        if boxes and (lo > tol or contain):
            ci, cj = first_crossing(PA[ia, q], PB[ib, q], tol, xbuf)
        if lo <= tol or ci >= 0:
            lo = 0.0
        v = 1.0 - lo / diameter
        if v <= 0.0:
            s[i] = 0.0
            continue
        if v > 1.0:
            v = 1.0
        if contain:
            if ci >= 0:
                fill_polygon(PA[ia, q], PB[ib, q], ci, cj, xbuf, poly)
                inside = point_in_polygon(px, py, poly)
            else:
                inside = RA[ia] ^ RB[ib] ^ palm ^ ray_crosses(px, py, tax, tay, tbx, tby)
            if not inside:
                v = 0.0
        s[i] = v


@nb.njit(cache=True)
def _tables(P, L, T, Bx):
    n = P.shape[0] - 1
    xl = P[0, 0]
    xh = P[0, 0]
    yl = P[0, 1]
    yh = P[0, 1]
    for k in range(n):
        ax, ay = P[k, 0], P[k, 1]
        ex = P[k + 1, 0] - ax
        ey = P[k + 1, 1] - ay
        den = ex * ex + ey * ey
        L[k, 0] = ax
        L[k, 1] = ay
        L[k, 2] = ex
        L[k, 3] = ey
        L[k, 4] = 1.0 / den if den > 0.0 else 0.0
        xl = min(xl, P[k + 1, 0])
        xh = max(xh, P[k + 1, 0])
        yl = min(yl, P[k + 1, 1])
        yh = max(yh, P[k + 1, 1])
    T[0] = P[n, 0]
    T[1] = P[n, 1]
    Bx[0] = xl
    Bx[1] = xh
    Bx[2] = yl
    Bx[3] = yh


@nb.njit(cache=True, inline="always")
def _psd2_tab(px, py, L):
    t = ((px - L[0]) * L[2] + (py - L[1]) * L[3]) * L[4]
    t = min(max(t, 0.0), 1.0)
    dx = px - (L[0] + t * L[2])
    dy = py - (L[1] + t * L[3])
    return dx * dx + dy * dy


@nb.njit(cache=True)
def cage_strength_kernel(PA, PB, index, poses, diameter, contain, tol, out):
    """out[i, q]: cage strength of hand input i at pose q (:func:`pose_strengths`; n x Q memory).

    For figures and checks at a few poses (serial; the scores use :func:`cage_points_kernel`).
    """
    for q in range(poses.shape[0]):
        s = np.empty(index.shape[0])
        need = np.ones(index.shape[0], dtype=np.bool_)
        pose_strengths(PA, PB, q, index, diameter, contain, poses[q, 0], poses[q, 1], tol, need, s)
        out[:, q] = s
