"""Reference solver: the minimum-energy program of the documentation (The model, The energy forward model) solved directly.

For one finger, one set point theta and one object pose q::

    U* = min_alpha  sum_i w_i (theta_i - alpha_i),   w_i = tau_i K_i
    s.t. lo <= alpha <= theta, no link overlaps the object, alpha in the open component.

It is faithful to the dissertation (a general-purpose constrained optimiser, scipy's SLSQP, with
one non-penetration constraint per link) and made global: a coarse pass finds the component of the
open configuration among the free grid configurations inside the box [lo, theta] (uniform axes with
the set point inserted; graph components by ``scipy.sparse.csgraph``; see :func:`open_component`),
the best few configurations of that component seed SLSQP, and every optimum is checked to be
collision-free and joined to its seed by a collision-free straight path (so it is still in the
open component).  Unlike the fast engine it allows any path within the box, not only closing
moves.  Slow by design; the fast engine is tested against it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.cspace import chain_levers, config_gap, link_gaps, path_gap_ok
from cagekit.energy.refprogram import (FingerSolution, GapProblem, coarse_axes_through, coarse_sizes,  # noqa: F401
                                       grid_component, solve_box_program, spread_seeds)
from cagekit.geometry.distance import shape_min_y
from cagekit.geometry.shapes import Shape
from cagekit.kinematics.model import Finger, Hand

__all__ = ["FingerSolution", "HandSolution", "solve_finger", "solve_hand", "pose_overlaps_palm"]

@dataclass(frozen=True)
class HandSolution:
    """Result of :func:`solve_hand` for one pose and hand set point.

    Attributes
    ----------
    valid : bool
        Every open finger is clear of the object and the object does not overlap the palm.
    energy : float
        Hand energy U* (sum of the finger energies, the units of :attr:`Hand.u_max`); NaN when not valid.
    fingers : tuple of FingerSolution
        The per-finger solutions, in the hand's finger order.
    """

    valid: bool
    energy: float
    fingers: tuple[FingerSolution, ...]


def pose_overlaps_palm(shape: Shape, pose, tol: float = TOL_CONTACT) -> bool:
    """True when the object reaches below the palm plane y = 0 (the palm and hand body)."""
    return bool(shape_min_y(shape, np.asarray(pose, dtype=float)) < -tol)


class _Problem(GapProblem):
    def __init__(self, finger: Finger, shape: Shape, pose):
        self.k = finger.kernel_arrays()
        self.s = shape.kernel_arrays
        self.px, self.py = float(pose[0]), float(pose[1])
        self.c, self.sn = math.cos(pose[2]), math.sin(pose[2])
        self.n = finger.n_joints
        self._buf = np.empty(self.n)

    def gap(self, a) -> float:
        return config_gap(np.asarray(a, dtype=float), *self.k, *self.s, self.px, self.py, self.c, self.sn)

    def gaps(self, a) -> np.ndarray:
        link_gaps(np.asarray(a, dtype=float), *self.k, *self.s, self.px, self.py, self.c, self.sn, self._buf)
        return self._buf.copy()

    def path_free(self, a, b, n: int = 64) -> bool:
        """:meth:`GapProblem.path_free` (the same points and test), compiled."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        return bool(path_gap_ok(a, b, _path_steps(n), TOL_CONTACT, *self.k, *self.s, self.px, self.py, self.c,
                                self.sn))


_STEPS: dict = {}


def _path_steps(n: int) -> np.ndarray:
    if n not in _STEPS:
        _STEPS[n] = np.linspace(0.0, 1.0, n)
    return _STEPS[n]


def coarse_axes(finger: Finger, theta: np.ndarray) -> list[np.ndarray]:
    """Coarse joint axes with the set point inserted on each, so the box [lo, theta] is a sub-grid.

    Without the insertion, when theta lies within one coarse step beyond an obstacle edge the
    admissible configurations between the edge and theta exist on no uniform cell <= theta.
    """
    return coarse_axes_through(finger.lo, finger.hi, theta, coarse_sizes(finger))


def open_component(finger: Finger, shape: Shape, pose, axes, mesh, below) -> np.ndarray:
    """Grid configurations in the open configuration's component of the free set within the box.

    The box is [lo, theta] (``below``): a joint is never driven past its set point, so the finger
    cannot reach around the object through configurations beyond theta.  Two neighbouring free
    cells are joined only when the straight motion between them is collision-free: every link
    point moves at most ``m`` (grid spacing times the joint's lever), so gap_a + gap_b >= m proves
    it; otherwise the motion is checked at 16 sub-steps.  This stops the component leaking past an object's corner between two cells that are
    both free while the motion between them is not.  Graph components by scipy.sparse.csgraph.
    """
    from cagekit.geometry.distance import segment_gap
    from cagekit.kinematics.fk import finger_segments

    segs = finger_segments(finger, mesh)
    gap = segment_gap(shape, np.asarray(pose, dtype=float), segs).min(axis=-1)
    ok = (gap >= -TOL_CONTACT) & below

    def refine(a, b, both, link):
        # Near contact the gaps prove nothing: check the straight move at 16 sub-steps.
        unsure = both & ~link
        if unsure.any():
            qa, qb = mesh[a][unsure], mesh[b][unsure]
            t = np.linspace(0.0, 1.0, 18)[1:-1]
            q = qa[:, None, :] + t[None, :, None] * (qb - qa)[:, None, :]
            g = segment_gap(shape, np.asarray(pose, dtype=float), finger_segments(finger, q)).min(axis=-1)
            link[unsure] = np.all(g >= -TOL_CONTACT, axis=1)

    return grid_component(ok, gap, axes, chain_levers(finger), refine)


def solve_finger(finger: Finger, shape: Shape, pose, setpoint, *, starts: int = 6) -> FingerSolution:
    """Minimum-energy displaced configuration of one finger (see module docstring).

    Parameters
    ----------
    pose : (3,) float
        Object pose (x, y, beta).
    setpoint : (n_joints,) float
        Commanded set points theta, inside the joint ranges.
    starts : int
        Number of SLSQP starts drawn from the best coarse configurations.
    """
    if finger.coupling is not None:  # tendon-driven (under-actuated) finger: its own program
        from cagekit.energy.tendon_reference import solve_finger as solve_coupled_finger

        return solve_coupled_finger(finger, shape, pose, setpoint, starts=starts)
    return solve_box_program(finger, shape, pose, setpoint, starts=starts, problem=_Problem,
                             coarse_axes=coarse_axes, open_component=open_component, result=FingerSolution)


def solve_hand(hand: Hand, shape: Shape, pose, setpoints) -> HandSolution:
    """Sum of the finger solutions; invalid when the object overlaps the palm or an open finger.

    Examples
    --------
    A circle held between the two fingers of the T42-like hand, pushed open from set points
    (2.0, 1.5) on each finger (rad):

    >>> from cagekit import circle, load_hand
    >>> sol = solve_hand(load_hand("builtin:t42f"), circle(0.15), (0.0, 0.45, 0.0), [2.0, 1.5, 2.0, 1.5])
    >>> sol.valid, round(sol.energy, 4)
    (True, 0.4588)
    """
    parts = tuple(solve_finger(f, shape, pose, sp) for f, sp in zip(hand.fingers, hand.split(setpoints)))
    valid = all(p.valid for p in parts) and not pose_overlaps_palm(shape, pose)
    energy = float(sum(p.energy for p in parts)) if valid else math.nan
    return HandSolution(valid, energy, parts)
