"""Compiled (Numba) kernels of closed polygons V (m, 2): edges, the even-odd inside test, the
distance to the boundary and the largest inscribed circle."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.geometry.kernels import point_segment_dist


@nb.njit(cache=True, inline="always")
def polygon_edge(V, k, m):
    """Edge k of the closed polygon V[:m]: start (ax, ay), vector (ex, ey) to vertex (k + 1) % m, length."""
    ax, ay = V[k, 0], V[k, 1]
    bx, by = V[(k + 1) % m, 0], V[(k + 1) % m, 1]
    ex = bx - ax
    ey = by - ay
    return ax, ay, ex, ey, math.sqrt(ex * ex + ey * ey)


@nb.njit(cache=True, inline="always")
def ray_crosses(px, py, ax, ay, bx, by):
    """True when the ray from (px, py) toward +x crosses the segment ab (the even-odd rule's step)."""
    if (ay > py) != (by > py):
        return px < ax + (py - ay) * (bx - ax) / (by - ay)
    return False


@nb.njit(cache=True)
def point_in_polygon(px, py, V):
    """Even-odd rule: True when (px, py) is inside the closed polygon V (m, 2)."""
    m = V.shape[0]
    inside = False
    for k in range(m):
        ax, ay = V[k, 0], V[k, 1]
        bx, by = V[(k + 1) % m, 0], V[(k + 1) % m, 1]
        if ray_crosses(px, py, ax, ay, bx, by):
            inside = not inside
    return inside


@nb.njit(cache=True)
def boundary_distance(px, py, V):
    """Distance from (px, py) to the boundary of the closed polygon V (m, 2)."""
    m = V.shape[0]
    d = np.inf
    for k in range(m):
        d = min(d, point_segment_dist(px, py, V[k, 0], V[k, 1], V[(k + 1) % m, 0], V[(k + 1) % m, 1]))
    return d


@nb.njit(cache=True)
def _consider(cx, cy, V, best, centre):
    """Score a candidate centre: its boundary distance when inside the polygon."""
    if not (math.isfinite(cx) and math.isfinite(cy)):
        return best
    if not point_in_polygon(cx, cy, V):
        return best
    d = boundary_distance(cx, cy, V)
    if d > best:
        centre[0] = cx
        centre[1] = cy
        return d
    return best


@nb.njit(cache=True)
def inscribed_circle(V, tol, centre):
    """Largest circle inside the closed polygon V (m, 2); returns its radius, centre in ``centre``.

    Candidates are the circles tangent to three *sites*: edge lines (signed distance measured on
    the polygon's inner side) and reflex vertices (points).  Every maximum of the distance to the
    boundary over the interior is such a point (a vertex of the medial axis), so the best candidate
    that lies inside, scored by its exact distance to the boundary, is the answer.  Flat or empty
    polygons give radius 0 with the centre at the vertex mean.
    """
    m = V.shape[0]
    centre[0] = 0.0
    centre[1] = 0.0
    for k in range(m):
        centre[0] += V[k, 0] / m
        centre[1] += V[k, 1] / m
    area2 = 0.0
    scale = 0.0
    for k in range(m):
        ax, ay = V[k, 0], V[k, 1]
        bx, by = V[(k + 1) % m, 0], V[(k + 1) % m, 1]
        area2 += ax * by - ay * bx
        scale = max(scale, math.sqrt((bx - ax) ** 2 + (by - ay) ** 2))
    if not (scale > 0.0) or abs(area2) <= 1e-12 * scale * scale or not math.isfinite(area2):
        return 0.0
    orient = 1.0 if area2 > 0.0 else -1.0
    eps = max(tol, 1e-12 * scale)
    # Sites: kind 0 = line (nx, ny, offset) with n the inward unit normal; kind 1 = point (x, y).
    kind = np.empty(2 * m, dtype=np.int64)
    s0 = np.empty(2 * m)
    s1 = np.empty(2 * m)
    s2 = np.empty(2 * m)
    ns = 0
    for k in range(m):
        ax, ay, ex, ey, ln = polygon_edge(V, k, m)
        if ln <= eps:
            continue
        nx = -orient * ey / ln
        ny = orient * ex / ln
        kind[ns] = 0
        s0[ns] = nx
        s1[ns] = ny
        s2[ns] = nx * ax + ny * ay
        ns += 1
    for k in range(m):
        # Reflex test with the nearest distinct neighbours (copies make zero-length edges).
        px_, py_ = V[k, 0], V[k, 1]
        kp = (k - 1) % m
        if abs(V[kp, 0] - px_) <= eps and abs(V[kp, 1] - py_) <= eps:
            continue  # not the first of a run of copies
        found = False
        q = k
        for step in range(1, m):
            q = (k - step) % m
            if math.sqrt((V[q, 0] - px_) ** 2 + (V[q, 1] - py_) ** 2) > eps:
                found = True
                break
        if not found:
            continue
        r_ = k
        for step in range(1, m):
            r_ = (k + step) % m
            if math.sqrt((V[r_, 0] - px_) ** 2 + (V[r_, 1] - py_) ** 2) > eps:
                break
        e1x = px_ - V[q, 0]
        e1y = py_ - V[q, 1]
        e2x = V[r_, 0] - px_
        e2y = V[r_, 1] - py_
        if orient * (e1x * e2y - e1y * e2x) < 0.0:
            kind[ns] = 1
            s0[ns] = px_
            s1[ns] = py_
            s2[ns] = 0.0
            ns += 1
    best = 0.0
    M = np.empty((3, 3))
    rhs = np.empty(3)
    for a in range(ns):
        for b in range(a + 1, ns):
            for c in range(b + 1, ns):
                best = _triplet(a, b, c, kind, s0, s1, s2, V, best, centre, M, rhs)
    return best


@nb.njit(cache=True)
def _triplet(a, b, c, kind, s0, s1, s2, V, best, centre, M, rhs):
    """Candidate centres of the circles tangent to sites a, b, c (see :func:`inscribed_circle`).

    Unknowns x = (cx, cy, r).  A line site gives n . c - r = offset; two point sites p, q give the
    bisector 2 (q - p) . c = |q|^2 - |p|^2.  Three linear rows: solve.  Two rows (one or more point
    sites): x = x0 + t v on the solution line, and |c(t) - p|^2 = r(t)^2 is a quadratic in t.
    """
    idx = (a, b, c)
    nrow = 0
    px = 0.0
    py = 0.0
    have_p = False
    for s in idx:
        if kind[s] == 0:
            M[nrow, 0] = s0[s]
            M[nrow, 1] = s1[s]
            M[nrow, 2] = -1.0
            rhs[nrow] = s2[s]
            nrow += 1
    for s in idx:
        if kind[s] == 1:
            if not have_p:
                px = s0[s]
                py = s1[s]
                have_p = True
            else:
                M[nrow, 0] = 2.0 * (s0[s] - px)
                M[nrow, 1] = 2.0 * (s1[s] - py)
                M[nrow, 2] = 0.0
                rhs[nrow] = s0[s] ** 2 + s1[s] ** 2 - px * px - py * py
                nrow += 1
    if nrow == 3:
        det = (M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
               - M[0, 1] * (M[1, 0] * M[2, 2] - M[1, 2] * M[2, 0])
               + M[0, 2] * (M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]))
        if abs(det) < 1e-14:
            return best
        x = np.empty(3)
        for col in range(3):
            # Cramer's rule: replace column col by rhs.
            m00 = rhs[0] if col == 0 else M[0, 0]
            m01 = rhs[0] if col == 1 else M[0, 1]
            m02 = rhs[0] if col == 2 else M[0, 2]
            m10 = rhs[1] if col == 0 else M[1, 0]
            m11 = rhs[1] if col == 1 else M[1, 1]
            m12 = rhs[1] if col == 2 else M[1, 2]
            m20 = rhs[2] if col == 0 else M[2, 0]
            m21 = rhs[2] if col == 1 else M[2, 1]
            m22 = rhs[2] if col == 2 else M[2, 2]
            x[col] = (m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20)
                      + m02 * (m10 * m21 - m11 * m20)) / det
        if x[2] > 0.0:
            best = _consider(x[0], x[1], V, best, centre)
        return best
    # Two rows: the solution line x0 + t v, v = row0 x row1.
    vx = M[0, 1] * M[1, 2] - M[0, 2] * M[1, 1]
    vy = M[0, 2] * M[1, 0] - M[0, 0] * M[1, 2]
    vr = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    vn = math.sqrt(vx * vx + vy * vy + vr * vr)
    if vn < 1e-14:
        return best
    vx /= vn
    vy /= vn
    vr /= vn
    # Minimum-norm particular solution x0 = M^T (M M^T)^-1 rhs.
    g00 = M[0, 0] ** 2 + M[0, 1] ** 2 + M[0, 2] ** 2
    g01 = M[0, 0] * M[1, 0] + M[0, 1] * M[1, 1] + M[0, 2] * M[1, 2]
    g11 = M[1, 0] ** 2 + M[1, 1] ** 2 + M[1, 2] ** 2
    gd = g00 * g11 - g01 * g01
    if abs(gd) < 1e-28:
        return best
    y0 = (g11 * rhs[0] - g01 * rhs[1]) / gd
    y1 = (-g01 * rhs[0] + g00 * rhs[1]) / gd
    x0 = M[0, 0] * y0 + M[1, 0] * y1
    x1 = M[0, 1] * y0 + M[1, 1] * y1
    x2 = M[0, 2] * y0 + M[1, 2] * y1
    qx = x0 - px
    qy = x1 - py
    qa = vx * vx + vy * vy - vr * vr
    qb = 2.0 * (qx * vx + qy * vy - x2 * vr)
    qc = qx * qx + qy * qy - x2 * x2
    if abs(qa) < 1e-12:
        if abs(qb) < 1e-14:
            return best
        t = -qc / qb
        if x2 + t * vr > 0.0:
            best = _consider(x0 + t * vx, x1 + t * vy, V, best, centre)
        return best
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0:
        if disc < -1e-12 * (qb * qb + abs(4.0 * qa * qc)):
            return best
        disc = 0.0
    sq = math.sqrt(disc)
    for sgn in (-1.0, 1.0):
        t = (-qb + sgn * sq) / (2.0 * qa)
        if x2 + t * vr > 0.0:
            best = _consider(x0 + t * vx, x1 + t * vy, V, best, centre)
    return best
