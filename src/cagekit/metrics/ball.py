"""The manipulability radius: the largest origin-centred ball inside a convex hull (docs: The model, The metrics).

For points w_1..w_N in R^d the hull's facets are <h_i, w> <= b_i; with the origin strictly inside,
the radius is min_i b_i / |h_i|.  It is 0 when the origin is not strictly inside (on the boundary
or outside), when the points are degenerate (fewer than d + 1 affinely independent: flat, collinear,
all duplicates) and when there are none.  Rows with NaN or inf are ignored.

Three routes, pinned to each other by the tests:

* :func:`inscribed_ball_radius` -- the reference: qhull's H-representation (``scipy.spatial.ConvexHull``
  ``equations``: unit normal . x + offset <= 0 inside, so the radius is min(-offset)); any d >= 2.
* :func:`inscribed_ball_radius_batch` -- many sets at once; for d = 2 and 3 an exact compiled
  support-function refinement (:mod:`cagekit.metrics.kernels`), falling back to qhull per set where
  that does not converge; qhull for d >= 4.
* :func:`minkowski_ball_radius` / :func:`minkowski_ball_radius_batch` -- the radius of a Minkowski sum
  P_1 + ... + P_m, which is the hand's gradient set when its fingers are independent: conv of a sum is
  the sum of the convs, so only each summand's hull vertices matter (reference route), and the
  support function is the sum of the summands' (compiled route).  Neither forms all n_1 * ... * n_m
  sums.

Tolerance: a facet distance at most ``TOL_BALL`` times the set's scale (the largest point norm) counts
as 0 (the origin on the boundary); the compiled route is exact to that tolerance.
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["TOL_BALL", "inscribed_ball_radius", "inscribed_ball_radius_batch", "minkowski_ball_radius",
           "minkowski_ball_radius_batch", "hull_vertices"]

#: Relative tolerance of the radius (fraction of the largest point norm): below it the origin is
#: taken to lie on the boundary; the compiled refinement stops within it of the exact facet.
TOL_BALL = 1e-12

#: Relative singular-value threshold under which a set counts as flat (rank < d).
RANK_TOL = 1e-10

#: Iteration cap of the compiled refinement (points added to the inner hull) before falling back.
MAXIT = 400


def _finite_rows(points) -> np.ndarray:
    P = np.asarray(points, dtype=float)
    if P.ndim != 2:
        raise ValueError(f"points must have shape (N, d), got {P.shape}")
    return P[np.all(np.isfinite(P), axis=1)]


def _rank(P: np.ndarray) -> int:
    if len(P) == 0:
        return 0
    C = P - P.mean(axis=0)
    scale = np.abs(P).max()
    if scale == 0.0:
        return 0
    sv = np.linalg.svd(C / scale, compute_uv=False)
    return int(np.sum(sv > RANK_TOL * max(1.0, sv[0] if len(sv) else 0.0)))


def inscribed_ball_radius(points) -> float:
    """Radius of the largest origin-centred ball inside conv(points), by qhull.

    Parameters
    ----------
    points : (N, d) float
        d >= 2.  Non-finite rows are ignored.

    Returns
    -------
    float
        ``min_i -offset_i`` over the hull facets (unit normals), or 0 when the origin is not strictly
        inside or the set is degenerate.  Never raises a qhull error.

    Examples
    --------
    The unit diamond's inscribed circle touches its edges at distance 1 / sqrt(2); shifted so that
    the origin is outside, the radius is 0:

    >>> import numpy as np
    >>> diamond = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    >>> round(inscribed_ball_radius(diamond), 6), inscribed_ball_radius(diamond + [2.0, 0.0])
    (0.707107, 0.0)
    """
    from scipy.spatial import ConvexHull, QhullError

    P = _finite_rows(points)
    d = P.shape[1]
    if d < 2:
        raise ValueError("inscribed_ball_radius needs d >= 2 (for d = 1 it is min(max(P), -min(P)))")
    if len(P) < d + 1 or _rank(P) < d:
        return 0.0
    scale = float(np.abs(P).max())
    try:
        hull = ConvexHull(P)
    except (QhullError, ValueError):
        return 0.0
    eq = hull.equations
    norms = np.linalg.norm(eq[:, :-1], axis=1)
    r = float(np.min(-eq[:, -1] / norms))
    return r if r > TOL_BALL * scale else 0.0


def _pack(sets_list) -> tuple[np.ndarray, np.ndarray]:
    """Per-batch-item lists of (N_k, d) arrays -> padded (B, m, Nmax, d) and counts (B, m).

    Non-finite rows are dropped (the padding repeats a finite row, which changes no hull).
    """
    B = len(sets_list)
    m = len(sets_list[0])
    d = sets_list[0][0].shape[1]
    nmax = max(1, max(len(s) for item in sets_list for s in item))
    S = np.zeros((B, m, nmax, d))
    counts = np.zeros((B, m), dtype=np.int64)
    for b, item in enumerate(sets_list):
        for k, s in enumerate(item):
            s = s[np.all(np.isfinite(s), axis=1)]
            counts[b, k] = len(s)
            if len(s):
                S[b, k, :len(s)] = s
                S[b, k, len(s):] = s[0]
    return S, counts


def _clean_batch(points) -> tuple[np.ndarray, np.ndarray]:
    """(B, m, N, d) arrays with non-finite rows replaced by a finite row of the same set; counts."""
    S = np.array(points, dtype=float, copy=True)
    bad = ~np.all(np.isfinite(S), axis=-1)  # (B, m, N)
    counts = np.full(S.shape[:2], S.shape[2], dtype=np.int64)
    if bad.any():
        good = ~bad
        counts = good.sum(axis=-1).astype(np.int64)
        first = np.argmax(good, axis=-1)  # first finite row (0 when none)
        fill = np.take_along_axis(S, first[..., None, None], axis=2)  # (B, m, 1, d)
        S = np.where(bad[..., None], fill, S)
        S[counts == 0] = 0.0
    return np.ascontiguousarray(S), counts


def _compiled(S: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from cagekit.metrics import kernels

    out = np.empty(len(S))
    status = np.empty(len(S), dtype=np.int64)
    kernels.batch_radius(S, counts, TOL_BALL, MAXIT, out, status)
    return out, status


def inscribed_ball_radius_batch(points, method: str = "auto") -> np.ndarray:
    """:func:`inscribed_ball_radius` of many point sets at once.

    Parameters
    ----------
    points : (B, N, d) float
        B sets of N points (pad a short set by repeating one of its points, or with NaN rows).
    method : {"auto", "compiled", "qhull"}
        ``auto``: the compiled refinement for d = 2, 3 and qhull otherwise.

    Returns
    -------
    (B,) float
    """
    P = np.asarray(points, dtype=float)
    if P.ndim != 3:
        raise ValueError(f"points must have shape (B, N, d), got {P.shape}")
    d = P.shape[2]
    if d < 2:
        raise ValueError("inscribed_ball_radius_batch needs d >= 2")
    use_compiled = method == "compiled" or (method == "auto" and d in (2, 3))
    if method not in ("auto", "compiled", "qhull"):
        raise ValueError(f"unknown method {method!r}; allowed: auto, compiled, qhull")
    if method == "compiled" and d not in (2, 3):
        raise ValueError("the compiled method handles d = 2 and 3")
    if not use_compiled or P.shape[1] == 0:
        return np.array([inscribed_ball_radius(p) for p in P]) if P.shape[1] else np.zeros(len(P))
    S, counts = _clean_batch(P[:, None])
    out, status = _compiled(S, counts)
    for b in np.flatnonzero(status != 0):
        out[b] = inscribed_ball_radius(P[b])
    return out


def hull_vertices(points) -> np.ndarray:
    """The points of a set that are vertices of its convex hull (all d; flat sets handled).

    A flat set is reduced in its own affine hull (rank k < d: the hull of its k-D coordinates; a
    collinear set keeps its two end points; a single point stays).  Non-finite rows are dropped.
    In k >= 5 dimensions qhull runs with joggle (``QJ``, inputs perturbed by ~1e-11 of their scale): its
    default merging of the structured force sets of spatial fingers ran for minutes and 4 GB on 993 points
    (a 5-D Allegro force set; 0.01 s with joggle).  A vertex within the joggle of a facet may be dropped, which
    moves a radius by at most that.
    """
    from scipy.spatial import ConvexHull, QhullError

    P = _finite_rows(points)
    if len(P) <= 1:
        return P
    P = np.unique(P, axis=0)
    if len(P) <= 2:
        return P
    mean = P.mean(axis=0)
    scale = np.abs(P - mean).max()
    if scale == 0.0:
        return P[:1]
    _, sv, vt = np.linalg.svd((P - mean) / scale, full_matrices=False)
    k = int(np.sum(sv > RANK_TOL * max(sv[0], 1.0)))
    if k == 0:
        return P[:1]
    X = (P - mean) @ vt[:k].T
    if k == 1:
        return P[[np.argmin(X[:, 0]), np.argmax(X[:, 0])]]
    try:
        return P[ConvexHull(X, qhull_options="QJ" if k >= 5 else None).vertices]
    except (QhullError, ValueError):
        return P


def minkowski_ball_radius(sets, method: str = "auto") -> float:
    """Radius of the ball inside conv(P_1 + ... + P_m), for sets P_k (N_k, d).

    ``qhull``: reduce each set to its hull vertices, form the sums of those only, and run
    :func:`inscribed_ball_radius` (same answer as all n_1 * ... * n_m sums, since
    conv(A + B) = conv(A) + conv(B) and a vertex of the sum is a sum of vertices).  ``auto`` /
    ``compiled`` (d = 2, 3): the support-function refinement on the summands directly.

    Examples
    --------
    Two unit diamonds sum to a diamond of twice the size:

    >>> import numpy as np
    >>> diamond = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    >>> round(minkowski_ball_radius([diamond, diamond]), 6)
    1.414214
    """
    return _minkowski_one([np.asarray(s, dtype=float) for s in sets], method)


def _minkowski_one(sets, method):
    if not sets:
        raise ValueError("need at least one set")
    d = sets[0].shape[1]
    if any(s.ndim != 2 or s.shape[1] != d for s in sets):
        raise ValueError("every set must have shape (N_k, d) with the same d")
    if method in ("auto", "compiled") and d in (2, 3):
        S, counts = _pack([sets])
        out, status = _compiled(S, counts)
        if status[0] == 0:
            return float(out[0])
    elif method == "compiled":
        raise ValueError("the compiled method handles d = 2 and 3")
    elif method not in ("auto", "qhull"):
        raise ValueError(f"unknown method {method!r}; allowed: auto, compiled, qhull")
    verts = [hull_vertices(s) for s in sets]
    if any(len(v) == 0 for v in verts):
        return 0.0
    total = verts[0]
    for v in verts[1:]:
        total = (total[:, None, :] + v[None, :, :]).reshape(-1, d)
        if len(total) > 2000:  # keep the running sum small: only its hull vertices matter
            total = hull_vertices(total)
    return inscribed_ball_radius(total)


def minkowski_ball_radius_batch(sets, method: str = "auto") -> np.ndarray:
    """:func:`minkowski_ball_radius` for B problems at once.

    Parameters
    ----------
    sets : sequence of m arrays (B, N_k, d)
        Summand k of problem b is ``sets[k][b]`` (NaN rows are ignored).

    Returns
    -------
    (B,) float
    """
    sets = [np.asarray(s, dtype=float) for s in sets]
    if not sets or any(s.ndim != 3 for s in sets):
        raise ValueError("sets must be a non-empty sequence of (B, N_k, d) arrays")
    B, _, d = sets[0].shape
    if any(s.shape[0] != B or s.shape[2] != d for s in sets):
        raise ValueError("every summand needs the same B and d")
    if method in ("auto", "compiled") and d in (2, 3):
        nmax = max(s.shape[1] for s in sets)
        S = np.full((B, len(sets), nmax, d), np.nan)
        for k, s in enumerate(sets):
            S[:, k, :s.shape[1]] = s
        S, counts = _clean_batch(S)
        out, status = _compiled(S, counts)
        for b in np.flatnonzero(status != 0):
            out[b] = _minkowski_one([s[b] for s in sets], "qhull")
        return out
    return np.array([_minkowski_one([s[b] for s in sets], method) for b in range(B)])


def full_sum(sets) -> np.ndarray:
    """All n_1 * ... * n_m sums of one point from each set, (prod N_k, d) (for tests and figures)."""
    sets = [np.asarray(s, dtype=float) for s in sets]
    return np.array([np.sum(c, axis=0) for c in itertools.product(*sets)])
