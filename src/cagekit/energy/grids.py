"""Pose grids and set-point grids of planar energy fields (docs: The model, The energy forward model).

A pose grid is the Cartesian product of object positions x, y and orientations beta in the hand frame;
a set-point grid the Cartesian product of evenly spaced actuator inputs of a finger.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from cagekit.constants import NBETA_MESSAGE
from cagekit.errors import UserError
from cagekit.geometry.shapes import Shape
from cagekit.kinematics.model import Hand

__all__ = ["PoseGrid", "check_nbeta", "finger_setpoint_grid", "setpoint_grid"]


def check_nbeta(shape: Shape, nbeta: int, source: str = "nbeta") -> None:
    """Refuse exactly 2 orientations of a rotational (non-circular) object (a :class:`UserError`).

    beta is periodic, so with 2 orientations both neighbours of each one are the other: the central
    difference in beta is exactly 0 and every 3-D force set is flat (H = 0).
    """
    if shape.rotational and math.isfinite(shape.period) and int(nbeta) == 2:
        raise UserError(NBETA_MESSAGE, source=source)


def _array_summary(a) -> str:
    a = np.asarray(a)
    if a.size == 0:
        return "[]"
    return f"[{float(a.min()):.4g}..{float(a.max()):.4g}]"


@dataclass(frozen=True, eq=False)
class PoseGrid:
    """A Cartesian grid of object poses: x (nx,), y (ny,), beta (nb,), hand frame."""

    x: np.ndarray
    y: np.ndarray
    beta: np.ndarray

    def __repr__(self) -> str:
        return (f"PoseGrid(shape={self.shape}, x={_array_summary(self.x)}, y={_array_summary(self.y)}, "
                f"beta={_array_summary(self.beta)})")

    @staticmethod
    def default(hand: Hand, shape: Shape, nx: int = 25, ny: int = 12, nbeta: int = 6) -> "PoseGrid":
        """The grid in front of the hand, 25 x 12 positions by default (the design study's is 24 x 12, see
        the docs' page Planar design study).

        x spans +-(largest |base x| + half a finger length), y spans (0, one finger length]; beta takes
        ``nbeta`` orientations over one symmetry period (one orientation for circles).

        The default ``nx`` is odd so that x = 0, the mirror axis of a symmetric hand, is a column: with
        the 24 columns of the dissertation's grid the nearest are at x = +-0.03 (t42f), and a symmetric
        set point's object settles half a step off the axis.  The scores keep the dissertation's
        24 x 12: :func:`cagekit.metrics.scores.hand_scores`, ``cagekit metric`` and the planar design
        study (:func:`cagekit.design.planar.study_grid`) pass their sizes explicitly.

        Raises
        ------
        UserError
            ``nbeta == 2`` for a rotational object (see :func:`check_nbeta`).
        """
        check_nbeta(shape, nbeta)
        reach = max(sum(j.length for j in f.joints) for f in hand.fingers)
        xw = max(abs(f.base[0]) for f in hand.fingers) + 0.5 * reach
        x = np.linspace(-xw, xw, nx)
        y = np.linspace(reach / ny, reach, ny)
        if shape.rotational and nbeta > 1:
            beta = np.linspace(0.0, shape.period, nbeta, endpoint=False)
        else:
            beta = np.zeros(1)
        return PoseGrid(x, y, beta)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(nx, ny, nb)."""
        return (len(self.x), len(self.y), len(self.beta))

    @property
    def size(self) -> int:
        """Number of poses, nx * ny * nb."""
        return int(np.prod(self.shape))

    @cached_property
    def poses(self) -> np.ndarray:
        """(nx, ny, nb, 3) poses."""
        X, Y, B = np.meshgrid(self.x, self.y, self.beta, indexing="ij")
        return np.stack([X, Y, B], axis=-1)

    @property
    def flat(self) -> np.ndarray:
        """(nx * ny * nb, 3) poses, C order."""
        return self.poses.reshape(-1, 3)

    def to_dict(self) -> dict:
        """The axes as lists (JSON)."""
        return {"x": self.x.tolist(), "y": self.y.tolist(), "beta": self.beta.tolist()}


def finger_setpoint_grid(finger, per_joint: int = 10) -> np.ndarray:
    """Cartesian product of ``per_joint`` evenly spaced set points over each actuator's range; (S, n).

    An actuator is a joint, or the tendon of a coupled finger (inputs in [0, 1]).
    """
    axes = [np.linspace(a, b, per_joint) for a, b in zip(finger.input_lo, finger.input_hi)]
    return np.array(list(itertools.product(*axes)))


def setpoint_grid(hand: Hand, per_joint: int = 10) -> list[np.ndarray]:
    """Per-finger set-point grids (see :func:`finger_setpoint_grid`)."""
    return [finger_setpoint_grid(f, per_joint) for f in hand.fingers]
