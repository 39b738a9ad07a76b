"""One finger's set points at one pose of the adaptive refinement (:mod:`cagekit.metrics.adaptive`): a dyadic lattice.

The refinement starts from the uniform ``per_joint`` set points of each actuator (spacing
h0 = (hi - lo) / (per_joint - 1)) and adds, around a set point that decides a radius, its neighbours at
half the spacing it was last refined at: level L has spacing h0 / 2**L.  Every set point is a point of the
level-:data:`LMAX` lattice, held as integer coordinates ``m`` (theta = lo + m * h0 / 2**LMAX), so that
set points reached along different paths are recognised as one (no float comparison) and the uniform
set points are exactly those of :func:`cagekit.energy.grids.finger_setpoint_grid`.

A :class:`FingerSet` keeps, per set point, its value, its refinement level, and what the radii need at
the pose: the generalised force w (d,) and the displaced joint points (n + 1, 2).  Sets only grow.
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["LMAX", "FingerSet", "neighbour_offsets"]

#: Finest lattice level (spacing h0 / 2**LMAX); far below any level the refinement reaches.
LMAX = 40


def neighbour_offsets(n: int) -> np.ndarray:
    """The 3**n - 1 offsets {-1, 0, 1}**n without the zero offset, (3**n - 1, n) int64."""
    return np.array([o for o in itertools.product((-1, 0, 1), repeat=n) if any(o)], dtype=np.int64)


class FingerSet:
    """The set points of one finger at one pose, with their forces and displaced joint points.

    Parameters
    ----------
    lo, hi : (n,) float
        The actuator ranges (``Finger.input_lo``, ``input_hi``).
    per_joint : int
        Uniform set points per actuator at level 0 (>= 2).
    theta0 : (S0, n) float
        The uniform set points, in :func:`~cagekit.energy.grids.finger_setpoint_grid` order (row i of the
        field's ``finger_setpoints``).
    forces0 : (S0, d) float
        Their generalised forces at the pose (NaN already replaced by 0).
    points0 : (S0, n + 1, 2) float
        Their displaced joint points at the pose.
    """

    def __init__(self, lo, hi, per_joint: int, theta0, forces0, points0):
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.n = len(self.lo)
        self.top = np.int64(per_joint - 1) << LMAX  # integer coordinate of hi
        self.fine = ((self.hi - self.lo) / (per_joint - 1)) / float(2**LMAX)  # lattice spacing per actuator
        self.offsets = neighbour_offsets(self.n)
        axes = [np.arange(per_joint, dtype=np.int64) << LMAX for _ in range(self.n)]
        m0 = np.array(list(itertools.product(*axes)), dtype=np.int64).reshape(-1, self.n)
        if len(m0) != len(theta0):
            raise ValueError(f"{len(theta0)} uniform set points given, {len(m0)} expected")
        self.m = m0
        self.key = {tuple(r): i for i, r in enumerate(m0.tolist())}
        self.theta = np.asarray(theta0, dtype=float).reshape(-1, self.n).copy()
        self.level = np.zeros(len(m0), dtype=np.int64)
        self.forces = np.ascontiguousarray(forces0, dtype=float)
        self.points = np.ascontiguousarray(points0, dtype=float)
        self.exact = np.zeros(len(m0), dtype=bool)  # forces polished or from the reference (verified)

    def __len__(self) -> int:
        return len(self.m)

    def value(self, m: np.ndarray) -> np.ndarray:
        """Set points (k, n) of lattice coordinates ``m`` (k, n); the ends of a range exactly lo and hi."""
        th = self.lo + m.astype(float) * self.fine
        th = np.where(m >= self.top, self.hi, th)
        return np.clip(th, self.lo, self.hi)

    def neighbours(self, i: int, level: int) -> np.ndarray:
        """Lattice coordinates (k, n) of set point ``i`` and its neighbours at ``level`` (clipped to the range)."""
        step = np.int64(1) << (LMAX - level)
        nb = np.clip(self.m[i] + self.offsets * step, 0, self.top)
        return np.vstack([self.m[i:i + 1], nb])

    def missing(self, ms: np.ndarray) -> np.ndarray:
        """The distinct rows of ``ms`` (k, n) that are not set points yet."""
        if len(ms) == 0:
            return ms.reshape(0, self.n)
        u = np.unique(ms, axis=0)
        keep = [tuple(r) not in self.key for r in u.tolist()]
        return u[np.asarray(keep, dtype=bool)]

    def add(self, ms: np.ndarray, levels: np.ndarray, forces: np.ndarray, points: np.ndarray) -> None:
        """Append new set points (lattice coordinates ``ms``, distinct and new) with their data."""
        if len(ms) == 0:
            return
        base = len(self.m)
        for j, r in enumerate(ms.tolist()):
            self.key[tuple(r)] = base + j
        self.m = np.vstack([self.m, ms])
        self.theta = np.vstack([self.theta, self.value(ms)])
        self.level = np.concatenate([self.level, np.asarray(levels, dtype=np.int64)])
        self.forces = np.ascontiguousarray(np.vstack([self.forces, forces]))
        self.points = np.ascontiguousarray(np.concatenate([self.points, points], axis=0))
        self.exact = np.concatenate([self.exact, np.zeros(len(ms), dtype=bool)])

    def replace(self, idx: np.ndarray, forces: np.ndarray, points: np.ndarray) -> None:
        """Set the forces and points of set points ``idx`` to verified values (marked :attr:`exact`)."""
        idx = np.asarray(idx, dtype=np.int64)
        self.forces[idx] = forces
        self.points[idx] = points
        self.exact[idx] = True

    def explore(self, sampler, m: int, level: int) -> dict:
        """``m`` new lattice points spread over the whole range: the next ``m`` points of ``sampler`` (a scipy
        ``qmc`` engine over [0, 1)**n) snapped to the lattice at ``level``, those not yet set points, each mapped to
        refinement level 1 (a dict, lattice coordinates -> level)."""
        u = sampler.random(m)
        unit = np.int64(1) << (LMAX - level)
        ms = np.round(u * (self.top // unit)).astype(np.int64) * unit
        return {tuple(r): 1 for r in ms.tolist() if tuple(r) not in self.key}

    def index(self, ms: np.ndarray) -> np.ndarray:
        """Row numbers of the (existing) set points ``ms`` (k, n)."""
        return np.array([self.key[tuple(r)] for r in ms.tolist()], dtype=np.int64)
