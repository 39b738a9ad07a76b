"""Compiled (Numba) exact inscribed-ball radius in 2-D and 3-D by support-function refinement.

The entry point :func:`batch_radius`; the support oracle is in :mod:`cagekit.metrics.support`, the
refinement in :mod:`cagekit.metrics.radius2` and :mod:`cagekit.metrics.radius3`.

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

import numba as nb

from cagekit.metrics.radius2 import radius2
from cagekit.metrics.radius3 import radius3
from cagekit.metrics.support import FAIL, OK  # noqa: F401  (the status codes of batch_radius)
# The name docs/design.md gives the merged-pair kernel (it lives in :mod:`cagekit.metrics.cagesets`).
from cagekit.metrics.cagesets import cage_points_product_kernel  # noqa: F401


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
