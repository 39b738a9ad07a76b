"""Compiled (Numba) exact distance and overlap tests between segments (or capsules) and solids.

Everything is in the solid's body frame.  A solid is one float array ``params``:
``[kind, hx, hy, hz, r]`` with kind 0 = box of half-extents (hx, hy, hz) centred on its reference
point, kind 1 = sphere of radius r centred on it.

The *gap* is a signed separation, continuous in the segment's end points: the exact Euclidean
distance when the segment and the solid are apart, zero when they touch, and minus the penetration
depth along the best separating axis when they overlap (for a box: the largest separation over the
axes that decide segment-box intersection, the three face normals and the segment direction crossed
with each edge direction; for a sphere: the exact signed distance).  A capsule of radius rho has
gap = (segment gap) - rho.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: Link gaps beyond this (normalised length) are reported as it by the models' ``link_gaps`` hooks: such links are
#: far from any contact, and a finite cap keeps the local solver's finite differences finite.
GAP_CAP = 10.0

BOX = 0
SPHERE = 1


@nb.njit(cache=True, inline="always")
def _sq_out(v, h):
    """Squared excess of |v| over h."""
    e = abs(v) - h
    return e * e if e > 0.0 else 0.0


@nb.njit(cache=True)
def point_box_dist2(px, py, pz, hx, hy, hz):
    return _sq_out(px, hx) + _sq_out(py, hy) + _sq_out(pz, hz)


@nb.njit(cache=True, inline="always")
def _axis(axis, ax, ay, az, ex, ey, ez, hx, hy, hz):
    """(start, direction, half-extent) of the segment and box along coordinate ``axis``."""
    if axis == 0:
        return ax, ex, hx
    if axis == 1:
        return ay, ey, hy
    return az, ez, hz


@nb.njit(cache=True)
def segment_box_dist2(ax, ay, az, bx, by, bz, hx, hy, hz):
    """Exact squared distance between segment ab and the box [-h, h].

    f(t) = |p(t) - proj(p(t))|^2 is convex and piecewise quadratic in t, with breaks where a
    coordinate crosses +-h_i; on each piece it is minimised in closed form.
    """
    ex = bx - ax
    ey = by - ay
    ez = bz - az
    ts = np.empty(8)
    n = 0
    ts[n] = 0.0
    n += 1
    ts[n] = 1.0
    n += 1
    for axis in range(3):
        a0, e0, h0 = _axis(axis, ax, ay, az, ex, ey, ez, hx, hy, hz)
        if e0 != 0.0:
            for sgn in (-1.0, 1.0):
                t = (sgn * h0 - a0) / e0
                if 0.0 < t < 1.0:
                    ts[n] = t
                    n += 1
    # insertion sort of ts[:n]
    for i in range(1, n):
        v = ts[i]
        k = i - 1
        while k >= 0 and ts[k] > v:
            ts[k + 1] = ts[k]
            k -= 1
        ts[k + 1] = v
    best = np.inf
    for i in range(n - 1):
        t0 = ts[i]
        t1 = ts[i + 1]
        if t1 - t0 <= 0.0:
            continue
        tm = 0.5 * (t0 + t1)
        # quadratic A t^2 + B t + C over the axes outside the slab on this piece
        A = 0.0
        B = 0.0
        for axis in range(3):
            a0, e0, h0 = _axis(axis, ax, ay, az, ex, ey, ez, hx, hy, hz)
            v = a0 + tm * e0
            if v > h0:
                c = a0 - h0
            elif v < -h0:
                c = a0 + h0
            else:
                continue
            A += e0 * e0
            B += 2.0 * e0 * c
        if A > 0.0:
            t = -B / (2.0 * A)
            if t < t0:
                t = t0
            elif t > t1:
                t = t1
        else:
            t = tm
        f = point_box_dist2(ax + t * ex, ay + t * ey, az + t * ez, hx, hy, hz)
        if f < best:
            best = f
    # the end points (covers degenerate segments)
    fa = point_box_dist2(ax, ay, az, hx, hy, hz)
    fb = point_box_dist2(bx, by, bz, hx, hy, hz)
    if fa < best:
        best = fa
    if fb < best:
        best = fb
    return best


@nb.njit(cache=True, inline="always")
def _sep(ux, uy, uz, ax, ay, az, bx, by, bz, hx, hy, hz):
    """Separation of the segment from the box along unit axis u (negative: overlapping projections)."""
    pa = ux * ax + uy * ay + uz * az
    pb = ux * bx + uy * by + uz * bz
    rb = hx * abs(ux) + hy * abs(uy) + hz * abs(uz)
    lo = min(pa, pb)
    hi = max(pa, pb)
    return max(lo - rb, -rb - hi)


@nb.njit(cache=True)
def segment_box_sat(ax, ay, az, bx, by, bz, hx, hy, hz):
    """Largest separation over the segment-box separating axes (<= 0 iff they intersect)."""
    best = _sep(1.0, 0.0, 0.0, ax, ay, az, bx, by, bz, hx, hy, hz)
    best = max(best, _sep(0.0, 1.0, 0.0, ax, ay, az, bx, by, bz, hx, hy, hz))
    best = max(best, _sep(0.0, 0.0, 1.0, ax, ay, az, bx, by, bz, hx, hy, hz))
    ex = bx - ax
    ey = by - ay
    ez = bz - az
    # e x (1,0,0) = (0, ez, -ey); e x (0,1,0) = (-ez, 0, ex); e x (0,0,1) = (ey, -ex, 0)
    for k in range(3):
        if k == 0:
            ux, uy, uz = 0.0, ez, -ey
        elif k == 1:
            ux, uy, uz = -ez, 0.0, ex
        else:
            ux, uy, uz = ey, -ex, 0.0
        ln = math.sqrt(ux * ux + uy * uy + uz * uz)
        if ln > 1e-12:
            best = max(best, _sep(ux / ln, uy / ln, uz / ln, ax, ay, az, bx, by, bz, hx, hy, hz))
    return best


@nb.njit(cache=True)
def segment_box_gap(ax, ay, az, bx, by, bz, hx, hy, hz):
    """Signed gap between segment ab and the box (module docstring)."""
    d2 = segment_box_dist2(ax, ay, az, bx, by, bz, hx, hy, hz)
    if d2 > 0.0:
        return math.sqrt(d2)
    return min(segment_box_sat(ax, ay, az, bx, by, bz, hx, hy, hz), 0.0)


@nb.njit(cache=True, inline="always")
def point_segment_dist2(px, py, pz, ax, ay, az, bx, by, bz):
    """Squared distance from point p to segment ab."""
    ex = bx - ax
    ey = by - ay
    ez = bz - az
    den = ex * ex + ey * ey + ez * ez
    t = 0.0
    if den > 0.0:
        t = ((px - ax) * ex + (py - ay) * ey + (pz - az) * ez) / den
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    dx = px - (ax + t * ex)
    dy = py - (ay + t * ey)
    dz = pz - (az + t * ez)
    return dx * dx + dy * dy + dz * dz


@nb.njit(cache=True)
def point_segment_dist3(px, py, pz, ax, ay, az, bx, by, bz):
    """Distance from point p to segment ab."""
    return math.sqrt(point_segment_dist2(px, py, pz, ax, ay, az, bx, by, bz))


@nb.njit(cache=True, inline="always")
def segment_to_body(ax, ay, az, bx, by, bz, mirror, ctx):
    """Hand-frame segment ab given before the mirror (y scaled by ``mirror``) in the body frame of ``ctx``."""
    qx, qy, qz = to_body3(ax, mirror * ay, az, ctx)
    sx, sy, sz = to_body3(bx, mirror * by, bz, ctx)
    return qx, qy, qz, sx, sy, sz


@nb.njit(cache=True, inline="always")
def capsule_gap_lb(qx, qy, qz, sx, sy, sz, bound, r, params):
    """A lower bound of the signed gap of the capsule (radius r) around body-frame segment qs: the exact gap
    when the segment comes within ``bound`` (the bounding sphere's radius plus r) of the body origin, the
    distance beyond that sphere otherwise."""
    dc = math.sqrt(point_segment_dist2(0.0, 0.0, 0.0, qx, qy, qz, sx, sy, sz))
    if dc > bound:
        return dc - bound
    return segment_solid_gap(qx, qy, qz, sx, sy, sz, params) - r


@nb.njit(cache=True)
def segment_solid_gap(ax, ay, az, bx, by, bz, params):
    """Signed gap between body-frame segment ab and the solid ``params`` (zero-thickness segment)."""
    if params[0] == SPHERE:
        return point_segment_dist3(0.0, 0.0, 0.0, ax, ay, az, bx, by, bz) - params[4]
    return segment_box_gap(ax, ay, az, bx, by, bz, params[1], params[2], params[3])


@nb.njit(cache=True)
def segment_solid_dist(ax, ay, az, bx, by, bz, params):
    """Exact Euclidean distance (0 when overlapping) between body-frame segment ab and the solid."""
    if params[0] == SPHERE:
        return max(point_segment_dist3(0.0, 0.0, 0.0, ax, ay, az, bx, by, bz) - params[4], 0.0)
    return math.sqrt(segment_box_dist2(ax, ay, az, bx, by, bz, params[1], params[2], params[3]))


@nb.njit(cache=True)
def solid_rho(params):
    """Radius of the body-origin-centred sphere that bounds the solid."""
    if params[0] == SPHERE:
        return params[4]
    return math.sqrt(params[1] ** 2 + params[2] ** 2 + params[3] ** 2)


@nb.njit(cache=True, inline="always")
def to_body3(x, y, z, ctx):
    """Hand-frame point to the body frame: R^T (p - c), ctx = (R row-major 9, c 3, ...)."""
    dx = x - ctx[9]
    dy = y - ctx[10]
    dz = z - ctx[11]
    return (ctx[0] * dx + ctx[3] * dy + ctx[6] * dz,
            ctx[1] * dx + ctx[4] * dy + ctx[7] * dz,
            ctx[2] * dx + ctx[5] * dy + ctx[8] * dz)


@nb.njit(cache=True, inline="always")
def _body_segment(seg, R, c, i):
    """Segment seg[i] (2, 3), hand frame, in the body frame of pose (R[i], c[i])."""
    ctx = (R[i, 0, 0], R[i, 0, 1], R[i, 0, 2], R[i, 1, 0], R[i, 1, 1], R[i, 1, 2], R[i, 2, 0], R[i, 2, 1],
           R[i, 2, 2], c[i, 0], c[i, 1], c[i, 2])
    ax, ay, az = to_body3(seg[i, 0, 0], seg[i, 0, 1], seg[i, 0, 2], ctx)
    bx, by, bz = to_body3(seg[i, 1, 0], seg[i, 1, 1], seg[i, 1, 2], ctx)
    return ax, ay, az, bx, by, bz


@nb.njit(cache=True)
def batch_segment_gap(seg, R, c, params, radius, out):
    """out[i] = gap of capsule seg[i] (2, 3) (radius) to the solid at pose (R[i], c[i]), hand frame."""
    for i in range(seg.shape[0]):
        ax, ay, az, bx, by, bz = _body_segment(seg, R, c, i)
        out[i] = segment_solid_gap(ax, ay, az, bx, by, bz, params) - radius


@nb.njit(cache=True)
def batch_segment_dist(seg, R, c, params, radius, out):
    """out[i] = distance (0 when overlapping) of capsule seg[i] (radius) to the solid at pose (R[i], c[i])."""
    for i in range(seg.shape[0]):
        ax, ay, az, bx, by, bz = _body_segment(seg, R, c, i)
        out[i] = max(segment_solid_dist(ax, ay, az, bx, by, bz, params) - radius, 0.0)


@nb.njit(cache=True)
def rotation_ctx(pose, scene, radius):
    """(R row-major 9, centre 3, rho + link radius, link radius) of a pose row (x, y, z, rotation vector): the
    pose context of the spatial engine models (:mod:`cagekit.spatial.engine`, :mod:`cagekit.spatial.chainengine`)."""
    rx = pose[3]
    ry = pose[4]
    rz = pose[5]
    th = math.sqrt(rx * rx + ry * ry + rz * rz)
    if th > 1e-12:
        kx = rx / th
        ky = ry / th
        kz = rz / th
    else:
        kx = 1.0
        ky = 0.0
        kz = 0.0
    c = math.cos(th)
    s = math.sin(th)
    v = 1.0 - c
    return (c + kx * kx * v, kx * ky * v - kz * s, kx * kz * v + ky * s,
            ky * kx * v + kz * s, c + ky * ky * v, ky * kz * v - kx * s,
            kz * kx * v - ky * s, kz * ky * v + kx * s, c + kz * kz * v,
            pose[0], pose[1], pose[2], solid_rho(scene) * (1.0 + 1e-12) + 1e-12 + radius, radius)



# --- 12-frames (R row-major 9, origin 3) in level-by-level grid buffers ---------------------------------------
@nb.njit(cache=True, inline="always")
def frame_row(A, i):
    """Row i of a (total, 12) frame buffer as a 12-tuple."""
    return (A[i, 0], A[i, 1], A[i, 2], A[i, 3], A[i, 4], A[i, 5], A[i, 6], A[i, 7], A[i, 8], A[i, 9], A[i, 10],
            A[i, 11])


@nb.njit(cache=True, inline="always")
def frame_levels(total, F0):
    """Buffers of a level-by-level grid walk: this level's prefix frames A (row 0 = F0), the next level's B,
    and the prefixes' gaps g0 (g0[0] = inf)."""
    A = np.empty((total, 12))
    B = np.empty((total, 12))
    g0 = np.empty(total)
    for k in range(12):
        A[0, k] = F0[k]
    g0[0] = np.inf
    return A, B, g0


@nb.njit(cache=True, inline="always")
def store_frame(B, idx, F):
    for m in range(12):
        B[idx, m] = F[m]


@nb.njit(cache=True, inline="always")
def next_level(cnt, gap, g0, A, B):
    """The cells just written become the next level's prefixes: g0 <- gap, A <- B (first ``cnt`` rows)."""
    for i in range(cnt):
        g0[i] = gap[i]
        for m in range(12):
            A[i, m] = B[i, m]
