"""Simple polygons as unions of convex parts, and the outline of a union of primitives.

The energy engine measures distances to unions of discs and convex polygons
(:class:`cagekit.geometry.shapes.Shape`), so a non-convex polygon enters it as a union of convex
parts: :func:`convex_parts` triangulates it by ear clipping and then merges neighbouring parts
greedily while the result stays strictly convex (Hertel and Mehlhorn's rule: at most four times the
fewest convex parts).  The union is the polygon exactly, whatever the parts.

:func:`union_outline` traces the boundary of a union of primitives for figures (discs as ``n``-gons).

All functions work in float64 with a tolerance relative to the polygon's size.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["signed_area", "simple_polygon_problem", "drop_collinear", "convex_parts", "is_convex",
           "primitive_distance", "union_outline"]


def signed_area(v: np.ndarray) -> float:
    """Shoelace area of the ring ``v`` (m, 2): positive when counter-clockwise."""
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _scale(v: np.ndarray) -> float:
    return float(max(np.ptp(v[:, 0]), np.ptp(v[:, 1]), 1e-300))


def _on_segment(p, a, b, eps: float) -> bool:
    """p lies on the closed segment ab (within eps)."""
    if abs(_cross(a, b, p)) > eps * math.hypot(b[0] - a[0], b[1] - a[1]):
        return False
    return (min(a[0], b[0]) - eps <= p[0] <= max(a[0], b[0]) + eps and
            min(a[1], b[1]) - eps <= p[1] <= max(a[1], b[1]) + eps)


def _segments_meet(a, b, c, d, eps: float) -> bool:
    """The closed segments ab and cd share a point (within eps)."""
    d1, d2 = _cross(c, d, a), _cross(c, d, b)
    d3, d4 = _cross(a, b, c), _cross(a, b, d)
    la, lc = math.hypot(b[0] - a[0], b[1] - a[1]), math.hypot(d[0] - c[0], d[1] - c[1])
    if ((d1 > eps * lc and d2 < -eps * lc) or (d1 < -eps * lc and d2 > eps * lc)) and \
            ((d3 > eps * la and d4 < -eps * la) or (d3 < -eps * la and d4 > eps * la)):
        return True
    return (_on_segment(a, c, d, eps) or _on_segment(b, c, d, eps) or _on_segment(c, a, b, eps)
            or _on_segment(d, a, b, eps))


def drop_collinear(v: np.ndarray) -> np.ndarray:
    """The ring without vertices that lie on the straight line through their neighbours (going on,
    not folding back: a fold-back is left for :func:`simple_polygon_problem` to refuse)."""
    eps = 1e-12 * _scale(v) ** 2
    pts = [np.asarray(p, dtype=float) for p in v]
    changed = True
    while changed and len(pts) > 3:
        changed = False
        for i in range(len(pts)):
            a, p, b = pts[i - 1], pts[i], pts[(i + 1) % len(pts)]
            if abs(_cross(a, p, b)) <= eps and np.dot(p - a, b - p) > 0:
                del pts[i]
                changed = True
                break
    return np.array(pts)


def simple_polygon_problem(v: np.ndarray) -> str | None:
    """None when the ring ``v`` (m >= 3 distinct vertices) is a simple polygon of positive area, else
    what is wrong: ``"area"`` (collinear, no area) or ``"crossing"`` (two edges meet away from their
    shared vertex, or an edge folds back onto the previous one)."""
    n = len(v)
    s = _scale(v)
    eps = 1e-12 * s
    for i in range(n):
        a, b = v[i], v[(i + 1) % n]
        for k in range(i + 1, n):
            c, d = v[k], v[(k + 1) % n]
            if k == i + 1 or (i == 0 and k == n - 1):  # adjacent: they share one vertex
                shared, other_a, other_c = (b, a, d) if k == i + 1 else (a, b, c)
                # a fold-back: the far end of one edge lies on the other
                if _on_segment(other_c, shared, other_a, eps) or _on_segment(other_a, shared, other_c, eps):
                    return "crossing"
                continue
            if _segments_meet(a, b, c, d, eps):
                return "crossing"
    if abs(signed_area(v)) <= 1e-12 * s * s:
        return "area"
    return None


def is_convex(v: np.ndarray, strict: bool = True) -> bool:
    """Whether the counter-clockwise ring ``v`` turns left at every vertex (``strict``: never straight)."""
    eps = 1e-12 * _scale(v) ** 2
    n = len(v)
    for i in range(n):
        c = _cross(v[i - 1], v[i], v[(i + 1) % n])
        if c < -eps or (strict and c <= eps):
            return False
    return True


def _in_triangle(p, a, b, c, eps: float) -> bool:
    """p inside or on the boundary of the counter-clockwise triangle abc."""
    return _cross(a, b, p) >= -eps and _cross(b, c, p) >= -eps and _cross(c, a, p) >= -eps


def _ear_clip(v: np.ndarray) -> list[list[int]]:
    """Triangles (vertex indices, counter-clockwise) of the counter-clockwise simple polygon ``v``."""
    eps = 1e-12 * _scale(v) ** 2
    idx = list(range(len(v)))
    tris: list[list[int]] = []
    while len(idx) > 3:
        m = len(idx)
        for k in range(m):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % m]
            a, b, c = v[i0], v[i1], v[i2]
            if _cross(a, b, c) <= eps:  # reflex or straight: not an ear
                continue
            others = (j for j in idx if j not in (i0, i1, i2))
            if any(_in_triangle(v[j], a, b, c, eps) for j in others):
                continue
            tris.append([i0, i1, i2])
            del idx[k]
            break
        else:  # no ear found: numerically degenerate input
            raise ValueError("ear clipping found no ear")
    tris.append(list(idx))
    return tris


def convex_parts(v: np.ndarray) -> list[np.ndarray]:
    """Convex parts (each (k, 2), counter-clockwise, strictly convex) whose union is the counter-clockwise
    simple polygon ``v`` (collinear vertices removed): ear clipping, then greedy merging across shared
    diagonals while the merged part stays strictly convex.  Deterministic for a given vertex order."""
    parts = _ear_clip(v)
    merged = True
    while merged:
        merged = False
        for p in range(len(parts)):
            A = parts[p]
            for e in range(len(A)):
                i, j = A[e], A[(e + 1) % len(A)]
                for q in range(len(parts)):
                    if q == p:
                        continue
                    B = parts[q]
                    for f in range(len(B)):
                        if B[f] == j and B[(f + 1) % len(B)] == i:
                            a = A[(e + 1) % len(A):] + A[:(e + 1) % len(A)]  # j ... i
                            b = B[(f + 1) % len(B):] + B[:(f + 1) % len(B)]  # i ... j
                            cand = a + b[1:-1]
                            if is_convex(v[cand]):
                                parts[p] = cand
                                del parts[q]
                                merged = True
                            break
                    if merged:
                        break
                if merged:
                    break
            if merged:
                break
    return [v[P] for P in parts]


# --- connectivity of a union ------------------------------------------------------------------------
def _point_segment(p, a, b) -> float:
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), 1e-300), 0.0, 1.0))
    return float(np.hypot(*(a + t * ab - p)))


def _inside_convex(p, poly) -> bool:
    n = len(poly)
    return all(_cross(poly[i], poly[(i + 1) % n], p) >= 0 for i in range(n))


def _point_polygon(p, poly) -> float:
    """Distance from p to the convex polygon (0 inside)."""
    if _inside_convex(p, poly):
        return 0.0
    n = len(poly)
    return min(_point_segment(p, poly[i], poly[(i + 1) % n]) for i in range(n))


def primitive_distance(a, b) -> float:
    """Distance between two primitives, each ``("d", (cx, cy, r))`` or ``("p", (k, 2) array)``; 0 when
    they overlap or touch."""
    (ka, pa), (kb, pb) = a, b
    if ka == "d" and kb == "d":
        return max(0.0, math.hypot(pa[0] - pb[0], pa[1] - pb[1]) - pa[2] - pb[2])
    if ka == "p" and kb == "d":
        return primitive_distance(b, a)
    if ka == "d":
        return max(0.0, _point_polygon(np.array(pa[:2]), pb) - pa[2])
    if any(_inside_convex(p, pb) for p in pa) or any(_inside_convex(p, pa) for p in pb):
        return 0.0
    best = math.inf
    na, nb = len(pa), len(pb)
    for i in range(na):
        for k in range(nb):
            a0, a1, b0, b1 = pa[i], pa[(i + 1) % na], pb[k], pb[(k + 1) % nb]
            if _segments_meet(a0, a1, b0, b1, 0.0):
                return 0.0
            best = min(best, _point_segment(a0, b0, b1), _point_segment(a1, b0, b1), _point_segment(b0, a0, a1),
                       _point_segment(b1, a0, a1))
    return best


# --- outline of a union ----------------------------------------------------------------------------
def _rings(discs, polys, n: int) -> list[np.ndarray]:
    out = [np.asarray(p, dtype=float) for p in polys]
    t = np.linspace(0.0, 2 * np.pi, max(int(n), 8), endpoint=False)
    for cx, cy, r in discs:
        out.append(np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], axis=-1))
    return out


def _strictly_inside(p, ring, eps: float) -> bool:
    n = len(ring)
    return all(_cross(ring[i], ring[(i + 1) % n], p) > eps * math.hypot(*(ring[(i + 1) % n] - ring[i]))
               for i in range(n))


def _on_boundary(p, ring, eps: float) -> int | None:
    """Index of the edge of ``ring`` that p lies on, else None."""
    n = len(ring)
    for i in range(n):
        if _on_segment(p, ring[i], ring[(i + 1) % n], eps):
            return i
    return None


def union_outline(discs, polys, n: int = 256) -> np.ndarray:
    """The outer boundary (m, 2), counter-clockwise, of a union of discs (drawn as ``n``-gons) and convex
    polygons: the edge pieces that lie inside no other primitive, chained into loops; the loop of
    largest area.  For figures; raises ValueError when the pieces do not chain (caller falls back)."""
    rings = _rings(discs, polys, n)
    allp = np.concatenate(rings)
    eps = 1e-9 * _scale(allp)
    # every edge of every ring: start, end, owner ring, edge index within the ring
    S = np.concatenate([r for r in rings])
    E = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    own = np.concatenate([np.full(len(r), k) for k, r in enumerate(rings)])
    F = E - S
    FL = np.hypot(F[:, 0], F[:, 1])
    pieces: list[tuple[np.ndarray, np.ndarray]] = []
    for i in range(len(S)):
        a, d, r = S[i], F[i], own[i]
        L = FL[i]
        other = own != r
        C, G = S[other], F[other]
        den = d[0] * G[:, 1] - d[1] * G[:, 0]
        AC = C - a
        ok = np.abs(den) > 1e-15 * L * FL[other]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (AC[:, 0] * G[:, 1] - AC[:, 1] * G[:, 0]) / den
            u = (AC[:, 0] * d[1] - AC[:, 1] * d[0]) / den
        ts = list(t[ok & (t > 0) & (t < 1) & (u >= -1e-12) & (u <= 1 + 1e-12)])
        # other rings' vertices on this edge (collinear overlaps split there)
        Q = S[other]
        tq = (Q - a) @ d / (L * L)
        off = np.abs((Q[:, 0] - a[0]) * d[1] - (Q[:, 1] - a[1]) * d[0]) / L
        ts += list(tq[(off <= eps) & (tq > 0) & (tq < 1)])
        ts = np.unique(np.concatenate([[0.0, 1.0], np.asarray(ts, dtype=float)]))
        t0, t1 = ts[:-1], ts[1:]
        keep_len = (t1 - t0) * L > eps
        t0, t1 = t0[keep_len], t1[keep_len]
        if not len(t0):
            continue
        mids = a + 0.5 * (t0 + t1)[:, None] * d
        keep = np.ones(len(mids), dtype=bool)
        for k, ring in enumerate(rings):
            if k == r:
                continue
            R0, R1 = ring, np.roll(ring, -1, axis=0)
            RD = R1 - R0
            RL = np.hypot(RD[:, 0], RD[:, 1])
            cr = (RD[None, :, 0] * (mids[:, None, 1] - R0[None, :, 1]) -
                  RD[None, :, 1] * (mids[:, None, 0] - R0[None, :, 0])) / RL[None, :]   # (mids, edges)
            inside = np.all(cr > eps, axis=1)
            on = np.abs(cr) <= eps
            tt = ((mids[:, None, :] - R0[None, :, :]) * RD[None, :, :]).sum(-1) / (RL ** 2)[None, :]
            on &= (tt >= -1e-12) & (tt <= 1 + 1e-12) & np.all(cr >= -eps, axis=1)[:, None]
            same = (RD @ d) > 0
            # a shared edge: opposite directions -> interior (drop); same direction -> keep one copy
            drop_on = np.any(on & (~same[None, :] | (k < r)), axis=1)
            keep &= ~inside & ~drop_on
        for j in np.flatnonzero(keep):
            pieces.append((a + t0[j] * d, a + t1[j] * d))
    if not pieces:
        raise ValueError("no boundary pieces")
    starts = np.array([p0 for p0, _ in pieces])
    tol = 1e3 * eps
    used = np.zeros(len(pieces), dtype=bool)
    loops = []
    for k0 in range(len(pieces)):
        if used[k0]:
            continue
        loop, k = [], k0
        while not used[k]:
            used[k] = True
            loop.append(pieces[k][0])
            d = np.hypot(*(starts - pieces[k][1]).T)
            d[used] = np.inf
            j = int(np.argmin(d))
            if not d[j] <= tol:
                break
            k = j
        if len(loop) >= 3:
            loops.append(np.array(loop))
    if not loops:
        raise ValueError("the boundary pieces do not chain")
    best = max(loops, key=lambda L: abs(signed_area(L)))
    return best if signed_area(best) > 0 else best[::-1]
