"""The fast energy engine, independent of the kinematic model: one algorithm for planar and spatial fingers.

This module is its Python front (:func:`solve_batch`); the pieces live in :mod:`.hooks` (model registry and
hooks), :mod:`.jointgrids` (joint grids), :mod:`.moves` (certified moves, refinement) and :mod:`.closing` (the
per-pose solve).

For one finger (a serial chain with ``n`` actuated coordinates, energy weights ``w`` and hard stops
``lo <= alpha <= hi``) and one object pose, the program of the documentation (The model, The energy forward model) is solved for *every* set
point of a batch at once:

1. **gap grid**: a lower bound of the smallest link gap of every cell of a Cartesian joint grid,
   written level by level so that link j is evaluated once per prefix (joints 0..j), not per cell;
2. **reachability by closing** (one pass in C order): a free cell is admissible when a predecessor
   one step back along any non-empty set of axes is, and the move between them is certified
   collision-free (see below).  Such paths stay in the box [lo, cell], so one pass serves every
   set point (a joint is never driven past its set point);
3. **prefix maximum** of ``w . alpha`` over the admissible cells along each joint axis: the grid
   optimum below every set point at once, since U*(theta) = w . theta - max {w . alpha : alpha
   admissible, alpha <= theta};
4. **contact refinement**: each joint in turn (distal first, two sweeps) is pushed toward its set
   point until first contact, then trade moves (back one joint off a grid step, push another,
   push the first back; kept when w . alpha grows) slide the result along the contact.

**Certified moves.**  Every straight joint-space move (a grid edge, a push) is proven collision-
free by gap bounds: links move at most ``lever . |delta alpha|`` along it, so a move whose end gaps
add up to that bound cannot collide; otherwise it is halved (the push searches the left half
first) down to a fixed depth, where a piece is taken on its end samples, and the first contact is
then found by bisection.  Far from the object one or two gap evaluations certify a whole move, and
a thin sliver of the object is not skipped unless it is thinner than the link motion over a
finest piece (CERT_DEPTH, EDGE_DEPTH).

Only a few things depend on the model (planar chain against a planar shape, DH chain against a
solid, ...).  A model is a ``namedtuple`` class of arrays (the finger) and a scene tuple (the
object); :func:`register_model` binds the class to compiled (Numba) functions:

``pose_context(model, scene, pose_row) -> ctx``
    Precomputes whatever the tests need for one object pose (cosines, a rotation matrix ...).
``config_free(alpha, model, scene, ctx) -> bool``
    No link of configuration ``alpha`` overlaps the object (touching allowed).
``gap_grid(G, sizes, model, scene, ctx, gap)``
    A lower bound of each grid cell's smallest link gap (C order; free iff gap >= -TOL_CONTACT).
``gap_from(alpha, j0, model, scene, ctx) -> float``
    A lower bound of the gap of links j0..n-1 (those that move with joint j0).
``free_grid(G, sizes, model, scene, ctx, free)``
    The collision-free mask over the joint grid (used by the tendon-finger engine).
``out_of_reach(model, scene, ctx, G, sizes) -> bool``
    True only when no configuration in the joint ranges can touch the object (a cheap bound); every
    set point is then reached freely.

The compiled kernels dispatch on the model's namedtuple class at compile time (``numba.extending.
overload``), so each model gets its own specialised machine code, the kernels are cached on disk,
and nothing is copied per model.  Note Numba's cache does not see edits to the model functions in
*other* files: after changing a model kernel, clear ``__pycache__`` (``find src -name '*.nb[ic]'
-delete``).

**The batch and the answer.**  By default a set point's result depends slightly on the other set points
of its batch, for two reasons: (a) the batch's set-point values are inserted into the joint axes
(:func:`~cagekit.energy.jointgrids.insert_setpoints`, when a joint has at most MAX_INSERTED distinct
values), so the grid and its steps depend on the batch; (b) a refined result of a higher set point may
serve the set points below it (the end of :func:`~cagekit.energy.closing._solve_pose`).  Insertion
represents a corridor just below a set point; reuse takes a better admissible optimum than the set
point's own refinement finds, and saves that refinement.
``independent=True`` turns both off: plain uniform axes of ``sizes`` (:func:`joint_grid`) and every set
point refined from its own grid optimum, so that U*(theta, q) is a function of theta and q alone (given
the model and ``sizes``), bit for bit the same whether theta is evaluated alone, in a uniform grid of set
points, or among arbitrary others.  Adaptive per-pose refinement of the actuation inputs (issue #17)
needs exactly that: it adds set points around the ones that matter and compares energies across
batches.  The cost: without insertion a corridor narrower than a grid step just below a set point (a
link clearing the object by a hair at theta) may not be represented, so a set point between grid values
can come out blocked where the reference reaches it (see insert_setpoints); and without reuse every
contact set point is refined on its own.  Measured (issue #17, one thread): a planar RRR finger, 7 set
points per joint (on the (49, 25, 25) joint grid, so only the reuse differs), 15 x 15 poses, 72 % of the
pairs in contact: at most 7e-7 U_max from the default mode, 3.5 times its time; a Model B finger (P R R,
5 set points per joint, mostly between grid values): 113 of 55000 pairs differ by more than 1e-6 U_max,
by up to 0.35 U_max (corridors just below a set point; the reference is closer to the default mode in
87 of them, to the independent one in 26), in the same time.  Set points on joint-grid values avoid the
corridor cost.  The default stays the batch-dependent mode (stored results and running sweeps depend on
it, bit for bit).

Per pose the cost is about prod(sizes) link gaps for the grid, a few more per grid edge near the
object, and O(S * n^2) pushes for the refinement of S set points; poses run in parallel (``prange``).
"""

from __future__ import annotations

import numpy as np

from cagekit.energy.closing import field_kernel
from cagekit.energy.hooks import (borrow, cell_gaps, check_registered, config_free,  # noqa: F401
                                  free_grid, gap_from, out_of_reach, pose_context, register_model,
                                  registered_models)
from cagekit.energy.jointgrids import (MAX_INSERTED, grid_index, insert_setpoints, joint_grid,  # noqa: F401
                                       setpoint_axes)
from cagekit.energy.moves import CERT_DEPTH, EDGE_DEPTH, PUSH_STEPS  # noqa: F401

__all__ = ["register_model", "registered_models", "solve_batch", "batch_arrays", "joint_grid", "grid_index"]


def batch_arrays(poses, setpoints, pose_dim: int, n: int, sizes, default_sizes, finger):
    """The fronts' inputs: poses (P, pose_dim) and set points (S, n) as contiguous float arrays, and the grid
    sizes (``default_sizes(finger)`` when None)."""
    poses = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, pose_dim))
    theta = np.ascontiguousarray(np.asarray(setpoints, dtype=float).reshape(-1, n))
    sizes = default_sizes(finger) if sizes is None else tuple(int(s) for s in sizes)
    return poses, theta, sizes


def solve_batch(model, scene, lo, hi, weights, poses, setpoints, sizes, levers, iters: int = 8, *,
                independent: bool = False):
    """Run the engine for one finger model against one object over poses x set points.

    Parameters
    ----------
    model : registered namedtuple
        The finger's kernel arrays (see :func:`register_model`).
    scene : tuple
        The object's kernel arrays, as the model's hooks expect them.
    lo, hi, weights : (n,) float
        Hard stops and energy weights tau_i K_i of the finger's actuated coordinates.
    poses : (P, d) float
        Object poses, one row each, in the model's pose parameterisation.
    setpoints : (S, n) float
        Commanded set points inside [lo, hi].
    sizes : (n,) int
        Joint-grid resolution (each >= 2).
    iters : int
        Bisection steps of the contact refinement.
    levers : (n,) float
        Per joint, the largest distance a link point moves per unit joint motion (>= 0): the
        bound with which the links' gaps certify moves collision-free (grid edges, pushes).
    independent : bool
        Make each set point's result a function of that set point and the pose only (module docstring,
        "The batch and the answer"): no set point inserted into the joint axes, no refined result shared
        between set points.  Default False: the batch-dependent mode, unchanged bit for bit.

    Returns
    -------
    energy : (S, P) float
        NaN where the open finger overlaps the object.
    displaced : (S, P, n) float
    """
    check_registered(model)
    lo = np.ascontiguousarray(lo, dtype=float)
    hi = np.ascontiguousarray(hi, dtype=float)
    w = np.ascontiguousarray(weights, dtype=float)
    poses = np.ascontiguousarray(poses, dtype=float)
    theta = np.ascontiguousarray(setpoints, dtype=float).reshape(-1, len(lo))
    G, sz = joint_grid(lo, hi, sizes)
    if np.any(sz < 2):
        raise ValueError(f"every joint grid needs at least 2 values, got {tuple(sz)}")
    G, sz, steps, kidx = setpoint_axes(G, sz, theta, insert=not independent)
    energy = np.empty((len(theta), len(poses)))
    displaced = np.empty((len(theta), len(poses), len(lo)))
    lever = np.ascontiguousarray(levers, dtype=float)
    if lever.shape != lo.shape or not np.all(lever >= 0):
        raise ValueError("levers must be non-negative, one per joint")
    move = steps * lever
    span = np.where(hi > lo, hi - lo, 1.0)
    order = np.argsort(-((theta - lo) / span).sum(axis=1), kind="stable").astype(np.int64)
    field_kernel(G, sz, steps, move, lever, lo, w, model, scene, poses, theta, kidx, order, not independent, iters,
                 energy, displaced)
    return energy, displaced
