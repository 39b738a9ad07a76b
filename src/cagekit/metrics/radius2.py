"""Compiled (Numba) inscribed-ball radius of a 2-D Minkowski sum by support-function refinement
(the algorithm of :mod:`cagekit.metrics.kernels`), with a small monotone-chain hull."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.caging.polygon import polygon_edge
from cagekit.metrics.support import FAIL, OK, support, support_scale


@nb.njit(cache=True)
def _hull2_small(P, n, H):
    """Convex hull (counter-clockwise, no collinear points) of P[:n] into H; returns its size."""
    # Sort indices by (x, y) (insertion sort: n is small).
    idx = np.arange(n)
    for i in range(1, n):
        j = i
        while j > 0 and (P[idx[j], 0] < P[idx[j - 1], 0]
                         or (P[idx[j], 0] == P[idx[j - 1], 0] and P[idx[j], 1] < P[idx[j - 1], 1])):
            t = idx[j]
            idx[j] = idx[j - 1]
            idx[j - 1] = t
            j -= 1
    stack = np.empty(2 * n + 1, dtype=np.int64)
    k = 0
    for i in range(n):
        p = idx[i]
        while k >= 2 and _cross2(P, stack[k - 2], stack[k - 1], p) <= 0.0:
            k -= 1
        stack[k] = p
        k += 1
    lower = k + 1
    for i in range(n - 2, -1, -1):
        p = idx[i]
        while k >= lower and _cross2(P, stack[k - 2], stack[k - 1], p) <= 0.0:
            k -= 1
        stack[k] = p
        k += 1
    m = max(k - 1, 1) if n > 0 else 0
    for i in range(m):
        H[i, 0] = P[stack[i], 0]
        H[i, 1] = P[stack[i], 1]
    return m


@nb.njit(cache=True, inline="always")
def _cross2(P, a, b, c):
    return (P[b, 0] - P[a, 0]) * (P[c, 1] - P[a, 1]) - (P[b, 1] - P[a, 1]) * (P[c, 0] - P[a, 0])


@nb.njit(cache=True)
def radius2(S, counts, tol_rel, maxit):
    """Inscribed-ball radius of the 2-D Minkowski sum of the sets; returns (radius, status)."""
    scale = support_scale(S, counts)
    for k in range(S.shape[0]):
        if counts[k] == 0:
            return 0.0, OK
    if not (scale > 0.0):
        return 0.0, OK
    tol = tol_rel * scale
    cap = maxit + 16
    C = np.empty((cap, 2))
    p = np.empty(2)
    nc = 0
    for a in range(8):
        ang = a * math.pi / 4.0
        ux = math.cos(ang)
        uy = math.sin(ang)
        support(S, counts, ux, uy, 0.0, p)
        if ux * p[0] + uy * p[1] <= tol:
            return 0.0, OK  # h(u) <= tol bounds the radius: the origin is not strictly inside
        dup = False
        for q in range(nc):
            if abs(C[q, 0] - p[0]) <= tol and abs(C[q, 1] - p[1]) <= tol:
                dup = True
                break
        if not dup:
            C[nc, 0] = p[0]
            C[nc, 1] = p[1]
            nc += 1
    if nc == 1:
        return 0.0, OK  # the extreme points in eight directions coincide: a single point
    H = np.empty((cap, 2))
    nh = _hull2_small(C, nc, H)
    if nh < 3:
        # All support points on a line: probe normal to it, both ways.
        _, _, ex, ey, ln = polygon_edge(H, 0, 2)
        nx = -ey / ln
        ny = ex / ln
        b0 = nx * H[0, 0] + ny * H[0, 1]
        support(S, counts, nx, ny, 0.0, p)
        up = nx * p[0] + ny * p[1] - b0
        C[nc, 0] = p[0]
        C[nc, 1] = p[1]
        nc += 1
        support(S, counts, -nx, -ny, 0.0, p)
        dn = b0 - (nx * p[0] + ny * p[1])
        C[nc, 0] = p[0]
        C[nc, 1] = p[1]
        nc += 1
        if up <= tol and dn <= tol:
            return 0.0, OK
        nh = _hull2_small(C, nc, H)
        if nh < 3:
            return 0.0, FAIL
    newH = np.empty((cap, 2))
    vis = np.empty(cap, dtype=np.bool_)
    for it in range(maxit):
        # Nearest edge.
        bmin = np.inf
        bi = 0
        bnx = 0.0
        bny = 0.0
        for k in range(nh):
            ax, ay, ex, ey, ln = polygon_edge(H, k, nh)
            if ln <= 0.0:
                return 0.0, FAIL
            nx = ey / ln
            ny = -ex / ln
            b = nx * ax + ny * ay
            if b < bmin:
                bmin = b
                bi = k
                bnx = nx
                bny = ny
        support(S, counts, bnx, bny, 0.0, p)
        h = bnx * p[0] + bny * p[1]
        if h <= bmin + tol:
            return (bmin if bmin > tol else 0.0), OK
        if nh + 1 >= cap:
            break
        # Insert p: drop the chain of edges that see it (contiguous on a convex polygon).
        nvis = 0
        for k in range(nh):
            ax, ay, ex, ey, ln = polygon_edge(H, k, nh)
            vis[k] = (ey * p[0] - ex * p[1]) / ln - (ey * ax - ex * ay) / ln > tol
            if vis[k]:
                nvis += 1
        if nvis == 0 or nvis == nh or not vis[bi]:
            return 0.0, FAIL
        s = bi
        while vis[(s - 1) % nh]:
            s = (s - 1) % nh
        e = bi
        while vis[(e + 1) % nh]:
            e = (e + 1) % nh
        m = 0
        k = (e + 1) % nh
        while True:
            newH[m, 0] = H[k, 0]
            newH[m, 1] = H[k, 1]
            m += 1
            if k == s:
                break
            k = (k + 1) % nh
        newH[m, 0] = p[0]
        newH[m, 1] = p[1]
        m += 1
        if m != nh - nvis + 2:
            return 0.0, FAIL  # the visible edges were not one chain: numerically degenerate
        for k in range(m):
            H[k, 0] = newH[k, 0]
            H[k, 1] = newH[k, 1]
        nh = m
    return 0.0, FAIL
