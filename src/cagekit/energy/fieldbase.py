"""What planar and spatial energy fields share: per-finger energies and their validity masks.

Both :class:`~cagekit.energy.field.EnergyField` (pose grid (nx, ny, nb)) and
:class:`~cagekit.spatial.field.SpatialField` (workspace poses and their stencil points (P, 13)) keep one
energy array per finger, ``finger_energy[k]`` of shape (S_k, *poses), NaN where the object overlaps
that open finger; a field subclass says where the object is clear of the palm (:meth:`_palm_clear`)
and which of its energies a finger must exceed to reach a pose (:meth:`_rest_energy`).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from cagekit.constants import ENERGY_EPS

__all__ = ["FingerEnergies"]


class FingerEnergies:
    """Mixin of the validity masks over ``self.finger_energy`` and ``self.hand`` (module docstring)."""

    def _palm_clear(self) -> np.ndarray:
        """A new bool array over the poses: the object does not overlap the palm."""
        raise NotImplementedError

    def _rest_energy(self, e: np.ndarray) -> np.ndarray:
        """The energies (S_k, ...) of a finger at the poses themselves (spatial fields: the stencil centre)."""
        return e

    @cached_property
    def defined(self) -> np.ndarray:
        """bool over the poses: the object overlaps neither the palm nor any open finger.

        Planar fields: (nx, ny, nb); spatial fields: (P, 13), every stencil point of every workspace pose.
        """
        ok = self._palm_clear()
        for e in self.finger_energy:
            ok &= np.all(np.isfinite(e), axis=0)
        return ok

    @cached_property
    def reached(self) -> np.ndarray:
        """(n_fingers, *poses) bool: some input of that finger makes it touch the object at the pose
        (planar poses (nx, ny, nb), spatial ones (P,))."""
        tol = ENERGY_EPS * max(self.hand.u_max, 1.0)
        return np.stack([np.max(np.where(np.isfinite(c), c, 0.0), axis=0) > tol
                         for c in map(self._rest_energy, self.finger_energy)])
