"""The result of one re-planning step (:class:`PlanStep`; :mod:`cagekit.planning.planner`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PlanStep"]


@dataclass(frozen=True, eq=False)
class PlanStep:
    """One re-planning step.

    Attributes
    ----------
    observed, goal : (2,) float
    start_nodes, goal_nodes : (m,) int
        Snapped candidates, nearest first.
    path : (L,) int or None
        Gradient edges: the node path of the first candidate pair with a path.  Settle edges: the
        nodes of the plan's positions, from the observed position's node.  None: no path.
    waypoint : (2,) float or None
        Where the step heads.  Gradient edges: the path's second node, or the goal when the path
        is one node.  Settle edges: where the first input leaves the object (predicted).
    input : int
        The selected input (-1 when there is no path or no input moves the object).
    force : (2,) float
        That input's force at the observed position (NaN when none).
    angle : float
        Angle between ``force`` and the direction to the waypoint (rad).
    kind : {"gradient", "settle"}
        The graph's edge model.
    start_rank : int
        Which start candidate the path starts from (0: the object's own node, the nearest;
        -1: no path).  Settle edges: the candidate whose edge proposed the first input (the plan
        is simulated from the observed position whichever it is).
    inputs : (K,) int
        Settle edges: the plan's inputs (the first is ``input``); gradient edges: ``[input]``.
    predicted : (K, 2) float or None
        Settle edges: where each input of the plan leaves the object (the model, noise off).
    reused : bool
        The previous step's plan was kept (it still reaches the goal from here).
    descents : int
        Simulated inputs (descents) the step made (settle edges).
    """

    observed: np.ndarray
    goal: np.ndarray
    start_nodes: np.ndarray
    goal_nodes: np.ndarray
    path: np.ndarray | None
    waypoint: np.ndarray | None
    input: int
    force: np.ndarray
    angle: float
    kind: str = "gradient"
    start_rank: int = 0
    inputs: np.ndarray | None = None
    predicted: np.ndarray | None = None
    reused: bool = False
    descents: int = 0

    @property
    def desired(self) -> np.ndarray | None:
        """Unit direction from the observed position to the waypoint."""
        if self.waypoint is None:
            return None
        d = self.waypoint - self.observed
        n = float(np.hypot(*d))
        return d / n if n > 0 else d

    @property
    def has_path(self) -> bool:
        """A path from the object's own position: gradient edges, from its own node (start
        candidate 0); settle edges, a plan simulated from the observed position."""
        if self.path is None:
            return False
        return self.kind == "settle" or self.start_rank == 0
