"""The per-pose solve of :mod:`cagekit.energy.engine` (steps 1-3 of its docstring: gap grid, reachability by
closing, prefix maximum; then the set points' refinement), and the pose-level pieces it shares with the
tendon-coupled engine (:mod:`cagekit.energy.coupled`): grid strides, the trivial poses, result filling.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.hooks import borrow, cell_gaps, config_free, out_of_reach, pose_context
from cagekit.energy.moves import EDGE_DEPTH, move_free, refine

__all__ = ["field_kernel", "grid_strides", "axis_extent", "trivial_pose", "fill_reached"]


@nb.njit(cache=True, inline="always")
def grid_strides(sizes):
    """(number of cells, C-order strides (n,) int64) of the joint grid of ``sizes``."""
    n = sizes.shape[0]
    total = 1
    for j in range(n):
        total *= sizes[j]
    strides = np.empty(n, dtype=np.int64)
    st = 1
    for j in range(n - 1, -1, -1):
        strides[j] = st
        st *= sizes[j]
    return total, strides


@nb.njit(cache=True, inline="always")
def axis_extent(G, sizes, j):
    """Largest |value| on joint j's axis (a prismatic joint's largest extension)."""
    return max(abs(G[j, 0]), abs(G[j, sizes[j] - 1]))


@nb.njit(cache=True, inline="always")
def fill_reached(p, reached, energy, displaced):
    """Pose p: energy 0 at every set point i, displaced to ``reached[i]`` (the set point or rest)."""
    for i in range(reached.shape[0]):
        energy[i, p] = 0.0
        for j in range(reached.shape[1]):
            displaced[i, p, j] = reached[i, j]


@nb.njit(cache=True, inline="always")
def trivial_pose(p, lo, G, sizes, model, scene, ctx, reached, energy, displaced):
    """Fill pose p and return True when the open finger overlaps the object (NaN everywhere) or the object
    is out of reach (:func:`fill_reached`); False when the pose needs solving."""
    if not config_free(lo, model, scene, ctx):
        for i in range(reached.shape[0]):
            energy[i, p] = np.nan
            for j in range(reached.shape[1]):
                displaced[i, p, j] = np.nan
        return True
    if out_of_reach(model, scene, ctx, G, sizes):
        fill_reached(p, reached, energy, displaced)
        return True
    return False


@nb.njit(cache=True, parallel=True)
def field_kernel(G, sizes, steps, move, lever, lo, w, model, scene, poses, theta, kidx, order, reuse, iters, energy,
                 displaced):
    """U* and alpha* for every (set point, pose): energy (S, P), displaced (S, P, n); poses in parallel.

    ``reuse``: a refined result may serve the set points below it (:func:`_solve_pose`); False solves each
    set point on its own (the engine's ``independent`` mode).
    """
    total, strides = grid_strides(sizes)
    for p in nb.prange(poses.shape[0]):
        _solve_pose(p, G, sizes, strides, total, steps, move, lever, lo, w, model, scene, poses, theta, kidx, order,
                    reuse, iters, energy, displaced)


@nb.njit(cache=True)
def _solve_pose(p, G, sizes, strides, total, steps, move, lever, lo, w, model, scene, poses, theta, kidx, order, reuse,
                iters, energy, displaced):
    """All set points at pose ``p`` (steps 1-4 of the module docstring)."""
    # Borrowed views (no reference counting) for the hot loops below; the caller holds the arrays.
    model = borrow(model)
    scene = borrow(scene)
    G, sizes, strides, steps, move, lever, lo, w, theta, kidx, order = borrow((G, sizes, strides, steps, move, lever,
                                                                              lo, w, theta, kidx, order))
    n = sizes.shape[0]
    S = theta.shape[0]
    ctx = pose_context(model, scene, poses[p])
    # The open finger overlaps (NaN), or no configuration touches the object (every set point reached).
    if trivial_pose(p, lo, G, sizes, model, scene, ctx, theta, energy, displaced):
        return
    # Reachability by closing: a cell is admissible when a path that only closes joints leads to it
    # from the open cell (index 0) through free cells, each move certified collision-free (first by
    # the two cells' gaps against the largest link motion between them, ``move``, then by
    # _move_free with the gaps of the links that move).  Every such path stays in
    # the box [lo, cell], so the set is the same for every set point (a joint is never driven past
    # its set point) and one pass serves them all; C order visits each predecessor first.
    gap = np.empty(total)
    cell_gaps(G, sizes, model, scene, ctx, gap)
    # Out of reach, exactly: every configuration of the range box lies within half a grid step per
    # joint of a cell, so links come within half the summed link motion of one; when every cell's
    # gap exceeds that, no configuration touches the object.
    half = 0.0
    for j in range(n):
        half += 0.5 * move[j]
    gmin = np.inf
    for idx in range(total):
        if gap[idx] < gmin:
            gmin = gap[idx]
    if gmin > half:
        fill_reached(p, theta, energy, displaced)
        return
    # One pass in C order with an odometer of grid coordinates (integer division per cell and axis
    # was the kernel's largest cost): reachability, and w . alpha of every reachable cell.
    comp = np.zeros(total, dtype=np.bool_)
    best = np.empty(total)
    arg = np.empty(total, dtype=np.int64)
    coord = np.zeros(n, dtype=np.int64)
    qa = np.empty(n)
    qb = np.empty(n)
    for idx in range(total):
        arg[idx] = idx
        ok = False
        if gap[idx] >= -TOL_CONTACT:
            if idx == 0:
                ok = True
            else:
                # Predecessors: one step back along any non-empty set of axes (straight and
                # diagonal closing moves), so corridors that a diagonal path passes are not lost.
                for msk in range(1, 1 << n):
                    o = idx
                    mv = 0.0
                    inside = True
                    for j in range(n):
                        if (msk >> j) & 1:
                            if coord[j] == 0:
                                inside = False
                                break
                            o -= strides[j]
                            mv += move[j]
                    if not inside or not comp[o]:
                        continue
                    if gap[o] + gap[idx] >= mv:
                        ok = True
                        break
                    for m in range(n):
                        qb[m] = G[m, coord[m]]
                        qa[m] = G[m, coord[m] - ((msk >> m) & 1)]
                    # Near contact, where the cells' gaps do not prove it, the move is certified
                    # by the gaps of the links that move (see move_free).
                    if move_free(qa, qb, lever, EDGE_DEPTH, model, scene, ctx):
                        ok = True
                        break
        comp[idx] = ok
        if ok:
            v = 0.0
            for m in range(n):
                v += w[m] * G[m, coord[m]]
            best[idx] = v
        else:
            best[idx] = -np.inf
        m = n - 1
        while m >= 0:
            coord[m] += 1
            if coord[m] < sizes[m]:
                break
            coord[m] = 0
            m -= 1
    # Prefix maximum of w . alpha over the admissible cells, with its arg, along each axis.
    for j in range(n):
        st_j = strides[j]
        block = st_j * sizes[j]
        for base in range(0, total, block):
            for idx in range(base + st_j, base + block):
                o = idx - st_j
                if best[o] > best[idx]:
                    best[idx] = best[o]
                    arg[idx] = arg[o]
    alpha = np.empty(n)
    pmax = np.empty((S, n))
    done = np.zeros(S, dtype=np.bool_)
    # Set points in ``order`` (each after every set point above it), so that a refined result can
    # serve the set points below: if alpha*(theta') <= theta for theta' >= theta, and the path to it
    # stayed below theta (pmax), it is admissible for theta, and the best there up to the error of
    # theta' (U*(theta) <= U*(theta') exactly); it is taken when it beats theta's grid optimum.
    # Without ``reuse`` every set point is refined from its own grid optimum, so its result does not
    # depend on the other set points of the batch (the engine's ``independent`` mode).
    for oi in range(S):
        i = order[oi]
        cell = 0
        for j in range(n):
            cell += kidx[i, j] * strides[j]
        a = arg[cell]
        for j in range(n):
            alpha[j] = G[j, (a // strides[j]) % sizes[j]]
        # No contact: theta's own cell is the best reachable one and theta is a short free closing
        # move from it, so the finger reaches its set point (most pairs in a field).
        if a == cell and move_free(alpha, theta[i], lever, 3, model, scene, ctx):
            for j in range(n):
                alpha[j] = theta[i, j]
                pmax[i, j] = theta[i, j]
        else:
            src = -1
            vbest = best[cell]
            for oj in range(oi if reuse else 0):
                k = order[oj]
                if not done[k]:
                    continue
                fits = True
                for j in range(n):
                    if theta[k, j] < theta[i, j] or pmax[k, j] > theta[i, j]:
                        fits = False
                        break
                if fits:
                    v = 0.0
                    for j in range(n):
                        v += w[j] * displaced[k, p, j]
                    if v > vbest:
                        vbest = v
                        src = k
            if src >= 0:
                for j in range(n):
                    alpha[j] = displaced[src, p, j]
                    pmax[i, j] = pmax[src, j]
            else:
                refine(alpha, theta[i], steps, lo, w, model, scene, ctx, iters, lever, pmax[i])
            done[i] = True
        e = 0.0
        for j in range(n):
            e += w[j] * (theta[i, j] - alpha[j])
            displaced[i, p, j] = alpha[j]
        energy[i, p] = max(e, 0.0)
