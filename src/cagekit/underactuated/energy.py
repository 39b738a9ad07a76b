"""Energy model of tendon-driven, under-actuated fingers: the fast engine (:mod:`cagekit.energy.tendon`) and the
reference solver (:mod:`cagekit.energy.tendon_reference`), both in the energy layer, re-exported here.
"""

from cagekit.energy.tendon import FAST_TOL, finger_energy, rest_energy, tendon_energy  # noqa: F401
from cagekit.energy.tendon_reference import solve_finger  # noqa: F401

__all__ = ["finger_energy", "rest_energy", "tendon_energy", "solve_finger", "FAST_TOL"]
