"""What a field figure shows: where the object is held and where it settles for one hand input,
and which input is nearest to a set point.  Pure NumPy / SciPy (no matplotlib).

Held means caged by energy (:func:`held_mask`): the object cannot leave the hand without climbing an
energy barrier.  The object settles (:func:`settle`) at the minimum-energy held pose; the zero energy
found outside the hand, where no finger touches the object, is not a grasp.  Grids and energies are
an :class:`~cagekit.energy.field.EnergyField`'s: arrays (nx, ny, nb) over x, y and beta.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["TIE_TOL", "Settled", "escape_level", "held_mask", "settle", "settle_pose", "input_index_for",
           "input_label"]

#: Energies within this fraction of U_max of the minimum count as tied minima.
TIE_TOL = 1e-6


@dataclass(frozen=True)
class Settled:
    """Where the object settles for one hand input (see :func:`settle`)."""

    index: tuple[int, int, int] | None
    pose: tuple[float, float, float] | None
    energy: float | None
    held: bool


def escape_level(field, input_index: int) -> np.ndarray:
    """(nx, ny, nb) float: the lowest energy barrier between each valid pose and the outside.

    The object moves toward low energy.  It leaves the hand from an *exit*: a valid pose on the
    outer edge of the grid (its x ends or its far y end; the palm side is a wall) or next to a pose
    out of the fingers' reach (defined but not valid: no finger can touch the object there).  The
    escape level L(q) is the minimum, over grid paths from q to an exit through valid poses
    (neighbours in x, y and, periodically, beta), of the largest energy along the path.  Poses
    that overlap the palm or the open fingers are walls.  NaN at invalid poses; inf where no path
    exits.
    """
    E = field.energy(input_index)[0]
    valid = field.valid
    U = np.where(valid, np.nan_to_num(E, nan=np.inf), np.inf)
    outside = field.defined & ~valid
    near_out = np.zeros_like(valid)
    near_out[1:] |= outside[:-1]
    near_out[:-1] |= outside[1:]
    near_out[:, 1:] |= outside[:, :-1]
    near_out[:, :-1] |= outside[:, 1:]
    exit_ = valid & near_out
    exit_[0] |= valid[0]
    exit_[-1] |= valid[-1]
    exit_[:, -1] |= valid[:, -1]
    periodic = field.grid.beta.size > 1 and math.isfinite(field.shape.period)
    L = np.where(exit_, U, np.inf)
    for _ in range(4 * U.size):
        m = L.copy()
        m[1:] = np.minimum(m[1:], L[:-1])
        m[:-1] = np.minimum(m[:-1], L[1:])
        m[:, 1:] = np.minimum(m[:, 1:], L[:, :-1])
        m[:, :-1] = np.minimum(m[:, :-1], L[:, 1:])
        if U.shape[2] > 1:
            if periodic:
                m = np.minimum(m, np.minimum(np.roll(L, 1, axis=2), np.roll(L, -1, axis=2)))
            else:
                m[:, :, 1:] = np.minimum(m[:, :, 1:], L[:, :, :-1])
                m[:, :, :-1] = np.minimum(m[:, :, :-1], L[:, :, 1:])
        new = np.where(valid, np.maximum(U, m), np.inf)
        if np.array_equal(new, L):
            break
        L = new
    return np.where(valid, L, np.nan)


def held_mask(field, input_index: int, tol: float | None = None) -> np.ndarray:
    """(nx, ny, nb) bool: valid poses where the hand holds the object for this input.

    Held means caged by energy: the object cannot reach the outside without climbing an energy
    barrier, U*(q) < escape level (:func:`escape_level`) - ``tol`` (default ``TIE_TOL * U_max``).
    A region of U* = 0 enclosed by the fingers is held (a loose cage); a slope that leads down to
    the outside is not.
    """
    tol = TIE_TOL * max(field.hand.u_max, 1e-12) if tol is None else tol
    E = field.energy(input_index)[0]
    L = escape_level(field, input_index)
    with np.errstate(invalid="ignore"):
        return field.valid & (np.nan_to_num(E, nan=np.inf) < L - tol)


def settle(field, input_index: int, beta_index: int | None = None) -> Settled:
    """Where the object settles for hand input ``input_index``: the held pose of minimum energy.

    The object moves toward low energy, so the minimum of the field is where it settles -- but the
    global minimum is usually U* = 0 outside the hand, where no finger touches the object.  The
    minimum is therefore taken over the poses where the hand holds the object (:func:`held_mask`;
    ``held`` True): the bottom of the deepest cage.  When the hand holds the object nowhere (an
    open hand), it is taken over all valid poses (``held`` False).  With ``beta_index`` the search
    is restricted to that orientation.  Ties (within ``TIE_TOL * U_max``) go to the largest
    connected tied region and, in it, to the pose nearest the region's centroid in (x, y, rho beta).
    ``index`` is None when the field has no valid pose.
    """
    from scipy import ndimage

    E = field.energy(input_index)[0]
    valid = field.valid.copy()
    if beta_index is not None:
        keep = np.zeros_like(valid)
        keep[:, :, beta_index] = True
        valid &= keep
    if not valid.any():
        return Settled(None, None, None, False)
    held = valid & held_mask(field, input_index)
    is_held = bool(held.any())
    cand = held if is_held else valid
    e = np.where(cand, np.nan_to_num(E, nan=np.inf), np.inf)
    emin = float(e.min())
    tied_mask = e <= emin + TIE_TOL * max(field.hand.u_max, 1e-12)
    labels, n = ndimage.label(tied_mask, structure=ndimage.generate_binary_structure(3, 1))
    if n > 1:
        sizes = ndimage.sum_labels(tied_mask, labels, index=np.arange(1, n + 1))
        tied_mask = labels == 1 + int(np.argmax(sizes))
    tied = np.argwhere(tied_mask)
    g = field.grid
    coords = np.stack([g.x[tied[:, 0]], g.y[tied[:, 1]], field.shape.radius * g.beta[tied[:, 2]]], axis=1)
    d = np.linalg.norm(coords - coords.mean(axis=0), axis=1)
    ix, iy, ib = (int(v) for v in tied[int(np.argmin(d))])
    pose = (float(g.x[ix]), float(g.y[iy]), float(g.beta[ib]))
    return Settled((ix, iy, ib), pose, float(E[ix, iy, ib]), is_held)


def settle_pose(field, input_index: int, beta_index: int | None = None) -> tuple[int, int, int] | None:
    """Grid index (ix, iy, ib) of :func:`settle` (None when the field has no valid pose)."""
    return settle(field, input_index, beta_index).index


def input_index_for(field, setpoint) -> tuple[int, float]:
    """The hand input of ``field`` nearest to ``setpoint`` (max-norm) and that distance."""
    sp = np.asarray(setpoint, dtype=float).reshape(-1)
    d = np.max(np.abs(field.inputs - sp), axis=1)
    i = int(np.argmin(d))
    return i, float(d[i])


def input_label(field, input_index: int, digits: int = 2) -> str:
    """``(t11, t12 | t21, t22)``: the set points of one hand input, finger by finger."""
    parts = field.hand.split(field.inputs[input_index])
    return "(" + " | ".join(", ".join(f"{v:.{digits}f}" for v in p) for p in parts) + ")"

