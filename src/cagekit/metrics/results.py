"""Result types of the design scores (:mod:`cagekit.metrics.scores`) and their normalisation rule."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cagekit.errors import UserError

__all__ = ["NORMALISATIONS", "check_normalisation", "normalised_sum", "ObjectSummary", "ObjectScore", "MetricResult"]

#: Score normalisations: divide by the workspace size (default) or by the design's own valid poses.
NORMALISATIONS = ("workspace", "per_valid_pose")

def check_normalisation(normalisation: str) -> str:
    """``normalisation`` if it is one of :data:`NORMALISATIONS`, else a :class:`UserError`."""
    if normalisation not in NORMALISATIONS:
        raise UserError(f"unknown normalisation {normalisation!r}; allowed: {', '.join(NORMALISATIONS)}",
                        source="normalisation")
    return normalisation


def normalised_sum(total: float, n: int) -> float:
    """``total / n``, a sum over poses divided by their count, and 0 when there are none (``n == 0``)."""
    return total / n if n else 0.0


@dataclass(frozen=True, eq=False)
class ObjectSummary:
    """What every per-object result starts with: ``object``, the object's spec string, and ``Q``, the
    number of poses its sums over poses are divided by (:func:`normalised_sum`)."""

    object: str
    Q: int


@dataclass(frozen=True, eq=False)
class ObjectScore(ObjectSummary):
    """Scores of one object over its pose grid.

    ``object`` and ``Q`` as in :class:`ObjectSummary`; ``Q`` is the count of ``normalisation``: the
    workspace size (grid poses free of the palm) or, ``per_valid_pose``, the number of valid poses.

    Attributes
    ----------
    H_O : float
        sum_q r_cage(q) / (U_max * Q).
    mean_radius, mean_cage_radius : float
        sum_q r(q) / Q and sum_q r_cage(q) / Q (0 at unreachable poses).
    radius, cage_radius : (nx, ny, nb) float
        r(q) and r_cage(q) on the grid; NaN at invalid poses.
    dims : int
        Dimension of the gradient vectors (2 for circles, 3 otherwise).
    Q_valid, Q_workspace : int
        Valid poses (reached by every finger) and palm-free poses of the grid.
    H_O_per_valid, H_O_workspace : float
        H_O under each normalisation (one of them equals ``H_O``).
    normalisation : str
        ``"workspace"`` or ``"per_valid_pose"``.
    """

    H_O: float
    mean_radius: float
    mean_cage_radius: float
    radius: np.ndarray = field(repr=False)
    cage_radius: np.ndarray = field(repr=False)
    dims: int = 3
    grid: object = field(default=None, repr=False)
    Q_valid: int = 0
    Q_workspace: int = 0
    H_O_per_valid: float = 0.0
    H_O_workspace: float = 0.0
    normalisation: str = "workspace"

    def to_dict(self, spec: str | None = None) -> dict:
        """The JSON item ``{"object", "H_O", "Q", "mean_radius", "mean_cage_radius", "Q_valid", "Q_workspace",
        "H_O_per_valid", "H_O_workspace", "normalisation"}``."""
        return {"object": self.object if spec is None else spec, "H_O": float(self.H_O), "Q": int(self.Q),
                "mean_radius": float(self.mean_radius), "mean_cage_radius": float(self.mean_cage_radius),
                "Q_valid": int(self.Q_valid), "Q_workspace": int(self.Q_workspace),
                "H_O_per_valid": float(self.H_O_per_valid), "H_O_workspace": float(self.H_O_workspace),
                "normalisation": self.normalisation}


@dataclass(frozen=True, eq=False)
class MetricResult:
    """Scores of a hand over a set of objects (see the module docstring)."""

    hand: str
    U_max: float
    H: float
    M_avg: float
    objects: tuple
    per_joint: int | None = None
    containment: bool = False
    normalisation: str = "workspace"

    def to_dict(self, specs=None) -> dict:
        """The ``cagekit metric --json`` contract; ``specs`` replaces the object strings (e.g. as typed)."""
        specs = [None] * len(self.objects) if specs is None else list(specs)
        return {"H": float(self.H), "M_avg": float(self.M_avg), "U_max": float(self.U_max),
                "normalisation": self.normalisation, "containment": bool(self.containment),
                "objects": [o.to_dict(s) for o, s in zip(self.objects, specs)]}
