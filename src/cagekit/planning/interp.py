"""Bilinear interpolation of maps on the position grid, and steepest descent over one map.

Interpolation uses only the defined corners of a grid cell (weights renormalised), so a position
next to an undefined pose still gets a value from its defined neighbours; it is NaN only where all
four corners are undefined.  Positions outside the grid are clamped to it.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["interp_vectors", "interp_scalar", "descend", "descend_many", "descent_steps", "REST", "BOUNDARY",
           "UNDEFINED", "MAX_STEPS", "TRAVEL"]

#: Descent outcomes.
REST, BOUNDARY, UNDEFINED, MAX_STEPS, TRAVEL = 0, 1, 2, 3, 4


@nb.njit(cache=True)
def _bracket(c, v):
    """Index lo with c[lo] <= v < c[lo + 1], for c[0] < v < c[-1] (binary search; c increasing)."""
    lo, hi = 0, c.shape[0] - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if c[mid] <= v:
            lo = mid
        else:
            hi = mid
    return lo


@nb.njit(cache=True)
def _cell(c, v):
    """Grid cell of ``v`` on axis ``c`` and the fraction across it: (lo, t), clamped to the axis."""
    n = c.shape[0]
    if v <= c[0]:
        return 0, 0.0
    if v >= c[n - 1]:
        return n - 2, 1.0
    lo = _bracket(c, v)
    return lo, (v - c[lo]) / (c[lo + 1] - c[lo])


@nb.njit(cache=True)
def _nearest(c, v):
    """Index of the coordinate of axis ``c`` nearest to ``v`` (the lower one on a tie)."""
    n = c.shape[0]
    if v <= c[0]:
        return 0
    if v >= c[n - 1]:
        return n - 1
    lo = _bracket(c, v)
    return lo if v - c[lo] <= c[lo + 1] - v else lo + 1


@nb.njit(cache=True)
def _weights(x, y, px, py):
    i, tx = _cell(x, px)
    j, ty = _cell(y, py)
    return i, j, (1 - tx) * (1 - ty), (1 - tx) * ty, tx * (1 - ty), tx * ty


@nb.njit(cache=True)
def _vec_at(w, x, y, px, py, out):
    """w (n, nx, ny, 2) -> out (n, 2) at (px, py)."""
    i, j, w00, w01, w10, w11 = _weights(x, y, px, py)
    for k in range(w.shape[0]):
        sx = 0.0
        sy = 0.0
        ws = 0.0
        for di, dj, wt in ((0, 0, w00), (0, 1, w01), (1, 0, w10), (1, 1, w11)):
            a = w[k, i + di, j + dj, 0]
            b = w[k, i + di, j + dj, 1]
            if wt > 0.0 and not (math.isnan(a) or math.isnan(b)):
                sx += wt * a
                sy += wt * b
                ws += wt
        if ws > 1e-12:
            out[k, 0] = sx / ws
            out[k, 1] = sy / ws
        else:
            out[k, 0] = np.nan
            out[k, 1] = np.nan


@nb.njit(cache=True)
def _scalar_at(e, x, y, px, py):
    i, j, w00, w01, w10, w11 = _weights(x, y, px, py)
    s = 0.0
    ws = 0.0
    for di, dj, wt in ((0, 0, w00), (0, 1, w01), (1, 0, w10), (1, 1, w11)):
        a = e[i + di, j + dj]
        if wt > 0.0 and not math.isnan(a):
            s += wt * a
            ws += wt
    return s / ws if ws > 1e-12 else np.nan


def interp_vectors(w: np.ndarray, x: np.ndarray, y: np.ndarray, p) -> np.ndarray:
    """Bilinear interpolation of vector maps ``w`` (n, nx, ny, 2) at position ``p``: (n, 2)."""
    out = np.empty((w.shape[0], 2))
    _vec_at(w, x, y, float(p[0]), float(p[1]), out)
    return out


def interp_scalar(e: np.ndarray, x: np.ndarray, y: np.ndarray, p) -> float:
    """Bilinear interpolation of a scalar map ``e`` (nx, ny) at position ``p``."""
    return float(_scalar_at(e, x, y, float(p[0]), float(p[1])))


@nb.njit(cache=True)
def _sample(w, m, x, y, qx, qy):
    """Map ``m`` of ``w`` (n, nx, ny, 2) at (qx, qy) (inside the grid): (allowed, fx, fy).

    ``allowed``: the object may be there, every grid corner that weighs in is a defined pose.
    Undefined poses (the object overlaps the palm or an open finger) are walls; a cell with any
    undefined corner is treated as wall, which keeps the object on the safe side of the unknown
    continuous boundary (at most one grid step from it).  Undefined poses are read from the force
    map (NaN there; the energy map can be finite where the object overlaps the palm).  The force is
    the bilinear interpolation of :func:`interp_vectors` (NaN when no corner is defined)."""
    i, j, w00, w01, w10, w11 = _weights(x, y, qx, qy)
    sx = 0.0
    sy = 0.0
    ws = 0.0
    for di, dj, wt in ((0, 0, w00), (0, 1, w01), (1, 0, w10), (1, 1, w11)):
        if wt > 0.0:
            a = w[m, i + di, j + dj, 0]
            b = w[m, i + di, j + dj, 1]
            if math.isnan(a):
                if wt > 1e-12:
                    return False, np.nan, np.nan
                continue
            if math.isnan(b):
                continue
            sx += wt * a
            sy += wt * b
            ws += wt
    if ws > 1e-12:
        return True, sx / ws, sy / ws
    return True, np.nan, np.nan


@nb.njit(cache=True)
def _try(w, m, x, y, qx, qy):
    """Move to (qx, qy) (clamped to the grid) if the object may be there: (ok, qx, qy, fx, fy)."""
    qx = min(max(qx, x[0]), x[x.shape[0] - 1])
    qy = min(max(qy, y[0]), y[y.shape[0] - 1])
    ok, fx, fy = _sample(w, m, x, y, qx, qy)
    return ok and not math.isnan(fx), qx, qy, fx, fy


@nb.njit(cache=True)
def _descend(w, m, x, y, px, py, min_force, step0, step_min, max_steps, max_travel):
    # Map m of w (n, nx, ny, 2).  Fixed arc-length steps along the force; the step is halved
    # whenever the object stops making progress (it circles a minimum within one step, or is
    # pressed into a wall), until it is below step_min.
    px = min(max(px, x[0]), x[x.shape[0] - 1])
    py = min(max(py, y[0]), y[y.shape[0] - 1])
    ok, gx, gy = _sample(w, m, x, y, px, py)
    if math.isnan(gx) or not ok:
        return px, py, 0, UNDEFINED
    step = min(step0, max_travel)
    travel = 0.0
    ax, ay = px, py
    ux, uy = 0.0, 0.0
    for it in range(max_steps):
        gm = math.hypot(gx, gy)
        if gm < min_force:
            return px, py, it, REST
        ux = gx / gm
        uy = gy / gm
        ok, qx, qy, fx, fy = _try(w, m, x, y, px + step * ux, py + step * uy)
        if not ok:
            # Blocked by a wall: slide along the grid axes, the larger component first (the palm
            # and the grid edges are axis-aligned).
            if abs(ux) >= abs(uy):
                ok, qx, qy, fx, fy = _try(w, m, x, y, px + step * ux, py)
                if not ok:
                    ok, qx, qy, fx, fy = _try(w, m, x, y, px, py + step * uy)
            else:
                ok, qx, qy, fx, fy = _try(w, m, x, y, px, py + step * uy)
                if not ok:
                    ok, qx, qy, fx, fy = _try(w, m, x, y, px + step * ux, py)
        moved = math.hypot(qx - px, qy - py) if ok else 0.0
        if moved > 0.01 * step:
            travel += moved
            px, py = qx, qy
            gx, gy = fx, fy
            if travel >= max_travel - step_min:
                # (Within the rest resolution of the limit: the last steps shrink to what is left,
                # and below it the remainder can stop adding up in floating point.)
                return px, py, it + 1, TRAVEL
        if moved <= 0.01 * step or (it + 1) % 16 == 0:
            # Progress check: over the last stretch (or this blocked step) the object moved less
            # than a few steps: it rests within about one step of here; refine.
            if moved <= 0.01 * step or math.hypot(px - ax, py - ay) < 4.0 * step:
                step *= 0.5
                if step < step_min:
                    at_edge = (px <= x[0] + step_min or px >= x[x.shape[0] - 1] - step_min
                               or py >= y[y.shape[0] - 1] - step_min)
                    if at_edge and _pushes_out(x, y, px, py, ux, uy, step_min):
                        return px, py, it + 1, BOUNDARY
                    return px, py, it + 1, REST
            ax, ay = px, py
        step = min(step, max_travel - travel)
    return px, py, max_steps, MAX_STEPS


@nb.njit(cache=True)
def _pushes_out(x, y, px, py, ux, uy, tol):
    """The force points out of the grid through the edge the object is on (it would leave)."""
    if px <= x[0] + tol and ux < -0.5:
        return True
    if px >= x[x.shape[0] - 1] - tol and ux > 0.5:
        return True
    if py >= y[y.shape[0] - 1] - tol and uy > 0.5:
        return True
    return False


def descent_steps(x, y, step: float | None = None, tol: float | None = None) -> tuple[float, float]:
    """(step, tol) of a descent: by default 1/10 and 1/1000 of the smallest grid spacing."""
    h = float(min(np.min(np.diff(x)), np.min(np.diff(y))))
    return (0.1 * h if step is None else float(step)), (1e-3 * h if tol is None else float(tol))


def descend(w: np.ndarray, x: np.ndarray, y: np.ndarray, p, min_force: float, *, step: float | None = None,
            tol: float | None = None, max_steps: int = 100000, max_travel: float = math.inf):
    """Follow one map downhill from ``p`` until the object rests.

    The object moves along the interpolated generalised force ``w = -grad U`` (steepest descent of
    the energy; quasi-static, so only the path matters, not the speed) in fixed arc-length steps.
    It rests where the force falls below ``min_force`` (the graph's threshold,
    :mod:`cagekit.planning.graph`), or at a minimum: when it stops making progress (it circles a
    point within a step), the step is halved, down to ``tol``.  Undefined poses (the object would
    overlap the palm or an open finger) are walls: pressed against one the object slides along the
    grid axes, and rests when it cannot.  Following the force field rather than re-evaluating the
    interpolated energy keeps the plant consistent with the graph and the planner, which use the
    same forces.  The computation is deterministic: the same map from the same start gives the same
    rest position, bit for bit, here, in :func:`descend_many` and in the planner's predictions.

    Parameters
    ----------
    w : (nx, ny, 2) float
        The map's forces (NaN where undefined).
    x, y : (nx,), (ny,) float
        Grid axes.
    p : (2,) float
        Start position.
    min_force : float
    step, tol : float, optional
        Step length and the resolution of the rest position; default 1/10 and 1/1000 of the
        smallest grid spacing (:func:`descent_steps`).
    max_travel : float
        Stop after this path length (default: no limit, the object moves until it rests).

    Returns
    -------
    position : (2,) float
    n_steps : int
    status : int
        :data:`REST`; :data:`BOUNDARY` (pushed out through the outer edge of the grid: the object
        would leave the mapped workspace); :data:`TRAVEL` (``max_travel`` reached);
        :data:`UNDEFINED` (started where the map is undefined); or :data:`MAX_STEPS`.
    """
    step, tol = descent_steps(x, y, step, tol)
    w = np.ascontiguousarray(w, dtype=float)
    px, py, n, status = _descend(w.reshape((1,) + w.shape), 0, np.asarray(x, float), np.asarray(y, float),
                                 float(p[0]), float(p[1]), float(min_force), step, tol, int(max_steps),
                                 float(max_travel))
    return np.array([px, py]), int(n), int(status)


@nb.njit(cache=True, parallel=True)
def _descend_many(w, x, y, px, py, maps, min_force, step0, step_min, max_steps, max_travel, out, n_steps, status):
    for k in nb.prange(px.shape[0]):
        qx, qy, n, s = _descend(w, maps[k], x, y, px[k], py[k], min_force, step0, step_min, max_steps, max_travel)
        out[k, 0] = qx
        out[k, 1] = qy
        n_steps[k] = n
        status[k] = s


def descend_many(w: np.ndarray, x: np.ndarray, y: np.ndarray, starts, maps, min_force: float, *,
                 step: float | None = None, tol: float | None = None, max_steps: int = 100000,
                 max_travel: float = math.inf):
    """:func:`descend` for many (start, map) pairs at once, in parallel (Numba ``prange``).

    Parameters
    ----------
    w : (n_maps, nx, ny, 2) float
        Forces of every map (NaN where undefined).
    starts : (K, 2) float
        Start positions.
    maps : (K,) int
        The map each start descends (a single int: the same map for all).
    min_force, step, tol, max_steps, max_travel
        As :func:`descend`, with the same defaults: each result equals :func:`descend`'s exactly.

    Returns
    -------
    positions : (K, 2) float
    n_steps : (K,) int
    status : (K,) int
    """
    step, tol = descent_steps(x, y, step, tol)
    w = np.ascontiguousarray(w, dtype=float)
    starts = np.asarray(starts, dtype=float).reshape(-1, 2)
    maps = np.ascontiguousarray(np.broadcast_to(np.asarray(maps, dtype=np.int64), (len(starts),)))
    if len(maps) and (maps.min() < 0 or maps.max() >= len(w)):
        raise IndexError(f"map index out of range 0..{len(w) - 1}")
    out = np.empty((len(starts), 2))
    n_steps = np.empty(len(starts), dtype=np.int64)
    status = np.empty(len(starts), dtype=np.int64)
    _descend_many(w, np.asarray(x, float), np.asarray(y, float), np.ascontiguousarray(starts[:, 0]),
                  np.ascontiguousarray(starts[:, 1]), maps, float(min_force), step, tol, int(max_steps),
                  float(max_travel), out, n_steps, status)
    return out, n_steps, status
