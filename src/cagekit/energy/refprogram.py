"""The model-independent part of the reference solvers (docs: The model, The energy forward model).

The planar (:mod:`cagekit.energy.reference`), spatial (:mod:`cagekit.spatial.reference`) and
under-actuated references share: the program of a fully actuated finger over the box [lo, theta]
(:func:`solve_box_program`, SLSQP seeded from a coarse pass), the coarse grid (:func:`coarse_sizes`,
:func:`coarse_axes_through`), the open configuration's grid component (:func:`grid_component`), seed
spreading (:func:`spread_seeds`), the gap oracle's path tests (:class:`GapProblem`) and the result type
(:class:`FingerSolution`).  A model supplies the gaps.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize, sparse
from scipy.sparse import csgraph

from cagekit.constants import TOL_CONTACT

__all__ = ["FingerSolution", "GapProblem", "coarse_sizes", "coarse_axes_through", "grid_component", "spread_seeds",
           "solve_box_program"]

#: Coarse-pass points per joint, by the number of joints in the finger: planar fingers (21 each beyond three
#: joints) and spatial ones (four joints added; 11 each beyond).
PLANAR_COARSE = {1: (721,), 2: (181, 91), 3: (61, 41, 41)}
SPATIAL_COARSE = {**PLANAR_COARSE, 4: (21, 17, 15, 15)}


@dataclass(frozen=True)
class FingerSolution:
    """Result for one finger: ``valid`` False when the open finger overlaps the object."""

    valid: bool
    energy: float
    displaced: np.ndarray
    contact: bool


class GapProblem:
    """A gap oracle for one finger and object pose: subclasses give ``gap(a)`` (the least signed gap of the
    links at configuration a) and ``gaps(a)`` (one per link, the SLSQP constraints)."""

    def free(self, a) -> bool:
        """Configuration ``a`` is collision-free (to :data:`~cagekit.constants.TOL_CONTACT`)."""
        return self.gap(a) >= -TOL_CONTACT

    def path_free(self, a, b, n: int = 64) -> bool:
        """The straight motion from ``a`` to ``b`` is collision-free at ``n`` points."""
        return all(self.free(a + (b - a) * t) for t in np.linspace(0.0, 1.0, n))


def coarse_sizes(finger) -> tuple[int, ...]:
    """Points per joint of the planar reference's coarse joint grid (:data:`PLANAR_COARSE`)."""
    n = finger.n_joints
    return PLANAR_COARSE.get(n, (21,) * n)


def coarse_axes_through(lo, hi, theta, sizes) -> list[np.ndarray]:
    """Uniform axes over [lo_j, hi_j] (``sizes[j]`` points) with the set point theta_j (clipped to the range)
    inserted on each (not repeated where it is a grid point).  The uniform axes are cached (the polish asks for
    them once per set point); the arrays returned are new."""
    out = []
    for j, m in enumerate(sizes):
        a, b = float(lo[j]), float(hi[j])
        base = _uniform_axis(a, b, int(m))
        v = min(max(float(theta[j]), a), b)
        i = int(np.searchsorted(base, v))
        out.append(base.copy() if i < len(base) and base[i] == v else np.insert(base, i, v))
    return out


@functools.lru_cache(maxsize=256)
def _uniform_axis(lo: float, hi: float, m: int) -> np.ndarray:
    return np.linspace(lo, hi, m)


def grid_component(ok: np.ndarray, gap: np.ndarray, axes, lever, refine=None) -> np.ndarray:
    """The component of the grid cell (0, ..., 0) among the ``ok`` cells of a coarse grid.

    Two neighbouring ``ok`` cells along axis j are joined when ``gap_a + gap_b >= step * lever[j]``
    (the straight motion between them is then provably collision-free); ``refine(a, b, both, link)``,
    when given, may then set more of the links in place (``a``, ``b``: the index tuples of the two
    sides, ``both``: both cells ok).  Components by scipy.sparse.csgraph.  Shared by the planar and
    spatial references (:func:`open_component`, :func:`cagekit.spatial.reference.open_component`).
    """
    index = np.arange(ok.size).reshape(ok.shape)
    rows, cols = [], []
    for j in range(ok.ndim):
        sl_a = [slice(None)] * ok.ndim
        sl_b = [slice(None)] * ok.ndim
        sl_a[j] = slice(0, -1)
        sl_b[j] = slice(1, None)
        step = np.diff(axes[j]).reshape([-1 if k == j else 1 for k in range(ok.ndim)])
        a, b = tuple(sl_a), tuple(sl_b)
        both = ok[a] & ok[b]
        link = both & (gap[a] + gap[b] >= step * lever[j])
        if refine is not None:
            refine(a, b, both, link)
        rows.append(index[a][link])
        cols.append(index[b][link])
    rows = np.concatenate(rows)
    cols = np.concatenate(cols)
    graph = sparse.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(ok.size, ok.size)).tocsr()
    _, labels = csgraph.connected_components(graph, directed=False)
    labels = labels.reshape(ok.shape)
    return ok & (labels == labels[(0,) * ok.ndim])


def spread_seeds(cand: np.ndarray, order, starts: int, spacing: int = 3) -> list[np.ndarray]:
    """The first ``starts`` grid cells of ``cand`` in ``order``, each at least ``spacing`` steps (max norm)
    from the earlier ones, so that separate contact regions each get an SLSQP start."""
    seeds: list[np.ndarray] = []
    for i in order:
        c = cand[i]
        if all(np.max(np.abs(c - s)) >= spacing for s in seeds):
            seeds.append(c)
        if len(seeds) >= starts:
            break
    return seeds


def solve_box_program(finger, shape, pose, setpoint, *, starts: int, problem, coarse_axes, open_component,
                      result):
    """The model-independent part of a fully actuated reference solve (the program of :mod:`cagekit.energy.reference`).

    Shared by the planar (:mod:`cagekit.energy.reference`) and the spatial (:mod:`cagekit.spatial.reference`)
    references:
    ``problem(finger, shape, pose)`` gives the gap oracle (``gap``, ``gaps``, ``free``, ``path_free``),
    ``coarse_axes(finger, theta)`` and ``open_component(finger, shape, pose, axes, mesh, below)`` the
    coarse pass, and ``result(valid, energy, displaced, contact)`` the returned solution.
    """
    theta = np.asarray(setpoint, dtype=float)
    lo, w = finger.lo, finger.weights
    prob = problem(finger, shape, pose)
    nan = np.full(finger.n_joints, np.nan)
    if not prob.free(lo):
        return result(False, math.nan, nan, False)
    if prob.free(theta) and prob.path_free(lo, theta):
        return result(True, 0.0, theta.copy(), False)

    # The set point is inserted on every axis of the coarse grid: when theta lies within one coarse
    # step beyond an obstacle edge, the admissible configurations between the edge and theta (and
    # theta itself, reached around the object) exist on no uniform grid cell <= theta.
    axes = coarse_axes(finger, theta)
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    below = np.all(mesh <= theta + 1e-12, axis=-1)
    comp = open_component(finger, shape, pose, axes, mesh, below)
    cand = np.argwhere(comp & below)
    vals = (mesh[tuple(cand.T)] * w).sum(-1)
    order = np.argsort(-vals, kind="stable")
    best_alpha = mesh[tuple(cand[order[0]])].copy()
    best_val = float(best_alpha @ w)

    # Seeds: the best cell, then the best cells at least a few grid steps away from earlier seeds,
    # so that separate contact regions each get a start.
    seeds = spread_seeds(cand, order, starts)
    bounds = [(lo[j], theta[j]) for j in range(finger.n_joints)]
    cons = [{"type": "ineq", "fun": lambda a, j=j: prob.gaps(a)[j]} for j in range(finger.n_joints)]
    for c in seeds:
        a0 = mesh[tuple(c)]
        res = optimize.minimize(lambda a: -float(a @ w), a0, jac=lambda a: -w, method="SLSQP", bounds=bounds,
                                constraints=cons, options={"ftol": 1e-12, "maxiter": 200})
        a = np.clip(res.x, lo, theta)
        if prob.gap(a) < -1e-7 or not prob.path_free(a0, a):
            continue
        val = float(a @ w)
        if val > best_val:
            best_val, best_alpha = val, a
    energy = max(0.0, float(w @ theta) - best_val)
    return result(True, energy, best_alpha, energy > 0.0)
