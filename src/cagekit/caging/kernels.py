"""Compiled (Numba) batch loops of the planar cage geometry over configurations.

The per-configuration kernels live in :mod:`cagekit.caging.grasp` (crossings, minimum opening,
grasp polygon; the conventions are stated there) and :mod:`cagekit.caging.polygon` (inside test,
inscribed circle).  The NumPy fronts in :mod:`cagekit.caging.cage` call these loops.
"""

from __future__ import annotations

import numba as nb

from cagekit.caging.grasp import grasp_polygon, min_opening
from cagekit.caging.polygon import inscribed_circle, point_in_polygon


# --- batch loops ----------------------------------------------------------------------------------
# Serial where each item costs well under a microsecond (a parallel kernel compiles several times
# slower and only pays off on millions of items); parallel for the inscribed circle (~10 us each).
@nb.njit(cache=True)
def batch_min_opening(A, B, tol, out):
    for k in range(A.shape[0]):
        out[k] = min_opening(A[k], B[k], tol)


@nb.njit(cache=True)
def batch_grasp_polygon(A, B, tol, out, cross):
    for k in range(A.shape[0]):
        cross[k] = grasp_polygon(A[k], B[k], tol, out[k])


@nb.njit(cache=True, parallel=True)
def batch_inscribed_circle(V, tol, radius, centre):
    for k in nb.prange(V.shape[0]):
        radius[k] = inscribed_circle(V[k], tol, centre[k])


@nb.njit(cache=True)
def batch_inscribed_circle_serial(V, tol, radius, centre):
    """Serial twin for small batches (starting the thread pool costs more than the work)."""
    for k in range(V.shape[0]):
        radius[k] = inscribed_circle(V[k], tol, centre[k])


@nb.njit(cache=True)
def batch_point_in_polygon(V, P, out):
    for k in range(V.shape[0]):
        out[k] = point_in_polygon(P[k, 0], P[k, 1], V[k])
