"""Compiled (Numba) inscribed-ball radius of a 3-D Minkowski sum by support-function refinement
(the algorithm of :mod:`cagekit.metrics.kernels`): an incremental inner hull grown at its nearest face."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.metrics.support import FAIL, OK, support, support_scale

_DIRS3 = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1],
                   [1, 1, 1], [1, 1, -1], [1, -1, 1], [1, -1, -1], [-1, 1, 1], [-1, 1, -1], [-1, -1, 1],
                   [-1, -1, -1]]) / np.array([1.0] * 6 + [math.sqrt(3.0)] * 8)[:, None]


@nb.njit(cache=True)
def _face_plane(Vx, a, b, c, out):
    """Unit normal of triangle (a, b, c) (right-handed) into out[0:3] and its offset; area-weighted norm."""
    ux = Vx[b, 0] - Vx[a, 0]
    uy = Vx[b, 1] - Vx[a, 1]
    uz = Vx[b, 2] - Vx[a, 2]
    vx = Vx[c, 0] - Vx[a, 0]
    vy = Vx[c, 1] - Vx[a, 1]
    vz = Vx[c, 2] - Vx[a, 2]
    nx = uy * vz - uz * vy
    ny = uz * vx - ux * vz
    nz = ux * vy - uy * vx
    ln = math.sqrt(nx * nx + ny * ny + nz * nz)
    if ln <= 0.0:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        return 0.0, 0.0
    out[0] = nx / ln
    out[1] = ny / ln
    out[2] = nz / ln
    return out[0] * Vx[a, 0] + out[1] * Vx[a, 1] + out[2] * Vx[a, 2], ln


@nb.njit(cache=True)
def _line_dist(Vx, a, b, q):
    ux = Vx[b, 0] - Vx[a, 0]
    uy = Vx[b, 1] - Vx[a, 1]
    uz = Vx[b, 2] - Vx[a, 2]
    wx = q[0] - Vx[a, 0]
    wy = q[1] - Vx[a, 1]
    wz = q[2] - Vx[a, 2]
    cx = uy * wz - uz * wy
    cy = uz * wx - ux * wz
    cz = ux * wy - uy * wx
    return math.sqrt(cx * cx + cy * cy + cz * cz) / math.sqrt(ux * ux + uy * uy + uz * uz)


@nb.njit(cache=True, inline="always")
def _put(Vx, k, p):
    Vx[k, 0] = p[0]
    Vx[k, 1] = p[1]
    Vx[k, 2] = p[2]


@nb.njit(cache=True, inline="always")
def _add_face(F, FN, FB, alive, nf, a, b, c, nrm, off):
    """Store face (a, b, c) with unit normal nrm and offset off at row nf; returns nf + 1."""
    F[nf, 0] = a
    F[nf, 1] = b
    F[nf, 2] = c
    FN[nf, 0] = nrm[0]
    FN[nf, 1] = nrm[1]
    FN[nf, 2] = nrm[2]
    FB[nf] = off
    alive[nf] = True
    return nf + 1


@nb.njit(cache=True)
def _flat_dist(Vx, x, i0, i1, nrm, b, k):
    """Distance of x (3,) from the flat spanned so far: the line Vx[i0] Vx[i1] (k = 2) or the plane nrm . y = b."""
    if k == 2:
        return _line_dist(Vx, i0, i1, x)
    return abs(nrm[0] * x[0] + nrm[1] * x[1] + nrm[2] * x[2] - b)


@nb.njit(cache=True)
def _farthest(Vx, nv, i0, i1, nrm, b, k, tol):
    """Index of the first point of Vx[:nv] farthest from the flat (:func:`_flat_dist`), if more than tol; else -1."""
    best = -1
    dbest = tol
    for q in range(nv):
        dd = _flat_dist(Vx, Vx[q], i0, i1, nrm, b, k)
        if dd > dbest:
            dbest = dd
            best = q
    return best


@nb.njit(cache=True)
def _probe(S, counts, Vx, nv, i0, i1, nrm, b, k, dirs, tol, p):
    """The support point farthest from the flat over the directions ``dirs`` (n, 3), if more than tol:
    stored at Vx[nv], returns nv; else -1."""
    best = -1
    dbest = tol
    for t in range(dirs.shape[0]):
        support(S, counts, dirs[t, 0], dirs[t, 1], dirs[t, 2], p)
        dd = _flat_dist(Vx, p, i0, i1, nrm, b, k)
        if dd > dbest:
            dbest = dd
            _put(Vx, nv, p)
            best = nv
    return best


@nb.njit(cache=True, inline="always")
def _unit_cross(ux, uy, uz, vx, vy, vz):
    """u x v / |u x v|."""
    cx = uy * vz - uz * vy
    cy = uz * vx - ux * vz
    cz = ux * vy - uy * vx
    ln = math.sqrt(cx * cx + cy * cy + cz * cz)
    return cx / ln, cy / ln, cz / ln


@nb.njit(cache=True)
def _line_normals(Vx, i0, i1):
    """(4, 3): two unit normals n1, n2 of the line Vx[i0] Vx[i1], each both ways (n1, -n1, n2, -n2)."""
    ux = Vx[i1, 0] - Vx[i0, 0]
    uy = Vx[i1, 1] - Vx[i0, 1]
    uz = Vx[i1, 2] - Vx[i0, 2]
    if abs(ux) <= abs(uy) and abs(ux) <= abs(uz):
        ax_, ay_, az_ = 1.0, 0.0, 0.0
    elif abs(uy) <= abs(uz):
        ax_, ay_, az_ = 0.0, 1.0, 0.0
    else:
        ax_, ay_, az_ = 0.0, 0.0, 1.0
    n1x, n1y, n1z = _unit_cross(ux, uy, uz, ax_, ay_, az_)
    n2x, n2y, n2z = _unit_cross(ux, uy, uz, n1x, n1y, n1z)
    dirs = np.empty((4, 3))
    for t in range(4):
        sg = 1.0 if t % 2 == 0 else -1.0
        if t < 2:
            dirs[t, 0], dirs[t, 1], dirs[t, 2] = sg * n1x, sg * n1y, sg * n1z
        else:
            dirs[t, 0], dirs[t, 1], dirs[t, 2] = sg * n2x, sg * n2y, sg * n2z
    return dirs


@nb.njit(cache=True)
def _both_ways(nrm):
    """(2, 3): nrm and -nrm."""
    dirs = np.empty((2, 3))
    for t in range(2):
        sg = 1.0 if t == 0 else -1.0
        for c in range(3):
            dirs[t, c] = sg * nrm[c]
    return dirs


@nb.njit(cache=True)
def radius3(S, counts, tol_rel, maxit):
    """Inscribed-ball radius of the 3-D Minkowski sum of the sets; returns (radius, status)."""
    for k in range(S.shape[0]):
        if counts[k] == 0:
            return 0.0, OK
    scale = support_scale(S, counts)
    if not (scale > 0.0):
        return 0.0, OK
    tol = tol_rel * scale
    vcap = maxit + 24
    Vx = np.empty((vcap, 3))
    nv = 0
    p = np.empty(3)
    for a in range(_DIRS3.shape[0]):
        support(S, counts, _DIRS3[a, 0], _DIRS3[a, 1], _DIRS3[a, 2], p)
        if _DIRS3[a, 0] * p[0] + _DIRS3[a, 1] * p[1] + _DIRS3[a, 2] * p[2] <= tol:
            return 0.0, OK  # h(u) <= tol bounds the radius: the origin is not strictly inside
        dup = False
        for q in range(nv):
            if abs(Vx[q, 0] - p[0]) <= tol and abs(Vx[q, 1] - p[1]) <= tol and abs(Vx[q, 2] - p[2]) <= tol:
                dup = True
                break
        if not dup:
            _put(Vx, nv, p)
            nv += 1
    # Initial tetrahedron i0, i1, i2, i3 (probing normal to a line or plane when the candidates are flat).
    i0 = 0
    i1 = -1
    dbest = tol
    for q in range(1, nv):
        dd = math.sqrt((Vx[q, 0] - Vx[0, 0]) ** 2 + (Vx[q, 1] - Vx[0, 1]) ** 2 + (Vx[q, 2] - Vx[0, 2]) ** 2)
        if dd > dbest:
            dbest = dd
            i1 = q
    if i1 < 0:
        return 0.0, OK  # the extreme points along the axes coincide: a single point
    nrm = np.empty(3)
    i2 = _farthest(Vx, nv, i0, i1, nrm, 0.0, 2, tol)
    if i2 < 0:
        i2 = _probe(S, counts, Vx, nv, i0, i1, nrm, 0.0, 2, _line_normals(Vx, i0, i1), tol, p)
        if i2 < 0:
            return 0.0, OK  # collinear
        nv += 1
    b012, ar = _face_plane(Vx, i0, i1, i2, nrm)
    i3 = _farthest(Vx, nv, i0, i1, nrm, b012, 3, tol)
    if i3 < 0:
        i3 = _probe(S, counts, Vx, nv, i0, i1, nrm, b012, 3, _both_ways(nrm), tol, p)
        if i3 < 0:
            return 0.0, OK  # flat
        nv += 1
    fcap = 8 * vcap + 64
    F = np.empty((fcap, 3), dtype=np.int64)
    FN = np.empty((fcap, 3))
    FB = np.empty(fcap)
    alive = np.zeros(fcap, dtype=np.bool_)
    nf = 0
    cx = (Vx[i0, 0] + Vx[i1, 0] + Vx[i2, 0] + Vx[i3, 0]) / 4.0
    cy = (Vx[i0, 1] + Vx[i1, 1] + Vx[i2, 1] + Vx[i3, 1]) / 4.0
    cz = (Vx[i0, 2] + Vx[i1, 2] + Vx[i2, 2] + Vx[i3, 2]) / 4.0
    tet = ((i0, i1, i2), (i0, i3, i1), (i1, i3, i2), (i2, i3, i0))
    for t in range(4):
        a, b, c = tet[t]
        off, ar = _face_plane(Vx, a, b, c, nrm)
        if nrm[0] * cx + nrm[1] * cy + nrm[2] * cz - off > 0.0:
            b, c = c, b
            off, ar = _face_plane(Vx, a, b, c, nrm)
        nf = _add_face(F, FN, FB, alive, nf, a, b, c, nrm, off)
    # The other initial support points, then the refinement loop.
    order = np.empty(nv, dtype=np.int64)
    no = 0
    for q in range(nv):
        if q != i0 and q != i1 and q != i2 and q != i3:
            order[no] = q
            no += 1
    vis = np.empty(fcap, dtype=np.int64)
    hz = np.empty((3 * fcap, 2), dtype=np.int64)
    for step in range(no + maxit):
        if step < no:
            pi = order[step]
        else:
            # Nearest face.
            bmin = np.inf
            fi = -1
            for f in range(nf):
                if alive[f] and FB[f] < bmin:
                    bmin = FB[f]
                    fi = f
            support(S, counts, FN[fi, 0], FN[fi, 1], FN[fi, 2], p)
            h = FN[fi, 0] * p[0] + FN[fi, 1] * p[1] + FN[fi, 2] * p[2]
            if h <= bmin + tol:
                return (bmin if bmin > tol else 0.0), OK
            if nv >= vcap:
                return 0.0, FAIL
            _put(Vx, nv, p)
            pi = nv
            nv += 1
        # Visible faces.
        nvis = 0
        for f in range(nf):
            if alive[f] and FN[f, 0] * Vx[pi, 0] + FN[f, 1] * Vx[pi, 1] + FN[f, 2] * Vx[pi, 2] - FB[f] > tol:
                vis[nvis] = f
                nvis += 1
        if nvis == 0:
            if step < no:
                continue  # an initial point inside the current hull
            return 0.0, FAIL
        # Horizon: edges of visible faces whose reverse is not in another visible face.
        nhz = 0
        for a_ in range(nvis):
            f = vis[a_]
            for e in range(3):
                u = F[f, e]
                v = F[f, (e + 1) % 3]
                shared = False
                for b_ in range(nvis):
                    g = vis[b_]
                    if g == f:
                        continue
                    for e2 in range(3):
                        if F[g, e2] == v and F[g, (e2 + 1) % 3] == u:
                            shared = True
                            break
                    if shared:
                        break
                if not shared:
                    hz[nhz, 0] = u
                    hz[nhz, 1] = v
                    nhz += 1
        if nf + nhz > fcap:
            # Compact the face list.
            w = 0
            for f in range(nf):
                if alive[f] and not _in(vis, nvis, f):
                    F[w] = F[f]
                    FN[w] = FN[f]
                    FB[w] = FB[f]
                    alive[w] = True
                    w += 1
            for f in range(w, nf):
                alive[f] = False
            nf = w
            nvis = 0
            if nf + nhz > fcap:
                return 0.0, FAIL
        else:
            for a_ in range(nvis):
                alive[vis[a_]] = False
        for k in range(nhz):
            u = hz[k, 0]
            v = hz[k, 1]
            off, ar = _face_plane(Vx, u, v, pi, nrm)
            if ar <= tol * tol * 1e-6:
                return 0.0, FAIL
            nf = _add_face(F, FN, FB, alive, nf, u, v, pi, nrm, off)
    return 0.0, FAIL


@nb.njit(cache=True, inline="always")
def _in(arr, n, x):
    for i in range(n):
        if arr[i] == x:
            return True
    return False
