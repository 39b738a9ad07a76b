"""The object's recorded motion after release, planar (:class:`Release`, from
:meth:`cagekit.sim.engine.HandSim.release`) and spatial (:class:`SpatialRelease`, from
:meth:`cagekit.sim.spatial_engine.SpatialSim.release`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Release", "SpatialRelease"]


class _Motion:
    """What both records share: ``poses`` (m, d) at ``times`` (m,)."""

    poses: np.ndarray

    @property
    def final(self) -> np.ndarray:
        """The last recorded pose (d,)."""
        return self.poses[-1]


@dataclass(frozen=True)
class Release(_Motion):
    """The object's motion after release.

    Attributes
    ----------
    times : (m,) float
        Seconds since release.
    poses : (m, 3) float
        Object poses (x, y, beta; beta unwrapped) at ``times``.
    configs : (m, n_actuators) float
        Finger joint positions at ``times``.
    rested : bool
        The object came to rest before ``max_time``.
    first_direction : (3,) float
        Unit first displacement in (x, y, rho beta) (rho beta = 0 for circles, whose spin is not
        part of the pose); NaN when it never moved ``first_move``.
    contacts : int
        Finger-object contacts at the end.
    penetration : float
        Deepest contact penetration seen at the end (finger lengths, >= 0).
    left : bool
        The object left the workspace (more than two finger reaches from the palm centre).
    """

    times: np.ndarray
    poses: np.ndarray
    configs: np.ndarray
    rested: bool
    first_direction: np.ndarray
    contacts: int
    penetration: float
    left: bool


@dataclass(frozen=True)
class SpatialRelease(_Motion):
    """The object's motion after release: times (m,), poses (m, 6) (position, rotation vector), rested,
    first_direction (6,) unit (NaN: never moved), contacts (finger-object, at the end), left (the object
    left the workspace)."""

    times: np.ndarray
    poses: np.ndarray
    rested: bool
    first_direction: np.ndarray
    contacts: int
    left: bool
