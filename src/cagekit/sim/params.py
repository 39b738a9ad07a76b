"""Physical parameters of the exported MuJoCo models, planar (:mod:`cagekit.sim.mjcf`) and spatial
(:mod:`cagekit.sim.spatial_mjcf`): lengths in finger lengths L, forces in the force scale F0
(:mod:`cagekit.sim.scales`), times in seconds."""

from __future__ import annotations

from dataclasses import dataclass, replace

__all__ = ["SimParams"]


@dataclass(frozen=True)
class SimParams:
    """Physical parameters of the exported model (lengths in finger lengths L, forces in F0).

    Attributes
    ----------
    thickness : float
        Link diameter / L (capsule radius r = thickness L / 2).
    friction : float
        Coulomb friction coefficient of every object contact (fingers and palm).
    timestep : float
        Integration step (s).
    deadband : float
        Displacement at which a servo saturates (rad, or L for prismatic joints): kp = tau K / deadband.
    servo_damping_time : float
        The servo's derivative gain kv = kp * servo_damping_time (s), about critical damping near the
        set point.  It acts only inside the deadband: beyond it the force is saturated at the limit.
    joint_damping : float
        Joint viscous damping b = joint_damping * tau K (/ L for prismatic joints; s): a free finger
        closes at 1 / joint_damping rad/s (L/s).  Small against the object's drag, so that the
        fingers follow the object quasi-statically.
    close_time : float
        Seconds over which the servo commands ramp from open to the input while the fingers close on
        the held object (a servo trajectory: the fingers arrive at a bounded speed and touch gently).
    armature_time : float
        Joint armature = tau K * armature_time**2 (/ L for prismatic joints): rotor inertia, which
        keeps the stiff servos stable.
    drag_time : float
        The table's viscous drag on the object, c = F0 / L * drag_time: under a force F0 the object
        moves at L / drag_time per second.  Rotations use c rho**2 (isotropic in x, y, rho beta).
    object_time : float
        The object's mass m = c * object_time (s, its velocity relaxation time); inertia m rho**2.
    link_mass : float
        Mass of each link, as a fraction of the object's mass.
    height : float
        Extrusion of polygonal objects along z / L (any value larger than the thickness).
    solref, solimp : tuple
        MuJoCo contact softness (stiffer than MuJoCo's default: timeconst 4 ms).
    """

    thickness: float = 0.02
    friction: float = 0.2
    timestep: float = 0.001
    deadband: float = 1e-3
    servo_damping_time: float = 0.01
    joint_damping: float = 0.05
    close_time: float = 1.0
    armature_time: float = 0.1
    drag_time: float = 5.0
    object_time: float = 0.004
    link_mass: float = 1.0
    height: float = 0.1
    solref: tuple = (0.004, 1.0)
    solimp: tuple = (0.95, 0.99, 0.001, 0.5, 2.0)

    def with_friction(self, friction: float) -> "SimParams":
        """A copy with another friction coefficient."""
        return replace(self, friction=float(friction))
