"""The radius of the largest origin-centred ball inside the hull of a Minkowski sum in 6-D, and the per-pose
vector sets it is taken of (docs: The model, The metrics; Spatial hands).

**Radius of a Minkowski sum in 6-D.**  The hull of a sum of four or more sets in 6-D has far too many
vertices to list (the qhull route of :func:`cagekit.metrics.minkowski_ball_radius` takes seconds to
minutes per pose here), so :func:`minkowski_radius` uses only the support function
h(u) = sum_k max_i <u, s_ki> of the summands (each first reduced to its hull vertices,
:func:`cagekit.metrics.ball.hull_vertices`): an inner hull V of support points of P (qhull, incremental)
is refined at its facets nearest the origin (normal n, distance b) by adding the support points of P in
those directions, until the nearest facet has h(n) <= b + tol: then it supports P itself and
r = max(b, 0) exactly (to ``tol``, 1e-9 of the sets' scale).  This is the algorithm of the compiled 2-D / 3-D
refinement of :mod:`cagekit.metrics.kernels`, with qhull for the hull; the tests hold it to
:func:`cagekit.metrics.inscribed_ball_radius` of the full sum on small sets.  A flat sum (affine rank
< 6) gives 0 at once.
"""

from __future__ import annotations

import numpy as np

from cagekit.metrics.ball import RANK_TOL, TOL_BALL, hull_vertices

__all__ = ["minkowski_radius", "pose_sets", "coupled_sets", "clean_set", "field_radii"]


def _rank(X: np.ndarray) -> int:
    if len(X) < 2:
        return 0
    scale = np.abs(X).max()
    if scale == 0:
        return 0
    sv = np.linalg.svd((X - X.mean(axis=0)) / scale, compute_uv=False)
    return int(np.sum(sv > RANK_TOL * max(1.0, sv[0])))


def minkowski_radius(sets, *, tol_rel: float = TOL_BALL * 1e3, maxit: int = 500, batch: int = 8,
                     return_normals: bool = False, reduced: bool = False):
    """Radius of the largest origin-centred ball inside conv(S_1 + ... + S_m) (module docstring).

    Parameters
    ----------
    sets : sequence of (N_k, d) float
        The summands (non-finite rows dropped).  d >= 2.
    tol_rel : float
        Stopping tolerance as a fraction of the scale sum_k max_i |s_ki| (default 1e-9): the radius is
        exact to that (plus qhull's joggle, ~1e-11 of the scale), and facet distances below it count as 0.
    batch : int
        Facets refined per round (the nearest ones).
    return_normals : bool
        Also return the unit outward normals (k, d) of the final inner hull's ``batch`` facets nearest
        the origin (the directions that bound the radius; for a flat sum, the normals of its affine
        hull; none for an empty or all-zero sum).
    reduced : bool
        The sets are already their hulls' vertices (:func:`~cagekit.metrics.ball.hull_vertices`), as a caller
        that keeps them between calls has them: not reduced again.

    Returns
    -------
    float, or (float, (k, d) float) with ``return_normals``
    """
    r, normals = _minkowski_radius(sets, tol_rel, maxit, batch, reduced)
    return (r, normals) if return_normals else r


def _minkowski_radius(sets, tol_rel, maxit, batch, reduced=False):
    from scipy.spatial import ConvexHull, QhullError

    S = [np.asarray(s, dtype=float) for s in sets]
    S = [s[np.all(np.isfinite(s), axis=1)] for s in S]
    if not S or any(len(s) == 0 for s in S):
        return 0.0, np.zeros((0, 0))
    d = S[0].shape[1]
    if not reduced:
        S = [hull_vertices(s) for s in S]
    scale = float(sum(np.linalg.norm(s, axis=1).max() for s in S))
    if scale == 0.0:
        return 0.0, np.zeros((0, d))
    tol = tol_rel * scale
    diffs = np.concatenate([s - s[0] for s in S])
    if _rank(np.vstack([diffs, np.zeros((1, d))])) < d:
        return 0.0, _flat_normals(np.vstack([diffs, np.zeros((1, d))]))

    def support(u):
        p = np.zeros(d)
        hv = 0.0
        for s in S:
            v = s @ u
            i = int(np.argmax(v))
            p += s[i]
            hv += v[i]
        return p, hv

    dirs = [np.eye(d)[i] * sg for i in range(d) for sg in (1.0, -1.0)]
    rng = np.random.default_rng(0)
    g = rng.normal(size=(4 * d, d))
    dirs += list(g / np.linalg.norm(g, axis=1, keepdims=True))
    V = np.unique(np.array([support(u)[0] for u in dirs]), axis=0)
    # make the inner set full-dimensional: probe normal to its affine hull
    for _ in range(2 * d):
        if len(V) > d and _rank(V) >= d:
            break
        vt, k = _affine_svd(V)
        n = vt[min(k, d - 1)]
        c = V.mean(axis=0) @ n
        added = False
        for sg in (1.0, -1.0):
            p, hv = support(sg * n)
            if abs(p @ n - c) > tol:
                V = np.vstack([V, p])
                added = True
        if not added:
            return 0.0, _flat_normals(V)  # P lies in the affine hull of V: flat
    else:
        return 0.0, _flat_normals(V)
    # Refinement: rebuild the inner hull (qhull with joggle: the support points are highly structured,
    # many coplanar) and add the support points of its few nearest facets per round.
    for _ in range(maxit):
        try:
            hull = ConvexHull(V, qhull_options="QJ")
        except (QhullError, ValueError):
            return 0.0, _flat_normals(V)
        eq = hull.equations
        norms = np.linalg.norm(eq[:, :d], axis=1)
        b_all = -eq[:, d] / norms
        order = np.argsort(b_all)[:batch]
        new = []
        for j, i in enumerate(order):
            n = eq[i, :d] / norms[i]
            p, hv = support(n)
            if j == 0 and hv <= b_all[i] + tol:
                b = float(b_all[i])
                return (b if b > tol else 0.0), eq[order, :d] / norms[order, None]
            if hv > b_all[i] + tol:
                new.append(p)
        V = np.unique(np.vstack([V] + [np.array(new)]), axis=0)
    raise RuntimeError(f"minkowski_radius did not converge in {maxit} rounds")


def _affine_svd(X: np.ndarray) -> tuple[np.ndarray, int]:
    """(vt, k): right singular vectors of the centred rows of X, and how many span their affine hull."""
    _, sv, vt = np.linalg.svd(X - X.mean(axis=0), full_matrices=True)
    return vt, int(np.sum(sv > RANK_TOL * max(1.0, sv[0] if len(sv) else 1.0)))


def _flat_normals(X: np.ndarray) -> np.ndarray:
    """Unit normals (both signs) of the affine hull of the rows of X (the directions in which it is flat)."""
    vt, k = _affine_svd(X)
    return np.vstack([vt[k:], -vt[k:]])


def pose_sets(finger_gradients, p: int) -> list[np.ndarray]:
    """Per-finger 6-D vector sets at flat pose index ``p``: NaN rows dropped, duplicates merged.

    A finger whose vectors are all undefined (an axis without a defined neighbour) gives an empty set.
    """
    return [clean_set(g[:, p]) for g in finger_gradients]


def coupled_sets(sets: list[np.ndarray], inputs, groups) -> list[np.ndarray]:
    """Merge the per-finger sets of coupled fingers (module docstring): for each group of
    (finger, joint) pairs sharing one actuator, the union over the shared set point v of the sums of the
    fingers' sets at v.  ``sets[k]`` are finger k's vectors at one pose, one row per input of
    ``inputs[k]`` (no rows dropped).  Returns the summands of the hand's Minkowski sum."""
    if not groups:
        return sets
    used, out = set(), []
    for group in groups:
        fingers = [k for k, _ in group]
        used.update(fingers)
        vals = np.unique(np.concatenate([np.asarray(inputs[k])[:, j] for k, j in group]))
        parts = []
        for v in vals:
            acc = np.zeros((1, sets[fingers[0]].shape[1]))
            for k, j in group:
                rows = sets[k][np.isclose(np.asarray(inputs[k])[:, j], v, rtol=0.0, atol=1e-12)]
                acc = (acc[:, None, :] + rows[None, :, :]).reshape(-1, acc.shape[1])
            parts.append(acc)
        out.append(np.concatenate(parts))
    return out + [s for k, s in enumerate(sets) if k not in used]


def clean_set(x: np.ndarray) -> np.ndarray:
    """The finite rows of a vector set (N, d), duplicates (to 12 digits of its scale) merged."""
    x = x[np.all(np.isfinite(x), axis=1)]
    if len(x):
        scale = max(np.abs(x).max(), 1e-300)
        x = np.unique(np.round(x / scale, 12), axis=0) * scale
    return x


def field_radii(field) -> np.ndarray:
    """(P,) manipulability radius at every workspace pose: NaN where undefined (the object overlaps the
    palm or an open finger), 0 where no finger reaches it."""
    grads = field.finger_gradients
    groups = getattr(field.hand, "shared_inputs", ())
    r = np.full(field.workspace.size, np.nan)
    r[field.defined[:, 0]] = 0.0
    for p in np.flatnonzero(field.valid):
        if groups:
            raw = [g[:, p] for g in grads]
            sets = [clean_set(x) for x in coupled_sets(raw, field.finger_inputs, groups)]
        else:
            sets = pose_sets(grads, p)
        r[p] = 0.0 if any(len(s) == 0 for s in sets) else minkowski_radius(sets)
    return r
