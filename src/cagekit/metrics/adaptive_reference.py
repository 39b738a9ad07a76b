"""A brute-force reference for the adaptive refinement at one pose: the radii of a fine uniform grid of inputs,
optionally joined with a refined pose's inputs and verified as the refinement verifies its own.

Used by the tests and the honesty check of :mod:`cagekit.metrics.adaptive` (issue 17): the radius of the
union of a refinement's inputs and a fine uniform grid is a lower bound of the continuous radius at least as
large as either, so ``reference - refined`` is what a global fine sample finds beyond the refinement.
"""

from __future__ import annotations

import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.metrics.adaptive_hull import hull_index, nearest_facets
from cagekit.metrics.adaptive_stencil import PoseStencil
from cagekit.metrics.adaptive_verify import cage_deciding, plain_deciding
from cagekit.metrics.ball import minkowski_ball_radius

__all__ = ["uniform_radii"]


def uniform_radii(field, pose, per_joint: int, *, d: int, sizes=None, containment: bool = False,
                  chunk_pairs: int = 1_000_000, cage: bool = True, union=None, verify: str | None = None,
                  verify_facets: int = 4, band: float = 0.01, iterations: int = 16):
    """Brute-force r and r_cage at one pose from ``per_joint`` uniform set points per actuator (a reference).

    The forces are the engine's on the pose's stencil (:class:`~cagekit.metrics.adaptive_stencil.PoseStencil`),
    the caging set every pair of the fingers' set points, evaluated ``chunk_pairs`` at a time and reduced to
    its hull vertices after each chunk, so memory stays bounded however fine the grid.

    ``union``: a refined pose (:class:`~cagekit.metrics.adaptive_pose.PoseRefiner`) whose inputs are added: its
    fingers' set points (with their forces, verified or not) to the plain sets, its kept caging pairs to the
    caging set.  ``verify`` (``"polish"`` or ``"reference"``): as the refinement does
    (:mod:`cagekit.metrics.adaptive_verify`, with ``verify_facets`` and ``band``), the set points that decide
    each radius are re-evaluated with that solver until only verified inputs decide it (at most ``iterations``
    passes per radius); without it (None) the engine's
    forces are used and, with ``union``, each radius is at least the refined one.

    Returns (r, r_cage, set points per finger of the uniform grid); r_cage is NaN with ``cage=False``.
    """
    from cagekit.energy.grids import finger_setpoint_grid

    st = PoseStencil(field, pose, d, sizes)
    hand = field.hand
    fine = [finger_setpoint_grid(f, per_joint) for f in hand.fingers]
    if st.flat_axes():
        return 0.0, 0.0, len(fine[0])
    G, P, T, X = [], [], [], []
    for k in range(2):
        g, p = st.evaluate(k, fine[k])
        th, ex = fine[k], np.zeros(len(fine[k]), dtype=bool)
        if union is not None:
            s = union.sets[k]
            g, p, th = np.vstack([g, s.forces]), np.concatenate([p, s.points]), np.vstack([th, s.theta])
            ex = np.concatenate([ex, s.exact])
        G.append(np.ascontiguousarray(g))
        P.append(np.ascontiguousarray(p))
        T.append(th)
        X.append(ex)

    drop = [0.0 if union is None else float(union.drop)]  # the largest force change seen (the facet band)

    def check(idx_per_finger) -> bool:
        """Verify the set points of the masks (per finger) not yet verified; True when any changed."""
        changed = False
        for k, idx in enumerate(idx_per_finger):
            need = np.flatnonzero(idx & ~X[k])
            if len(need):
                g, p = st.evaluate(k, T[k][need], verify)
                drop[0] = max(drop[0], float(np.max(np.linalg.norm(G[k][need] - g, axis=1))))
                G[k][need], P[k][need] = g, p
                X[k][need] = True
                changed = True
        return changed

    for _ in range(iterations):
        r = minkowski_ball_radius(G)
        if not verify or not check(plain_deciding(G, verify_facets, drop[0], band)):
            break
    if union is not None and not verify:
        r = max(r, union.r[-1])
    if r <= 0.0 or not cage:
        return r, (0.0 if r <= 0.0 else float("nan")), len(fine[0])
    extra = np.zeros((0, 2), dtype=np.int64)
    if union is not None and union.cage_pairs is not None:
        extra = union.cage_pairs + np.array([len(fine[0]), len(fine[1])], dtype=np.int64)
    for _ in range(iterations):
        pairs, pts = _cage_hull(G, P, len(fine[0]), len(fine[1]), extra, field, pose, containment, chunk_pairs, d)
        rc = nearest_facets(pts, 1)[0] if len(pts) > d else 0.0
        if not verify or not check(cage_deciding(pairs, pts, [len(g) for g in G], verify_facets, drop[0], band)):
            break
    if union is not None and not verify:
        rc = max(rc, union.rc[-1])
    return r, rc, len(fine[0])


def _cage_hull(G, P, sa: int, sb: int, extra, field, pose, containment, chunk_pairs, d):
    """The hull vertices (pairs (h, 2) and points (h, d)) of the caging set of every pair of the first ``sa`` x
    ``sb`` set points and the ``extra`` pairs, evaluated in chunks."""
    from cagekit.metrics.strength import cage_strength_kernel

    q = np.ascontiguousarray(field.grid.poses[tuple(pose)][None, :])
    keep_pairs, keep = np.zeros((0, 2), dtype=np.int64), np.zeros((0, d))
    step = max(1, chunk_pairs // sb)
    chunks = [np.stack(np.meshgrid(np.arange(a0, min(sa, a0 + step)), np.arange(sb), indexing="ij"),
                       axis=-1).reshape(-1, 2).astype(np.int64) for a0 in range(0, sa, step)]
    if len(extra):
        chunks.append(np.ascontiguousarray(extra, dtype=np.int64))
    for pairs in chunks:
        s = np.empty((len(pairs), 1))
        cage_strength_kernel(P[0][:, None], P[1][:, None], pairs, q, float(field.shape.min_width), bool(containment),
                             TOL_CONTACT, s)
        pts = s[:, 0:1] * (G[0][pairs[:, 0]] + G[1][pairs[:, 1]])
        live = (s[:, 0] > 0.0) & np.any(pts != 0.0, axis=1)
        keep_pairs, keep = np.vstack([keep_pairs, pairs[live]]), np.vstack([keep, pts[live]])
        if len(keep) > d + 1:
            h = hull_index(keep)
            keep_pairs, keep = keep_pairs[h], keep[h]
    return keep_pairs, keep
