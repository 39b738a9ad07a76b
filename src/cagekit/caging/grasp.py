"""Compiled (Numba) kernels of two-finger configurations: crossings, the minimum opening, the grasp polygon.

A two-finger hand configuration is given by the joint points of each finger, ``A`` (na + 1, 2)
and ``B`` (nb + 1, 2), point 0 the finger base and the last point the fingertip (the layout of
:func:`cagekit.kinematics.finger_points`).  The NumPy fronts in :mod:`cagekit.caging.cage` loop
these kernels over whole batches of configurations (:mod:`cagekit.caging.kernels`).

Conventions (documented here once, used by every kernel):

* **Crossing.** The fingers *cross* (interdigitate) when a link of one finger meets a link of the
  other anywhere except on the palm segment between the two bases: roots that touch on the palm
  (coincident bases at zero palm width, proximal sliders meeting at the centre) are not a crossing.
* **Grasp polygon.** ``base_A, A_1, ..., tip_A, tip_B, ..., B_1, base_B`` closed by the palm segment
  (base_B -> base_A), so its edges are the links of A, the fingertip segment, the links of B and the
  palm.  When the fingers cross, the region that encloses anything is the part between the palm and
  the *first* crossing (smallest sum of the arc lengths from the two bases): the polygon is
  truncated there, ``base_A, ..., A_i, X, B_j, ..., base_B``, and padded with copies of X so that
  every configuration has the same number of vertices (na + nb + 2; copies make zero-length edges).
* **Minimum opening.** 0 when the fingers cross; otherwise the smallest distance from a fingertip to
  a link of the other finger (closest point of the link; that is the perpendicular distance when its
  foot falls on the link, and the tip-to-tip distance is included as the end of the distal link).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.geometry.kernels import point_segment_dist, segments_intersect


@nb.njit(cache=True)
def _seg_param(px, py, ax, ay, bx, by):
    """Parameter t in [0, 1] of the point of segment ab closest to p."""
    ex = bx - ax
    ey = by - ay
    den = ex * ex + ey * ey
    if den <= 0.0:
        return 0.0
    t = ((px - ax) * ex + (py - ay) * ey) / den
    return min(max(t, 0.0), 1.0)


@nb.njit(cache=True)
def _chain_length(P, k):
    """Arc length of the first k links of chain P."""
    s = 0.0
    for i in range(k):
        s += math.sqrt((P[i + 1, 0] - P[i, 0]) ** 2 + (P[i + 1, 1] - P[i, 1]) ** 2)
    return s


@nb.njit(cache=True)
def first_crossing(A, B, tol, out):
    """The first crossing of the two fingers' links (see the module docstring).

    Returns ``(i, j)``, the crossing links of A and B, with the crossing point in ``out[0:2]``,
    or ``(-1, -1)`` when they do not cross.
    """
    na = A.shape[0] - 1
    nbl = B.shape[0] - 1
    p0x, p0y = A[0, 0], A[0, 1]
    p1x, p1y = B[0, 0], B[0, 1]
    best = np.inf
    bi = -1
    bj = -1
    for i in range(na):
        ax, ay, bx, by = A[i, 0], A[i, 1], A[i + 1, 0], A[i + 1, 1]
        for j in range(nbl):
            cx, cy, dx, dy = B[j, 0], B[j, 1], B[j + 1, 0], B[j + 1, 1]
            if (max(ax, bx) < min(cx, dx) or max(cx, dx) < min(ax, bx)
                    or max(ay, by) < min(cy, dy) or max(cy, dy) < min(ay, by)):
                continue
            if not segments_intersect(ax, ay, bx, by, cx, cy, dx, dy):
                continue
            rx = bx - ax
            ry = by - ay
            sx = dx - cx
            sy = dy - cy
            la = math.sqrt(rx * rx + ry * ry)
            lb = math.sqrt(sx * sx + sy * sy)
            den = rx * sy - ry * sx
            if abs(den) > 1e-12 * la * lb and abs(den) > 0.0:
                t = ((cx - ax) * sy - (cy - ay) * sx) / den
                u = ((cx - ax) * ry - (cy - ay) * rx) / den
                t = min(max(t, 0.0), 1.0)
                u = min(max(u, 0.0), 1.0)
                xx = ax + t * rx
                xy = ay + t * ry
            else:
                # Parallel (collinear, overlapping): the shared point nearest the two bases among
                # the end points lying on the other segment.
                xx = np.nan
                xy = np.nan
                t = 0.0
                u = 0.0
                sc = np.inf
                for k in range(4):
                    if k == 0:
                        qx, qy = ax, ay
                    elif k == 1:
                        qx, qy = bx, by
                    elif k == 2:
                        qx, qy = cx, cy
                    else:
                        qx, qy = dx, dy
                    if (point_segment_dist(qx, qy, ax, ay, bx, by) <= tol
                            and point_segment_dist(qx, qy, cx, cy, dx, dy) <= tol):
                        tk = _seg_param(qx, qy, ax, ay, bx, by)
                        uk = _seg_param(qx, qy, cx, cy, dx, dy)
                        if tk * la + uk * lb < sc:
                            sc = tk * la + uk * lb
                            t = tk
                            u = uk
                            xx = qx
                            xy = qy
                if not math.isfinite(xx):
                    continue
            # Roots touching on the palm are not a crossing.
            if point_segment_dist(xx, xy, p0x, p0y, p1x, p1y) <= tol:
                continue
            score = _chain_length(A, i) + t * la + _chain_length(B, j) + u * lb
            if score < best:
                best = score
                bi = i
                bj = j
                out[0] = xx
                out[1] = xy
    return bi, bj


@nb.njit(cache=True)
def crossed(A, B, tol):
    """True when the fingers cross (a link of A meets a link of B off the palm)."""
    x = np.empty(2)
    i, _ = first_crossing(A, B, tol, x)
    return i >= 0


@nb.njit(cache=True)
def min_opening(A, B, tol):
    """L_open of one configuration (see the module docstring)."""
    na = A.shape[0] - 1
    nbl = B.shape[0] - 1
    tax, tay = A[na, 0], A[na, 1]
    tbx, tby = B[nbl, 0], B[nbl, 1]
    d = math.sqrt((tax - tbx) ** 2 + (tay - tby) ** 2)
    for j in range(nbl):
        d = min(d, point_segment_dist(tax, tay, B[j, 0], B[j, 1], B[j + 1, 0], B[j + 1, 1]))
    for i in range(na):
        d = min(d, point_segment_dist(tbx, tby, A[i, 0], A[i, 1], A[i + 1, 0], A[i + 1, 1]))
    if d <= tol:
        return 0.0
    if crossed(A, B, tol):
        return 0.0
    return d


@nb.njit(cache=True)
def fill_polygon(A, B, i, j, x, out):
    """Fill ``out`` (na + nb + 2, 2) with the grasp polygon given the first crossing ``(i, j)`` and
    its point ``x`` (as returned by :func:`first_crossing`; ``i < 0`` when the fingers do not cross)."""
    na = A.shape[0] - 1
    nbl = B.shape[0] - 1
    k = 0
    if i < 0:
        for v in range(na + 1):
            out[k, 0] = A[v, 0]
            out[k, 1] = A[v, 1]
            k += 1
        for v in range(nbl, -1, -1):
            out[k, 0] = B[v, 0]
            out[k, 1] = B[v, 1]
            k += 1
        return
    for v in range(i + 1):
        out[k, 0] = A[v, 0]
        out[k, 1] = A[v, 1]
        k += 1
    for _ in range(na + nbl - i - j):
        out[k, 0] = x[0]
        out[k, 1] = x[1]
        k += 1
    for v in range(j, -1, -1):
        out[k, 0] = B[v, 0]
        out[k, 1] = B[v, 1]
        k += 1


@nb.njit(cache=True)
def grasp_polygon(A, B, tol, out):
    """Fill ``out`` (na + nb + 2, 2) with the grasp polygon; returns True when the fingers cross."""
    x = np.empty(2)
    i, j = first_crossing(A, B, tol, x)
    fill_polygon(A, B, i, j, x, out)
    return i >= 0
