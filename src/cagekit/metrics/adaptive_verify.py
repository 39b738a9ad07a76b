"""Which inputs decide a radius, for verification (:meth:`cagekit.metrics.adaptive_pose.PoseRefiner.verify` and
:func:`cagekit.metrics.adaptive_reference.uniform_radii`).

The fast engine's energies are mostly too high near contact (up to ~0.02 U_max; :mod:`cagekit.energy.polish`),
and a pose-to-pose difference of such an error is a force error of up to a few tenths of a radius.  A radius is
decided by the facets of the force set nearest the origin; verifying (re-evaluating with a continuous solver)
the inputs that span them is not enough, since an unverified input with a force too high may hold a facet
further out that becomes the nearest once that input is verified.  So the facets taken are the ``facets``
nearest and every facet within ``2 * drop`` of the nearest, ``drop`` the largest force change a verification
has made so far at the pose (both fingers' errors add; a caging point, strength <= 1 times a sum of two
forces, moves at most as much), and along each taken facet's normal every input whose support is within
``rel`` x the radius of the largest (those a small correction could make span the facet).  What an unverified
input's error beyond every error seen at the pose could do is not covered.
"""

from __future__ import annotations

import numpy as np

from cagekit.metrics.adaptive_hull import hull_index, nearest_facets

__all__ = ["plain_deciding", "cage_deciding", "within", "minkowski_vertex_sums"]


def within(F: np.ndarray, normals: np.ndarray, band: float) -> np.ndarray:
    """Rows of ``F`` (N, d) whose support n . F is within ``band`` of the largest, for some normal (k, d)."""
    h = F @ normals.T
    return np.any(h >= h.max(axis=0) - band, axis=1)


def minkowski_vertex_sums(A: np.ndarray, B: np.ndarray):
    """(hull vertices of A, of B, their pairwise sums (|va| |vb|, d)): the Minkowski sum's candidate vertices;
    sum ``i`` is ``A[va[i // len(vb)]] + B[vb[i % len(vb)]]``."""
    va, vb = hull_index(A), hull_index(B)
    return va, vb, (A[va][:, None, :] + B[vb][None, :, :]).reshape(-1, A.shape[1])


def plain_deciding(forces: list[np.ndarray], facets: int, drop: float, rel: float) -> list[np.ndarray]:
    """Per finger, a mask of the set points that decide the plain (Minkowski) radius of ``forces`` (per finger
    (S_k, d)): the supporters along the taken facets' normals (module docstring).  Nothing when the radius is 0."""
    A, B = forces
    d = A.shape[1]
    out = [np.zeros(len(f), dtype=bool) for f in forces]
    _, _, sums = minkowski_vertex_sums(A, B)
    if len(sums) <= d:
        return out
    r, _, _, normals = nearest_facets(sums, facets, 2.0 * drop)
    if r > 0.0 and len(normals):
        out = [within(f, normals, rel * r) for f in forces]
    return out


def cage_deciding(pairs: np.ndarray, pts: np.ndarray, sizes, facets: int, drop: float,
                  rel: float) -> list[np.ndarray]:
    """Per finger (``sizes`` set points each), a mask of the set points in the caging pairs (k, 2) whose points
    (k, d) decide the caging radius (module docstring).  Nothing when the radius is 0."""
    out = [np.zeros(n, dtype=bool) for n in sizes]
    if pts is None or len(pts) <= pts.shape[1]:
        return out
    rc, _, _, normals = nearest_facets(pts, facets, 2.0 * drop)
    if rc > 0.0 and len(normals):
        near = pairs[within(pts, normals, rel * rc)]
        for k in range(2):
            out[k][near[:, k]] = True
    return out
