"""Generalised forces -grad U from energies by finite differences (docs: The model, The energy forward model).

Planar fields differentiate over their pose grid (:func:`gradient`), spatial fields over the stencil
around each workspace pose (:func:`gradient6`); both take central differences where both neighbours are
defined, one-sided ones where one is, and NaN where neither is (:func:`one_sided`).
"""

from __future__ import annotations

import math

import numpy as np

from cagekit.geometry.shapes import Shape

__all__ = ["gradient", "gradient6", "one_sided"]


def one_sided(central, fwd, bwd, up_ok, dn_ok) -> np.ndarray:
    """The central difference where both neighbours are defined, else the defined side's, else NaN."""
    return np.where(up_ok & dn_ok, central, np.where(up_ok, fwd, np.where(dn_ok, bwd, np.nan)))


def gradient(energy: np.ndarray, grid, shape: Shape, defined: np.ndarray) -> np.ndarray:
    """Generalised forces -grad U on the planar pose grid (a :class:`~cagekit.energy.grids.PoseGrid`).

    Central differences where both neighbours are defined, one-sided where one is, NaN where
    neither is (or the pose itself is undefined).  beta is periodic over the symmetry period and
    scaled by rho.  energy (S, nx, ny, nb) -> (S, nx, ny, nb, 3).
    """
    out = np.zeros(energy.shape + (3,))
    coords = [grid.x, grid.y, shape.radius * grid.beta]
    for ax in range(3):
        n = energy.shape[ax + 1]
        if n < 2:
            continue
        periodic = ax == 2 and math.isfinite(shape.period)
        c = coords[ax]
        if periodic:
            h = shape.radius * (shape.period / n)
            up = np.roll(energy, -1, axis=ax + 1)
            dn = np.roll(energy, 1, axis=ax + 1)
            dup = np.roll(defined, -1, axis=ax)
            ddn = np.roll(defined, 1, axis=ax)
            hu = hd = h
        else:
            h_all = np.diff(c)
            pad = [(0, 0)] * 4
            pad_u = list(pad)
            pad_u[ax + 1] = (0, 1)
            pad_d = list(pad)
            pad_d[ax + 1] = (1, 0)
            up = np.pad(np.take(energy, np.arange(1, n), axis=ax + 1), pad_u, constant_values=np.nan)
            dn = np.pad(np.take(energy, np.arange(0, n - 1), axis=ax + 1), pad_d, constant_values=np.nan)
            dpu = [(0, 0)] * 3
            dpu[ax] = (0, 1)
            dpd = [(0, 0)] * 3
            dpd[ax] = (1, 0)
            dup = np.pad(np.take(defined, np.arange(1, n), axis=ax), dpu, constant_values=False)
            ddn = np.pad(np.take(defined, np.arange(0, n - 1), axis=ax), dpd, constant_values=False)
            shp = [1, 1, 1]
            shp[ax] = n
            hu = np.append(h_all, np.nan).reshape(shp)
            hd = np.insert(h_all, 0, np.nan).reshape(shp)
        with np.errstate(invalid="ignore"):
            central = (up - dn) / (hu + hd)
            fwd = (up - energy) / hu
            bwd = (energy - dn) / hd
        d = one_sided(central, fwd, bwd, dup, ddn)
        out[..., ax] = -d
    out[:, ~defined] = np.nan
    return out


def gradient6(energy: np.ndarray, defined: np.ndarray, h: float) -> np.ndarray:
    """-grad U from stencil energies (S, P, 13) -> (S, P, 6).

    The stencil is :func:`cagekit.spatial.field.stencil_poses`'s, step h (rotations h / rho).
    """
    S, P, _ = energy.shape
    out = np.full((S, P, 6), np.nan)
    e0 = energy[:, :, 0]
    for k in range(6):
        up, dn = 1 + 2 * k, 2 + 2 * k
        du, dd = defined[:, up], defined[:, dn]
        with np.errstate(invalid="ignore"):
            central = -(energy[:, :, up] - energy[:, :, dn]) / (2 * h)
            fwd = -(energy[:, :, up] - e0) / h
            bwd = -(e0 - energy[:, :, dn]) / h
        out[:, :, k] = one_sided(central, fwd, bwd, du, dd)
    out[:, ~defined[:, 0]] = np.nan
    return out
