"""Compiled (Numba) exact inscribed-ball radius in 2-D and 3-D by support-function refinement.

The radius of the largest origin-centred ball inside a convex polytope P is
r = min over unit u of h(u), h(u) = max over p in P of u . p (the support function), clipped at 0;
equivalently the smallest facet distance.  Only the support function is needed, so a set need not be
listed: for a Minkowski sum P_1 + ... + P_m, h = h_1 + ... + h_m (docs: The model, The metrics) is evaluated from
the summands, never from the n_1 * ... * n_m sums.

Algorithm (exact up to the tolerance ``tol = tol_rel * scale``, scale the largest support norm):

1. Start from the support points in a few fixed directions and build their hull V, an inner
   approximation of P (conv V is a subset of P, so its facet distances are at most P's).
2. Take the facet of V nearest the origin, outward normal n, distance b.  If h(n) <= b + tol, no
   point of P lies beyond it, so min_u h(u) <= h(n) = b <= r_V <= r_P: the radius is b.  Otherwise
   add the support point in direction n (a vertex of P beyond that facet) to V and repeat.

Every added point is a new vertex of P, so the loop ends; in practice after a few tens of points.
Flat sets (fewer than d + 1 affinely independent points) are found on the way with support queries
normal to the flat and give 0.  When the loop does not converge in ``maxit`` steps or meets a
numerically degenerate facet, the status is 1 and the caller falls back to qhull.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.caging.kernels import fill_polygon, first_crossing, point_in_polygon

OK = 0
FAIL = 1


# --- support oracle -----------------------------------------------------------------------------
@nb.njit(cache=True)
def support(S, counts, ux, uy, uz, out):
    """Support point of the Minkowski sum of the sets S[k, :counts[k]] in direction u, into ``out``."""
    d = S.shape[2]
    for c in range(d):
        out[c] = 0.0
    for k in range(S.shape[0]):
        best = -np.inf
        bi = 0
        if d == 2:
            for i in range(counts[k]):
                v = S[k, i, 0] * ux + S[k, i, 1] * uy
                if v > best:
                    best = v
                    bi = i
        else:
            for i in range(counts[k]):
                v = S[k, i, 0] * ux + S[k, i, 1] * uy + S[k, i, 2] * uz
                if v > best:
                    best = v
                    bi = i
        for c in range(d):
            out[c] += S[k, bi, c]


@nb.njit(cache=True)
def support_scale(S, counts):
    """Sum over the sets of the largest point norm: an upper bound of |h(u)|."""
    total = 0.0
    for k in range(S.shape[0]):
        m = 0.0
        for i in range(counts[k]):
            q = 0.0
            for c in range(S.shape[2]):
                q += S[k, i, c] * S[k, i, c]
            m = max(m, q)
        total += math.sqrt(m)
    return total


# --- 2-D ------------------------------------------------------------------------------------------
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
        ex = H[1, 0] - H[0, 0]
        ey = H[1, 1] - H[0, 1]
        ln = math.sqrt(ex * ex + ey * ey)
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
            ax, ay = H[k, 0], H[k, 1]
            bx, by = H[(k + 1) % nh, 0], H[(k + 1) % nh, 1]
            ex = bx - ax
            ey = by - ay
            ln = math.sqrt(ex * ex + ey * ey)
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
            ax, ay = H[k, 0], H[k, 1]
            bx, by = H[(k + 1) % nh, 0], H[(k + 1) % nh, 1]
            ex = bx - ax
            ey = by - ay
            ln = math.sqrt(ex * ex + ey * ey)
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


# --- 3-D ------------------------------------------------------------------------------------------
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
            Vx[nv, 0] = p[0]
            Vx[nv, 1] = p[1]
            Vx[nv, 2] = p[2]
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
    i2 = -1
    dbest = tol
    for q in range(nv):
        dd = _line_dist(Vx, i0, i1, Vx[q])
        if dd > dbest:
            dbest = dd
            i2 = q
    if i2 < 0:
        # Probe the two directions normal to the line, both ways.
        ux = Vx[i1, 0] - Vx[i0, 0]
        uy = Vx[i1, 1] - Vx[i0, 1]
        uz = Vx[i1, 2] - Vx[i0, 2]
        if abs(ux) <= abs(uy) and abs(ux) <= abs(uz):
            ax_, ay_, az_ = 1.0, 0.0, 0.0
        elif abs(uy) <= abs(uz):
            ax_, ay_, az_ = 0.0, 1.0, 0.0
        else:
            ax_, ay_, az_ = 0.0, 0.0, 1.0
        n1x = uy * az_ - uz * ay_
        n1y = uz * ax_ - ux * az_
        n1z = ux * ay_ - uy * ax_
        ln = math.sqrt(n1x * n1x + n1y * n1y + n1z * n1z)
        n1x /= ln
        n1y /= ln
        n1z /= ln
        n2x = uy * n1z - uz * n1y
        n2y = uz * n1x - ux * n1z
        n2z = ux * n1y - uy * n1x
        ln = math.sqrt(n2x * n2x + n2y * n2y + n2z * n2z)
        n2x /= ln
        n2y /= ln
        n2z /= ln
        for t in range(4):
            sg = 1.0 if t % 2 == 0 else -1.0
            if t < 2:
                support(S, counts, sg * n1x, sg * n1y, sg * n1z, p)
            else:
                support(S, counts, sg * n2x, sg * n2y, sg * n2z, p)
            dd = _line_dist(Vx, i0, i1, p)
            if dd > dbest:
                dbest = dd
                Vx[nv, 0] = p[0]
                Vx[nv, 1] = p[1]
                Vx[nv, 2] = p[2]
                i2 = nv
        if i2 < 0:
            return 0.0, OK  # collinear
        nv += 1
    nrm = np.empty(3)
    b012, ar = _face_plane(Vx, i0, i1, i2, nrm)
    i3 = -1
    dbest = tol
    for q in range(nv):
        dd = abs(nrm[0] * Vx[q, 0] + nrm[1] * Vx[q, 1] + nrm[2] * Vx[q, 2] - b012)
        if dd > dbest:
            dbest = dd
            i3 = q
    if i3 < 0:
        for t in range(2):
            sg = 1.0 if t == 0 else -1.0
            support(S, counts, sg * nrm[0], sg * nrm[1], sg * nrm[2], p)
            dd = abs(nrm[0] * p[0] + nrm[1] * p[1] + nrm[2] * p[2] - b012)
            if dd > dbest:
                dbest = dd
                Vx[nv, 0] = p[0]
                Vx[nv, 1] = p[1]
                Vx[nv, 2] = p[2]
                i3 = nv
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
        F[nf, 0] = a
        F[nf, 1] = b
        F[nf, 2] = c
        FN[nf, 0] = nrm[0]
        FN[nf, 1] = nrm[1]
        FN[nf, 2] = nrm[2]
        FB[nf] = off
        alive[nf] = True
        nf += 1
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
            Vx[nv, 0] = p[0]
            Vx[nv, 1] = p[1]
            Vx[nv, 2] = p[2]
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
            F[nf, 0] = u
            F[nf, 1] = v
            F[nf, 2] = pi
            FN[nf, 0] = nrm[0]
            FN[nf, 1] = nrm[1]
            FN[nf, 2] = nrm[2]
            FB[nf] = off
            alive[nf] = True
            nf += 1
    return 0.0, FAIL


@nb.njit(cache=True, inline="always")
def _in(arr, n, x):
    for i in range(n):
        if arr[i] == x:
            return True
    return False


@nb.njit(cache=True)
def radius(S, counts, tol_rel, maxit):
    if S.shape[2] == 2:
        return radius2(S, counts, tol_rel, maxit)
    return radius3(S, counts, tol_rel, maxit)


@nb.njit(cache=True)
def batch_radius(S, counts, tol_rel, maxit, out, status):
    """out[b], status[b] = radius of the Minkowski sum of S[b, k, :counts[b, k]] over k; S (B, m, N, d).

    Serial: each item takes microseconds (a field's poses in tens of milliseconds), and a parallel
    kernel would compile several times slower.
    """
    for b in range(S.shape[0]):
        r, st = radius(S[b], counts[b], tol_rel, maxit)
        out[b] = r
        status[b] = st


# --- caging-manipulability --------------------------------------------------------------------------
@nb.njit(cache=True)
def _chain_parity(px, py, P):
    """Parity of the crossings of the ray from (px, py) toward +x with the links of chain P."""
    inside = False
    for k in range(P.shape[0] - 1):
        ax, ay = P[k, 0], P[k, 1]
        bx, by = P[k + 1, 0], P[k + 1, 1]
        if (ay > py) != (by > py):
            if px < ax + (py - ay) * (bx - ax) / (by - ay):
                inside = not inside
    return inside


@nb.njit(cache=True, inline="always")
def _edge_flip(px, py, ax, ay, bx, by):
    if (ay > py) != (by > py):
        return px < ax + (py - ay) * (bx - ax) / (by - ay)
    return False


@nb.njit(cache=True)
def pose_strengths(PA, PB, q, index, diameter, contain, px, py, tol, need, s):
    """Cage strengths s[i] of every hand input at pose q: the cage strength of the documentation (The model, Caging and the cage strength)
    (L_open as in :mod:`cagekit.caging.kernels`), optionally contained (0 unless the object's reference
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
    palm = _edge_flip(px, py, PB[0, q, 0, 0], PB[0, q, 0, 1], PA[0, q, 0, 0], PA[0, q, 0, 1])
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
            if contain and not (RA[ia] ^ RB[ib] ^ palm ^ _edge_flip(px, py, tax, tay, tbx, tby)):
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
                inside = RA[ia] ^ RB[ib] ^ palm ^ _edge_flip(px, py, tax, tay, tbx, tby)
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


@nb.njit(cache=True, parallel=True)
def cage_points_kernel(GA, GB, PA, PB, index, poses, q0, diameter, contain, tol, out, counts):
    """Cage-scaled force sets of the poses q0 .. q0 + len(out) - 1, compacted, for :func:`batch_radius`.

    GA (SA, Q, d), GB (SB, Q, d): per-finger generalised forces; PA (SA, Q, na + 1, 2),
    PB (SB, Q, nb + 1, 2): displaced joint points; index (n, 2): hand input -> finger set points;
    poses (Q, 3).  At pose q the set is { s_i (GA[ia, q] + GB[ib, q]) } over the inputs i, with s_i
    the cage strength of the displaced configuration (PA[ia, q], PB[ib, q]) (:func:`pose_strengths`).
    Inputs of zero strength or zero force all give the origin, which is kept once: out[k, 0, :m] holds
    the m = counts[k, 0] distinct-by-construction points of pose q0 + k.  out is (chunk, 1, n + 1, d):
    the caller sizes the chunk so that no n x Q array is formed.
    """
    n = index.shape[0]
    d = GA.shape[2]
    for k in nb.prange(out.shape[0]):
        q = q0 + k
        s = np.empty(n)
        need = np.empty(n, dtype=np.bool_)
        for i in range(n):
            nz = False
            for c in range(d):
                if GA[index[i, 0], q, c] + GB[index[i, 1], q, c] != 0.0:
                    nz = True
            need[i] = nz
        pose_strengths(PA, PB, q, index, diameter, contain, poses[q, 0], poses[q, 1], tol, need, s)
        m = 0
        zero = False
        for i in range(n):
            if s[i] > 0.0:
                for c in range(d):
                    out[k, 0, m, c] = s[i] * (GA[index[i, 0], q, c] + GB[index[i, 1], q, c])
                m += 1
            else:
                zero = True
        if zero:
            for c in range(d):
                out[k, 0, m, c] = 0.0
            m += 1
        counts[k, 0] = m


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


# --- caging-manipulability of product hands: merged finger states ---------------------------------------
@nb.njit(cache=True)
def _same_state(G, P, q, a, b):
    for c in range(G.shape[2]):
        if G[a, q, c] != G[b, q, c]:
            return False
    for j in range(P.shape[2]):
        for c in range(2):
            if P[a, q, j, c] != P[b, q, j, c]:
                return False
    return True


@nb.njit(cache=True)
def finger_states(G, P, q, reps, zeros):
    """Split a finger's set points at pose q into zero-force ones and classes of equal non-zero states.

    G (S, Q, d) forces, P (S, Q, n + 1, 2) displaced joint points.  Two set points are in one class when
    their force and displaced points are equal (``==``, component by component; a distal joint blocked
    at the same contact for every set point past it gives such classes): they are interchangeable in
    every pair.  Fills ``reps[:nr]`` (the smallest set point of each class, ascending) and
    ``zeros[:nz]`` (the set points of zero force, ascending); returns (nr, nz).
    """
    S = G.shape[0]
    d = G.shape[2]
    key = np.empty(S)
    live = np.empty(S, dtype=np.int64)
    nl = 0
    nz = 0
    for k in range(S):
        zero = True
        for c in range(d):
            if G[k, q, c] != 0.0:
                zero = False
        if zero:
            zeros[nz] = k
            nz += 1
            continue
        # A sort key that equal states share (a sum of their components with fixed weights); states
        # with equal keys are then compared exactly, so collisions cost time, never correctness.
        h = 0.0
        w = 1.0
        for c in range(d):
            h += w * G[k, q, c]
            w *= 1.6180339887
        for j in range(P.shape[2]):
            for c in range(2):
                h += w * P[k, q, j, c]
                w *= 1.3247179572
        key[nl] = h
        live[nl] = k
        nl += 1
    order = np.argsort(key[:nl], kind="mergesort")
    nr = 0
    i = 0
    while i < nl:
        j = i
        while j < nl and key[order[j]] == key[order[i]]:
            j += 1
        first = nr
        for t in range(i, j):
            k = live[order[t]]
            new = True
            for r in range(first, nr):
                if _same_state(G, P, q, reps[r], k):
                    new = False
                    if k < reps[r]:
                        reps[r] = k
                    break
            if new:
                reps[nr] = k
                nr += 1
        i = j
    reps[:nr] = np.sort(reps[:nr])
    return nr, nz


@nb.njit(cache=True)
def _strongest_of_blocks(s, start, nrep, nzero, G, reps, q, out, m):
    """Append max_i s[start + r * nzero + i] * G[reps[r], q] for each class r (when positive) to out from
    row m: the strongest pair of the other finger's zero-force set points with each class.  Returns
    (m, whether some pair has zero strength, i.e. gives the origin)."""
    zero = False
    for r in range(nrep):
        best = 0.0
        for i in range(nzero):
            v = s[start + r * nzero + i]
            if v > best:
                best = v
            if v <= 0.0:
                zero = True
        if best > 0.0:
            for c in range(G.shape[2]):
                out[m, c] = best * G[reps[r], q, c]
            m += 1
    return m, zero


@nb.njit(cache=True, parallel=True)
def cage_points_product_kernel(GA, GB, PA, PB, poses, q0, diameter, contain, tol, out, counts):
    """:func:`cage_points_kernel` for a hand whose inputs are every pair of the fingers' set points,
    with the pairs reduced exactly before their cage strengths are computed.

    At pose q the set is { s_ab (GA[a, q] + GB[b, q]) } over all pairs (a, b).  Per finger the set
    points fall into zero-force ones and classes of equal states (:func:`finger_states`); a pair's
    point depends only on the two classes, so one pair per class pair is evaluated.  A zero-force set
    point a gives s_ab GB[b, q], a point on the segment from the origin to GB[b, q]: of those only the
    largest s_ab over the zero-force a matters (the others lie inside the hull whenever the origin is
    strictly inside, and the radius is 0 otherwise), so one point per class of the other finger is kept.
    The origin is kept once when any pair gives it (zero strength or zero force), as in
    :func:`cage_points_kernel`; the hull, hence the radius, is the same as with every pair.
    out (chunk, 1, SA * SB + 1, d), counts (chunk, 1).
    """
    SA = GA.shape[0]
    SB = GB.shape[0]
    d = GA.shape[2]
    for k in nb.prange(out.shape[0]):
        q = q0 + k
        repA = np.empty(SA, dtype=np.int64)
        zerA = np.empty(SA, dtype=np.int64)
        repB = np.empty(SB, dtype=np.int64)
        zerB = np.empty(SB, dtype=np.int64)
        nrA, nzA = finger_states(GA, PA, q, repA, zerA)
        nrB, nzB = finger_states(GB, PB, q, repB, zerB)
        n1 = nrA * nrB
        n2 = nzA * nrB
        n3 = nrA * nzB
        index = np.empty((n1 + n2 + n3, 2), dtype=np.int64)
        t = 0
        for i in range(nrA):
            for j in range(nrB):
                index[t, 0] = repA[i]
                index[t, 1] = repB[j]
                t += 1
        for j in range(nrB):  # grouped by B's class: the max over A's zero-force set points
            for i in range(nzA):
                index[t, 0] = zerA[i]
                index[t, 1] = repB[j]
                t += 1
        for i in range(nrA):
            for j in range(nzB):
                index[t, 0] = repA[i]
                index[t, 1] = zerB[j]
                t += 1
        s = np.empty(t)
        need = np.ones(t, dtype=np.bool_)
        pose_strengths(PA, PB, q, index, diameter, contain, poses[q, 0], poses[q, 1], tol, need, s)
        m = 0
        zero = nzA > 0 and nzB > 0
        for i in range(n1):
            a = index[i, 0]
            b = index[i, 1]
            nonzero = False
            for c in range(d):
                if GA[a, q, c] + GB[b, q, c] != 0.0:
                    nonzero = True
            if s[i] > 0.0 and nonzero:
                for c in range(d):
                    out[k, 0, m, c] = s[i] * (GA[a, q, c] + GB[b, q, c])
                m += 1
            else:
                zero = True
        m, zb = _strongest_of_blocks(s, n1, nrB, nzA, GB, repB, q, out[k, 0], m)
        m, za = _strongest_of_blocks(s, n1 + n2, nrA, nzB, GA, repA, q, out[k, 0], m)
        if zero or zb or za:
            for c in range(d):
                out[k, 0, m, c] = 0.0
            m += 1
        counts[k, 0] = m
