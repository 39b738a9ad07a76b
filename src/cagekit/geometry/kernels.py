"""Compiled (Numba) kernels: segment against a shape given as a union of discs and convex polygons.

All functions work in the object's body frame.  A shape is passed as three arrays:

``discs`` : (n_discs, 3) float
    Disc centre x, y and radius.
``verts`` : (n_verts, 2) float
    Vertices of all convex polygons, each polygon counter-clockwise, concatenated.
``starts`` : (n_polys + 1,) int64
    Polygon ``k`` is ``verts[starts[k]:starts[k + 1]]``.

The *gap* is a signed separation: positive iff the segment and the shape are apart, zero when they
touch, minus the penetration depth when they overlap.  For discs it equals the exact signed
distance; for polygons it is the separating-axis separation, a lower bound of the distance that is
positive exactly when the true distance is (cheaper, and continuous, which the reference optimiser
needs).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def point_segment_dist(px, py, ax, ay, bx, by):
    ex = bx - ax
    ey = by - ay
    den = ex * ex + ey * ey
    t = 0.0
    if den > 0.0:
        t = ((px - ax) * ex + (py - ay) * ey) / den
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    dx = px - (ax + t * ex)
    dy = py - (ay + t * ey)
    return math.sqrt(dx * dx + dy * dy)


@nb.njit(cache=True, inline="always")
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@nb.njit(cache=True)
def segments_intersect(ax, ay, bx, by, cx, cy, dx, dy):
    """True when closed segments ab and cd share a point."""
    d1 = _orient(cx, cy, dx, dy, ax, ay)
    d2 = _orient(cx, cy, dx, dy, bx, by)
    d3 = _orient(ax, ay, bx, by, cx, cy)
    d4 = _orient(ax, ay, bx, by, dx, dy)
    if ((d1 > 0 and d2 < 0) or (d1 < 0 and d2 > 0)) and ((d3 > 0 and d4 < 0) or (d3 < 0 and d4 > 0)):
        return True
    # Collinear and touching cases: a point of one segment lies on the other.
    if d1 == 0 and point_segment_dist(ax, ay, cx, cy, dx, dy) == 0.0:
        return True
    if d2 == 0 and point_segment_dist(bx, by, cx, cy, dx, dy) == 0.0:
        return True
    if d3 == 0 and point_segment_dist(cx, cy, ax, ay, bx, by) == 0.0:
        return True
    if d4 == 0 and point_segment_dist(dx, dy, ax, ay, bx, by) == 0.0:
        return True
    return False


@nb.njit(cache=True)
def segment_segment_dist(ax, ay, bx, by, cx, cy, dx, dy):
    if segments_intersect(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    d = point_segment_dist(ax, ay, cx, cy, dx, dy)
    d = min(d, point_segment_dist(bx, by, cx, cy, dx, dy))
    d = min(d, point_segment_dist(cx, cy, ax, ay, bx, by))
    d = min(d, point_segment_dist(dx, dy, ax, ay, bx, by))
    return d


@nb.njit(cache=True, inline="always")
def _project(ux, uy, verts, i0, n):
    """Smallest and largest projection of the polygon verts[i0:i0 + n] on the axis (ux, uy)."""
    pmin = np.inf
    pmax = -np.inf
    for k in range(n):
        p = ux * verts[i0 + k, 0] + uy * verts[i0 + k, 1]
        if p < pmin:
            pmin = p
        if p > pmax:
            pmax = p
    return pmin, pmax


@nb.njit(cache=True)
def segment_polygon_gap(ax, ay, bx, by, verts, i0, i1):
    """Separating-axis gap between segment ab and the convex CCW polygon verts[i0:i1]."""
    n = i1 - i0
    best = -np.inf
    for k in range(n):
        vx = verts[i0 + k, 0]
        vy = verts[i0 + k, 1]
        wx = verts[i0 + (k + 1) % n, 0]
        wy = verts[i0 + (k + 1) % n, 1]
        ex = wx - vx
        ey = wy - vy
        ln = math.sqrt(ex * ex + ey * ey)
        if ln == 0.0:
            continue
        nx = ey / ln
        ny = -ex / ln
        h = nx * vx + ny * vy
        s = min(nx * ax + ny * ay, nx * bx + ny * by) - h
        if s > best:
            best = s
    sx = bx - ax
    sy = by - ay
    ls = math.sqrt(sx * sx + sy * sy)
    # A segment shorter than rounding is a point: its own axes would point in a rounding-noise
    # direction (the bound would then change under a rigid motion).
    if ls > 1e-9 * max(1.0, abs(ax), abs(ay)):
        mx = -sy / ls
        my = sx / ls
        c = mx * ax + my * ay
        pmin, pmax = _project(mx, my, verts, i0, n)
        s = max(pmin - c, c - pmax)
        if s > best:
            best = s
        # Axis along the segment: separates a polygon lying beyond an endpoint.
        ux = sx / ls
        uy = sy / ls
        ca = ux * ax + uy * ay
        cb = ux * bx + uy * by
        pmin, pmax = _project(ux, uy, verts, i0, n)
        s = max(pmin - cb, ca - pmax)
        if s > best:
            best = s
    return best


@nb.njit(cache=True)
def point_in_convex(px, py, verts, i0, i1):
    n = i1 - i0
    for k in range(n):
        vx = verts[i0 + k, 0]
        vy = verts[i0 + k, 1]
        wx = verts[i0 + (k + 1) % n, 0]
        wy = verts[i0 + (k + 1) % n, 1]
        if _orient(vx, vy, wx, wy, px, py) < 0.0:
            return False
    return True


@nb.njit(cache=True)
def segment_polygon_dist(ax, ay, bx, by, verts, i0, i1):
    """Exact Euclidean distance between segment ab and a convex polygon (0 when they overlap)."""
    if point_in_convex(ax, ay, verts, i0, i1) or point_in_convex(bx, by, verts, i0, i1):
        return 0.0
    n = i1 - i0
    d = np.inf
    for k in range(n):
        dk = segment_segment_dist(
            ax, ay, bx, by,
            verts[i0 + k, 0], verts[i0 + k, 1],
            verts[i0 + (k + 1) % n, 0], verts[i0 + (k + 1) % n, 1],
        )
        if dk < d:
            d = dk
    return d


@nb.njit(cache=True)
def segment_shape_gap(ax, ay, bx, by, discs, verts, starts):
    """Signed gap between segment ab and the union shape (see module docstring)."""
    g = np.inf
    for k in range(discs.shape[0]):
        d = point_segment_dist(discs[k, 0], discs[k, 1], ax, ay, bx, by) - discs[k, 2]
        if d < g:
            g = d
    for k in range(starts.shape[0] - 1):
        d = segment_polygon_gap(ax, ay, bx, by, verts, starts[k], starts[k + 1])
        if d < g:
            g = d
    return g


@nb.njit(cache=True)
def segment_shape_dist(ax, ay, bx, by, discs, verts, starts):
    """Exact Euclidean distance between segment ab and the union shape (0 when overlapping)."""
    g = np.inf
    for k in range(discs.shape[0]):
        d = point_segment_dist(discs[k, 0], discs[k, 1], ax, ay, bx, by) - discs[k, 2]
        if d < 0.0:
            d = 0.0
        if d < g:
            g = d
    for k in range(starts.shape[0] - 1):
        d = segment_polygon_dist(ax, ay, bx, by, verts, starts[k], starts[k + 1])
        if d < g:
            g = d
    return g


@nb.njit(cache=True, inline="always")
def to_body(px, py, x, y, c, s):
    """Hand-frame point to the body frame of an object at (x, y) rotated by beta (c, s = cos, sin)."""
    dx = px - x
    dy = py - y
    return c * dx + s * dy, -s * dx + c * dy


@nb.njit(cache=True, inline="always")
def _segment_in_body(seg, poses, i):
    """Segment i of ``seg`` (n, 4) in the body frame of the object at ``poses[i]`` (x, y, beta)."""
    c = math.cos(poses[i, 2])
    s = math.sin(poses[i, 2])
    ax, ay = to_body(seg[i, 0], seg[i, 1], poses[i, 0], poses[i, 1], c, s)
    bx, by = to_body(seg[i, 2], seg[i, 3], poses[i, 0], poses[i, 1], c, s)
    return ax, ay, bx, by


@nb.njit(cache=True)
def batch_segment_gap(seg, poses, discs, verts, starts, out):
    """``out[i] = gap(seg[i], shape at poses[i])``; seg (n, 4), poses (n, 3)."""
    for i in range(seg.shape[0]):
        ax, ay, bx, by = _segment_in_body(seg, poses, i)
        out[i] = segment_shape_gap(ax, ay, bx, by, discs, verts, starts)


@nb.njit(cache=True)
def batch_segment_dist(seg, poses, discs, verts, starts, out):
    """``out[i] = distance(seg[i], shape at poses[i])``; seg (n, 4), poses (n, 3)."""
    for i in range(seg.shape[0]):
        ax, ay, bx, by = _segment_in_body(seg, poses, i)
        out[i] = segment_shape_dist(ax, ay, bx, by, discs, verts, starts)
