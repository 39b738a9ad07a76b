"""Tendon-coupled (under-actuated) spatial fingers: the energy model of :mod:`cagekit.energy.tendon`
through the shared coupled engine (:mod:`cagekit.energy.coupled`).

A coupled spatial finger's last two joints (proximal, distal; revolute) are closed by one tendon
exactly as in :mod:`cagekit.kinematics.tendon` (same :class:`~cagekit.kinematics.model.Coupling`,
input u in [0, 1], free swing, unobstructed rest, motor weight); joints before them (a spread joint)
keep their own motors.  Inputs per finger are (lead set points..., u).

The front (:func:`finger_energy`, :func:`tendon_rest`) lives in :mod:`cagekit.spatial.engine` beside the DH
model it solves, and is re-exported here with the engine's stated accuracy for these fingers.
"""

from __future__ import annotations

from cagekit.spatial.engine import tendon_energy as finger_energy  # noqa: F401
from cagekit.spatial.engine import tendon_rest  # noqa: F401

__all__ = ["finger_energy", "tendon_rest", "COUPLED_TOL", "SPREAD_TOL_P99", "SPREAD_TOL_MAX"]

#: Stated accuracy of the coupled engine against :mod:`cagekit.spatial.reference` for fingers that are a
#: tendon pair only (no lead joint), as a fraction of the finger's U_max: the planar under-actuated
#: engine's :data:`cagekit.energy.tendon.FAST_TOL` (measured max ~1e-8 over random spatial poses of
#: cubes and spheres, tests/spatial/test_tendon.py).
COUPLED_TOL = 1e-6

#: ... and for fingers with a lead (spread) joint, set points on the engine's lead grid (99th percentile and
#: maximum): measured p99 ~3e-3, max ~1.0e-2 (model_o finger 1: 843 cases, 365 with contact, 4 % above
#: 1e-6; model_q finger 3: ~370 cases, max ~7e-3; cubes and spheres at random poses near the finger).  The residual
#: is the refinement's: it only pushes lead joints *up* toward their set points, never trades a lead joint
#: down (back-driving its motor, cost w_j per radian) for more tendon closing along a contact, which the
#: reference (SLSQP over all joints) does; as the prismatic residual of
#: :data:`cagekit.spatial.engine.SPATIAL_TOL_MAX` it does not shrink with the grid.  Lead set points *between*
#: lead grid values can err far more (the open component is cut at the grid value below the set point;
#: tests/spatial/test_tendon.py, the xfail case).
SPREAD_TOL_P99 = 0.01
SPREAD_TOL_MAX = 0.02
