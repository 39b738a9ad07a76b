"""The result type of :func:`cagekit.metrics.adaptive.refined_scores`: refined scores with error estimates."""

from __future__ import annotations

from dataclasses import dataclass, field as dfield

import numpy as np

__all__ = ["AdaptiveScores"]


def _num(v: float):
    """A JSON number, or None for an unknown (infinite) estimate."""
    return float(v) if np.isfinite(v) else None


@dataclass(frozen=True, eq=False)
class AdaptiveScores:
    """Refined scores of one hand and one object (:func:`refined_scores`).

    Attributes
    ----------
    object : str
        The object's spec string.
    Q : int
        The count of ``normalisation`` (workspace size, or the valid poses of round 0).
    H_O, H_O_err : float
        sum_q r_cage(q) / (U_max Q) and its error estimate (1 / length).
    mean_radius, mean_radius_err : float
        sum_q r(q) / Q (the no-caging score of the object, in the field's force units) and its estimate.
    mean_cage_radius, mean_cage_radius_err : float
        sum_q r_cage(q) / Q and its estimate.
    radius, radius_err, cage_radius, cage_radius_err : (nx, ny, nb) float
        The refined radii and their estimates; NaN at poses not valid at round 0.
    uniform : ObjectScore
        :func:`field_scores` of the round-0 field (the uniform ``per_joint`` inputs).
    rounds : (nx, ny, nb) int
        Refinement rounds of each pose (0 where none was run).
    setpoint_counts : (nx, ny, nb, 2) int
        Set points per finger each pose ended with (the round-0 count where not refined).
    setpoints : dict
        (ix, iy, ib) -> (theta_A (S_A, n_A), theta_B (S_B, n_B)), the set points each refined pose used
        (``keep_setpoints=True``; else empty).
    converged : bool
        Every pose met its stopping rule (else some stopped at ``max_rounds``).
    n_unconverged : int
        Poses stopped by ``max_rounds``.
    per_joint : tuple of int
        Round 0's uniform set points per actuator, per finger.
    tol, dims, Q_valid, Q_workspace, normalisation, containment
        The inputs and counts, as in :class:`~cagekit.metrics.results.ObjectScore`.
    engine_evaluations, pairs_evaluated : int
        Engine calls (set point x stencil pose) and cage-strength pairs of the refinement.
    verify : str or None
        The solver that verified the deciding inputs (``"polish"``, ``"reference"``), or None (engine forces).
    verified_evaluations : int
        Of ``engine_evaluations``, those polished or solved by the reference (set point x stencil pose).
    seconds : float
        Wall time, round 0 included.
    """

    object: str
    Q: int
    H_O: float
    H_O_err: float
    mean_radius: float
    mean_radius_err: float
    mean_cage_radius: float
    mean_cage_radius_err: float
    radius: np.ndarray = dfield(repr=False)
    radius_err: np.ndarray = dfield(repr=False)
    cage_radius: np.ndarray = dfield(repr=False)
    cage_radius_err: np.ndarray = dfield(repr=False)
    uniform: object = dfield(repr=False, default=None)
    rounds: np.ndarray = dfield(repr=False, default=None)
    setpoint_counts: np.ndarray = dfield(repr=False, default=None)
    setpoints: dict = dfield(repr=False, default_factory=dict)
    converged: bool = True
    n_unconverged: int = 0
    tol: float = 0.01
    per_joint: tuple = (4, 4)
    dims: int = 2
    Q_valid: int = 0
    Q_workspace: int = 0
    normalisation: str = "workspace"
    containment: bool = False
    engine_evaluations: int = 0
    pairs_evaluated: int = 0
    verify: str | None = None
    verified_evaluations: int = 0
    seconds: float = 0.0

    def to_dict(self, spec: str | None = None) -> dict:
        """The JSON item: ``object``, ``H_O`` and ``H_O_err``, ``mean_radius`` (the no-caging score) and
        ``mean_cage_radius`` with their ``_err``, the counts, the round-0 (uniform) values, the set points per
        finger (median and maximum over the refined poses) and the cost.  An unknown estimate is ``null``."""
        valid = np.isfinite(self.radius)
        cnt = self.setpoint_counts[valid] if self.setpoint_counts is not None else np.zeros((0, 2))
        u = self.uniform
        return {"object": self.object if spec is None else spec, "H_O": float(self.H_O), "H_O_err": _num(self.H_O_err),
                "mean_radius": float(self.mean_radius), "mean_radius_err": _num(self.mean_radius_err),
                "mean_cage_radius": float(self.mean_cage_radius),
                "mean_cage_radius_err": _num(self.mean_cage_radius_err),
                "Q": int(self.Q), "Q_valid": int(self.Q_valid), "Q_workspace": int(self.Q_workspace),
                "normalisation": self.normalisation, "containment": bool(self.containment), "tol": float(self.tol),
                "per_joint": [int(v) for v in self.per_joint], "converged": bool(self.converged),
                "n_unconverged": int(self.n_unconverged),
                "rounds_max": int(self.rounds[valid].max()) if valid.any() else 0,
                "rounds_median": float(np.median(self.rounds[valid])) if valid.any() else 0.0,
                "setpoints_per_finger_median": [float(v) for v in np.median(cnt, axis=0)] if len(cnt) else [],
                "setpoints_per_finger_max": [int(v) for v in np.max(cnt, axis=0)] if len(cnt) else [],
                "uniform": None if u is None else {"H_O": float(u.H_O), "mean_radius": float(u.mean_radius),
                                                   "mean_cage_radius": float(u.mean_cage_radius)},
                "engine_evaluations": int(self.engine_evaluations), "pairs_evaluated": int(self.pairs_evaluated),
                "verify": self.verify, "verified_evaluations": int(self.verified_evaluations),
                "seconds": round(float(self.seconds), 3)}
