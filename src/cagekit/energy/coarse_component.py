"""The open configuration's component on a coarse joint grid inside the box [lo, theta], compiled.

The same search as :func:`cagekit.energy.reference.open_component` (free cells, two neighbours joined when
``gap_a + gap_b >= step * lever`` proves the straight motion free, otherwise when the motion is free at 16
sub-steps), restricted to the grid's sub-box at or below theta (cells beyond it are never free in that search),
by a breadth-first walk from the open configuration's cell instead of a sparse graph: the polish runs it once
per polished (set point, pose), where the NumPy version's fixed cost dominated (:mod:`cagekit.energy.polish`).
Gaps come from the compiled kinematics (:func:`cagekit.energy.cspace.config_gap`), which can differ from the
NumPy forward kinematics in the last bits, so a cell within rounding of a threshold can be classed differently
(measured in tests/energy/test_coarse_component.py).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.cspace import chain_levers, config_gap

__all__ = ["box_component", "component_seed_cells", "sub_box"]

_SUB = np.linspace(0.0, 1.0, 18)[1:-1]


def box_component(finger, shape, pose, axes, theta) -> tuple[np.ndarray, list[np.ndarray]]:
    """The component cells of the open configuration's grid cell among the free cells of the grid ``axes``
    (ascending, theta on each) within [lo, theta].

    Returns
    -------
    comp : (m_0, ..., m_{n-1}) bool
        Over the sub-box of the axes' points at or below theta (+1e-12): the component's cells (all False when
        the open configuration's cell is not free).
    sub_axes : list of (m_j,) float
        That sub-box's axes.
    """
    sub, dims, comp = _component(finger, shape, pose, axes, theta)
    return comp.reshape(tuple(dims)), sub


def sub_box(finger, axes, theta) -> tuple:
    """What :func:`component_seed_cells` needs of the finger and the set point alone (the sub-box's axes, its
    points per axis, the padded axes, the joints' levers and the finger's kernel arrays): computed once per set
    point and passed as ``box`` for each of its poses."""
    theta = np.asarray(theta, dtype=float)
    sub = [np.asarray(a, dtype=float)[np.asarray(a) <= theta[j] + 1e-12] for j, a in enumerate(axes)]
    dims = np.array([len(a) for a in sub], dtype=np.int64)
    ax = _padded(sub, dims) if np.all(dims > 0) else None
    return sub, dims, ax, chain_levers(finger), finger.kernel_arrays()


def _component(finger, shape, pose, axes, theta, box=None):
    """The sub-box's axes, points per axis and flat component mask (all False for an empty sub-box)."""
    sub, dims, ax, lever, karr = sub_box(finger, axes, theta) if box is None else box
    if ax is None:
        return sub, dims, np.zeros(int(np.prod(dims)), dtype=bool)
    pose = np.asarray(pose, dtype=float)
    comp = _walk(ax, dims, lever, *karr, *shape.kernel_arrays, float(pose[0]), float(pose[1]),
                 float(np.cos(pose[2])), float(np.sin(pose[2])), _SUB, TOL_CONTACT)
    return sub, dims, comp


def _padded(sub, dims) -> np.ndarray:
    ax = np.zeros((len(sub), int(dims.max())))
    for j, a in enumerate(sub):
        ax[j, :len(a)] = a
    return ax


def component_seed_cells(finger, shape, pose, axes, theta, starts: int, spacing: int = 3, box=None
                         ) -> tuple[list[np.ndarray], np.ndarray]:
    """The best ``starts`` cells of :func:`box_component` by ``w . alpha`` (highest first, ties in C order), each at
    least ``spacing`` cells (max norm) from the earlier ones: the sub-box's axes and the cells, (k, n) int
    (:func:`cagekit.energy.refprogram.spread_seeds` of that order, compiled with the walk); ``box``:
    :func:`sub_box` of the same finger, axes and theta, when already computed."""
    box = sub_box(finger, axes, theta) if box is None else box
    sub, dims, comp = _component(finger, shape, pose, axes, theta, box)
    if not comp.any():
        return sub, np.zeros((0, len(sub)), dtype=np.int64)
    return sub, _spread(comp, box[2], dims, np.asarray(finger.weights, dtype=float), starts, spacing)


@nb.njit(cache=True)
def _spread(comp, ax, dims, w, starts, spacing):
    n = dims.shape[0]
    stride = np.ones(n, dtype=np.int64)
    for j in range(n - 2, -1, -1):
        stride[j] = stride[j + 1] * dims[j + 1]
    cells = np.nonzero(comp)[0]
    vals = np.empty(cells.shape[0])
    for t in range(cells.shape[0]):
        r = cells[t]
        v = 0.0
        for j in range(n):
            v += ax[j, r // stride[j]] * w[j]
            r %= stride[j]
        vals[t] = -v
    order = np.argsort(vals, kind="mergesort")
    out = np.empty((starts, n), dtype=np.int64)
    k = 0
    c = np.empty(n, dtype=np.int64)
    for t in range(order.shape[0]):
        r = cells[order[t]]
        for j in range(n):
            c[j] = r // stride[j]
            r %= stride[j]
        far = True
        for u in range(k):
            m = 0
            for j in range(n):
                m = max(m, abs(c[j] - out[u, j]))
            if m < spacing:
                far = False
                break
        if far:
            out[k] = c
            k += 1
            if k >= starts:
                break
    return out[:k]


@nb.njit(cache=True)
def _walk(ax, dims, lever, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s, sub, tol):
    n = dims.shape[0]
    total = 1
    for j in range(n):
        total *= dims[j]
    stride = np.ones(n, dtype=np.int64)
    for j in range(n - 2, -1, -1):
        stride[j] = stride[j + 1] * dims[j + 1]
    gap = np.empty(total)
    q = np.empty(n)
    for k in range(total):
        r = k
        for j in range(n):
            q[j] = ax[j, r // stride[j]]
            r %= stride[j]
        gap[k] = config_gap(q, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s)
    comp = np.zeros(total, dtype=np.bool_)
    if gap[0] < -tol:
        return comp
    queue = np.empty(total, dtype=np.int64)
    queue[0] = 0
    comp[0] = True
    head, tail = 0, 1
    qa = np.empty(n)
    qb = np.empty(n)
    while head < tail:
        k = queue[head]
        head += 1
        r = k
        for j in range(n):
            qa[j] = ax[j, r // stride[j]]
            r %= stride[j]
        for j in range(n):
            i = (k // stride[j]) % dims[j]
            for d in (-1, 1):
                if i + d < 0 or i + d >= dims[j]:
                    continue
                m = k + d * stride[j]
                if comp[m] or gap[m] < -tol:
                    continue
                step = abs(ax[j, i + d] - ax[j, i])
                joined = gap[k] + gap[m] >= step * lever[j]
                if not joined:
                    for t in range(n):
                        qb[t] = qa[t]
                    qb[j] = ax[j, i + d]
                    joined = True
                    for t in range(sub.shape[0]):
                        # the move from the lower cell to the upper one, at the reference's sub-steps
                        lo_v = min(qa[j], qb[j])
                        hi_v = max(qa[j], qb[j])
                        q[:] = qa
                        q[j] = lo_v + (hi_v - lo_v) * sub[t]
                        if config_gap(q, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c,
                                      s) < -tol:
                            joined = False
                            break
                if joined:
                    comp[m] = True
                    queue[tail] = m
                    tail += 1
    return comp
