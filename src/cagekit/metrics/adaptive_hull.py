"""Hull facets nearest the origin, and which points span them: where the adaptive refinement adds inputs.

The radius r of a point set is its smallest facet distance (:mod:`cagekit.metrics.ball`); only the points
on the facets nearest the origin decide it, so those are the inputs the refinement of
:mod:`cagekit.metrics.adaptive` refines around.  The origin is added to every set, which changes no
radius (inside the hull it changes nothing; on or outside the boundary the radius is 0 either way) and
gives a set whose origin is not strictly inside facets through the origin (distance 0): their other
vertices are the inputs that could move the boundary past the origin.
"""

from __future__ import annotations

import numpy as np

from cagekit.metrics.ball import RANK_TOL, TOL_BALL

__all__ = ["hull_index", "nearest_facets"]


def _qhull(P: np.ndarray, joggle: bool = False):
    from scipy.spatial import ConvexHull, QhullError

    try:
        return ConvexHull(P, qhull_options="QJ" if joggle else None)
    except (QhullError, ValueError):
        return None


def hull_index(P: np.ndarray) -> np.ndarray:
    """Indices of the rows of ``P`` (N, d) that are vertices of its convex hull, ascending.

    Flat sets (rank k < d) are reduced in their own affine hull, as :func:`cagekit.metrics.ball.hull_vertices`
    does; all rows when there are at most d + 1 of them or the hull fails.
    """
    N, d = P.shape
    if N <= d + 1:
        return np.arange(N)
    mean = P.mean(axis=0)
    scale = float(np.abs(P - mean).max())
    if scale == 0.0:
        return np.arange(1)
    _, sv, vt = np.linalg.svd((P - mean) / scale, full_matrices=False)
    k = int(np.sum(sv > RANK_TOL * max(sv[0], 1.0)))
    if k == 0:
        return np.arange(1)
    X = (P - mean) @ vt[:k].T
    if k == 1:
        return np.unique([int(np.argmin(X[:, 0])), int(np.argmax(X[:, 0]))])
    h = _qhull(X)
    return np.arange(N) if h is None else np.sort(h.vertices)


def nearest_facets(P: np.ndarray, facets: int, band: float = 0.0):
    """Radius of conv(P and the origin), and the points spanning the facets nearest the origin.

    Parameters
    ----------
    P : (N, d) float
        Finite points (d = 2 or 3).
    facets : int
        How many of the nearest facets to take (at least).
    band : float
        Also take every facet within ``band`` of the nearest one's distance (absolute).

    Returns
    -------
    radius : float
        The smallest facet distance (0 when the origin is on the boundary, within ``TOL_BALL`` times the
        largest point norm, or the set is flat).
    active : (k,) int
        Indices into ``P`` of the vertices of the chosen facets (the origin excluded), ascending.
    hull : (h,) int
        Indices into ``P`` of the hull's vertices (the points that can ever matter again).
    normals : (k', d) float
        The chosen facets' outward unit normals, nearest first.
    """
    N, d = P.shape
    if N == 0:
        return 0.0, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, d))
    Z = np.vstack([P, np.zeros((1, d))])
    scale = float(np.abs(P).max())
    h = _qhull(Z)
    radius = 0.0
    if h is None:  # flat (or too few points): joggle only to find the facets to refine toward
        h = _qhull(Z, joggle=True)
        if h is None:
            idx = np.arange(N)
            return 0.0, idx, idx, np.zeros((0, d))
        flat = True
    else:
        flat = False
        radius = float(np.min(-h.equations[:, -1]))
        radius = radius if radius > TOL_BALL * scale else 0.0
    dist = -h.equations[:, -1]
    order = np.argsort(dist, kind="stable")
    k = max(int(facets), int(np.searchsorted(dist[order], dist[order[0]] + band, side="right")))
    verts = np.unique(h.simplices[order[:k]].ravel())
    verts = verts[verts < N]
    hv = hull_index(P) if flat else np.unique(h.vertices)  # a joggled hull may drop points of a flat set
    normals = h.equations[order[:k], :d]
    return radius, verts.astype(np.int64), hv[hv < N].astype(np.int64), normals
