"""Joint grids of the engines: uniform axes with both hard stops, the set points' own values inserted (or not:
the engines' ``independent`` mode), and the index of each set point's cell (:mod:`cagekit.energy.engine`,
:mod:`cagekit.energy.coupled`)."""

from __future__ import annotations

import numpy as np

__all__ = ["joint_grid", "insert_setpoints", "grid_index", "setpoint_axes", "MAX_INSERTED"]


def joint_grid(lo: np.ndarray, hi: np.ndarray, sizes) -> tuple[np.ndarray, np.ndarray]:
    """Uniform grids including both hard stops: ``G`` (n, Nmax) and ``sizes`` (n,) int64."""
    sizes = np.asarray(sizes, dtype=np.int64)
    G = np.zeros((len(sizes), int(sizes.max())))
    for j, N in enumerate(sizes):
        G[j, :N] = np.linspace(lo[j], hi[j], N)
    return G, sizes


#: Distinct set-point values per joint up to which they are inserted into the joint axes.
MAX_INSERTED = 16


def insert_setpoints(G: np.ndarray, sizes: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Add the set points' own values to each joint axis (when there are at most MAX_INSERTED).

    The box [lo, theta] is then a sub-grid: a corridor narrower than a grid step just below a set
    point (a link clearing the object by a hair at theta) is represented, as in the reference
    solver.  Fields use few distinct values per joint, single evaluations one.

    The axes, and so every set point's energy, then depend on the *batch*: a set point's U* can change
    (slightly, rarely) with the other set points evaluated beside it.  The engines' ``independent`` mode
    (:func:`setpoint_axes` with ``insert=False``) skips this insertion, so that U* is a function of the set
    point and the pose alone; it gives up the corridor above.
    """
    axes = []
    for j in range(len(sizes)):
        ax = G[j, :sizes[j]]
        vals = np.unique(theta[:, j])
        if len(vals) <= MAX_INSERTED:
            ax = np.unique(np.concatenate([ax, np.clip(vals, ax[0], ax[-1])]))
            # Merge values closer than 1e-9 of the span (duplicates up to rounding).
            keep = np.concatenate([[True], np.diff(ax) > 1e-9 * max(ax[-1] - ax[0], 1e-300)])
            ax = ax[keep]
        axes.append(ax)
    sz = np.array([len(a) for a in axes], dtype=np.int64)
    out = np.zeros((len(sz), int(sz.max())))
    for j, a in enumerate(axes):
        out[j, :len(a)] = a
    return out, sz


def grid_index(theta: np.ndarray, lo: np.ndarray, steps: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Index of the last grid value <= theta on each joint (a small slack absorbs rounding); (S, n) int64."""
    # A joint with an empty range (lo == hi, e.g. a palm slider of a zero-width palm) has step 0:
    # its only grid value is its stop.
    safe = np.where(steps > 0, steps, 1.0)
    kidx = np.where(steps > 0, np.floor((theta - lo) / safe + 1e-9), 0.0).astype(np.int64)
    return np.clip(kidx, 0, sizes - 1)


def setpoint_axes(G: np.ndarray, sizes: np.ndarray, theta: np.ndarray, insert: bool = True):
    """The uniform grid ``G, sizes`` with the set points ``theta`` (S, n) inserted (:func:`insert_setpoints`).

    Returns ``(G, sizes, steps, kidx)``: the axes, their sizes, each axis's widest spacing (n,) (it bounds
    refinement moves and link motion) and each set point's cell, the last axis value <= theta (S, n) int64.

    With ``insert=False`` the axes are ``G, sizes`` unchanged (no set point inserted): the grid and the steps
    then do not depend on the set points, and each set point's cell depends on that set point alone, not on
    the batch (the engines' ``independent`` mode).
    """
    if insert:
        G, sz = insert_setpoints(G, sizes, theta)
    else:
        sz = np.asarray(sizes, dtype=np.int64)
    steps = np.array([np.max(np.diff(G[j, :sz[j]])) if sz[j] > 1 else 0.0 for j in range(len(sz))])
    kidx = np.stack([np.searchsorted(G[j, :sz[j]], theta[:, j] + 1e-12, side="right") - 1
                     for j in range(len(sz))], axis=1).astype(np.int64)
    kidx = np.clip(kidx, 0, sz - 1)
    return G, sz, steps, kidx
