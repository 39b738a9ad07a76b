"""Immutable models of planar joints, fingers and hands (conventions: the documentation (The model, Fingers, joints and set points)).

Hand frame: origin at the palm centre, x along the palm, y out of the palm toward the object.
A finger is described as a *right* finger; a left finger is its mirror image about the y axis, so
every joint closes with a positive displacement on both sides.

Right-finger chain rules, with the frame angle psi starting at 0 (+x, pointing away from the
centre):

* revolute joint: the link turns to ``psi += alpha`` and has a fixed ``length``;
* prismatic joint after a revolute one: the slider points along ``psi + angle``; its link is the
  slider of the current extension ``alpha``; the following joints are measured from the slider;
* prismatic joints before the first revolute joint (the proximal one, and any directly after it):
  measured from the palm.  Each slides along ``pi - angle`` (``angle`` from the palm direction that
  points to the hand centre, rotated toward the object side: 0 slides toward the centre, pi/2
  straight out of the palm) and leaves the frame as the palm frame, so the first revolute joint is
  always measured from +x with its range [0, pi].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cagekit.constants import DEFAULT_PINION_RADIUS
from cagekit.kinematics.tendon import motor_weight

__all__ = ["Joint", "Coupling", "Finger", "Hand"]


@dataclass(frozen=True)
class Joint:
    """One joint and the link it drives.

    Attributes
    ----------
    type : {"R", "P"}
    length : float
        Link length (R), or the nominal slider length l that sets the default range (P).
    range : (float, float)
        Hard stops (lo, hi): rad for R, extension for P.  ``lo`` is the open position.
    torque : float
        Motor torque tau (N m, or normalised).
    transmission : float
        K, motor displacement per joint displacement: 1 for a direct revolute joint, 1 / r for a
        rack-and-pinion prismatic joint of pinion radius r.
    angle : float
        phi, the fixed direction of a prismatic joint relative to the previous link (rad).
    """

    type: str
    length: float
    range: tuple[float, float]
    torque: float = 1.0
    transmission: float = 1.0
    angle: float = 0.0

    @staticmethod
    def revolute(length: float, range=(0.0, math.pi / 2), torque: float = 1.0, transmission: float = 1.0) -> "Joint":
        return Joint("R", float(length), (float(range[0]), float(range[1])), float(torque), float(transmission))

    @staticmethod
    def prismatic(length: float, range=None, angle: float = 0.0, torque: float = 1.0,
                  pinion_radius: float = DEFAULT_PINION_RADIUS) -> "Joint":
        rng = (length / 2, length) if range is None else range
        return Joint("P", float(length), (float(rng[0]), float(rng[1])), float(torque), 1.0 / pinion_radius,
                     float(angle))

    @property
    def weight(self) -> float:
        """Energy per unit joint displacement, tau * K."""
        return self.torque * self.transmission

    @property
    def span(self) -> float:
        return self.range[1] - self.range[0]


@dataclass(frozen=True)
class Coupling:
    """One tendon driving a two-joint revolute finger (proximal, distal) against torsion springs.

    The tendon wraps a pulley of radius ``r_p`` at the proximal joint and ``r_d`` at the distal
    joint, so closing the joints by (theta_p, theta_d) from their open stops takes up the tendon
    excursion ``e = r_p theta_p + r_d theta_d``; each joint has a torsion spring at rest at its open
    stop.  A back-drivable motor pulls the tendon with at most ``tension`` (its torque over the spool
    radius, tau K in the notation of the documentation (The model, The energy forward model)).  The physics is in
    :mod:`cagekit.kinematics.tendon` and :mod:`cagekit.energy.tendon`.

    Attributes
    ----------
    pulley_radii : (float, float)
        (r_p, r_d), length units.
    stiffness : (float, float)
        (k_p, k_d), torque per radian.
    tension : float
        Largest tendon tension the motor applies before it is back-driven (force units).
    """

    pulley_radii: tuple[float, float]
    stiffness: tuple[float, float]
    tension: float

    @property
    def ratio(self) -> float:
        """Free-swing ratio (k_p r_d) / (k_d r_p): distal (relative) over proximal closing angle."""
        (rp, rd), (kp, kd) = self.pulley_radii, self.stiffness
        return (kp * rd) / (kd * rp)

    def to_dict(self) -> dict:
        return {"pulley_radii": list(self.pulley_radii), "stiffness": list(self.stiffness), "tension": self.tension}


def split_last_axis(values, counts) -> list[np.ndarray]:
    """Split ``values`` (..., sum(counts)) into consecutive views (..., counts[k]) along the last axis."""
    sp = np.asarray(values, dtype=float)
    out, k = [], 0
    for n in counts:
        out.append(sp[..., k:k + n])
        k += n
    return out


class ChainArrays:
    """Per-joint arrays of a finger with a ``joints`` tuple (shared by planar and spatial fingers)."""

    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def lo(self) -> np.ndarray:
        return np.array([j.range[0] for j in self.joints])

    @property
    def hi(self) -> np.ndarray:
        return np.array([j.range[1] for j in self.joints])

    @property
    def weights(self) -> np.ndarray:
        """(n_joints,) tau_i * K_i."""
        return np.array([j.weight for j in self.joints])


class HandTotals:
    """Hand-level sums and input bounds over a ``fingers`` tuple (shared by planar and spatial hands)."""

    @property
    def n_actuators(self) -> int:
        """Number of hand inputs (one per joint, one per coupled finger)."""
        return sum(f.n_actuators for f in self.fingers)

    @property
    def n_joints(self) -> int:
        return sum(f.n_joints for f in self.fingers)

    @property
    def u_max(self) -> float:
        """Largest energy the hand can store given its actuation limits (sum over fingers)."""
        return float(sum(f.u_max for f in self.fingers))

    @property
    def lo(self) -> np.ndarray:
        """(n_actuators,) lowest hand inputs (the joints' open stops; 0 for a tendon)."""
        return np.concatenate([f.input_lo for f in self.fingers])

    @property
    def hi(self) -> np.ndarray:
        """(n_actuators,) highest hand inputs (the joints' closed stops; 1 for a tendon)."""
        return np.concatenate([f.input_hi for f in self.fingers])


@dataclass(frozen=True)
class Finger(ChainArrays):
    """A serial chain of joints with its base in the hand frame.

    Attributes
    ----------
    joints : tuple of Joint
    base : (float, float)
        Position of joint 1 in the hand frame.
    side : {"right", "left"}
        ``left`` mirrors the right-finger description about the y axis.
    coupling : Coupling, optional
        Present for a tendon-driven under-actuated finger (two revolute joints, one actuator).
    """

    joints: tuple[Joint, ...]
    base: tuple[float, float] = (0.0, 0.0)
    side: str = "right"
    coupling: Coupling | None = None

    def __post_init__(self):
        if self.coupling is not None and (len(self.joints) != 2 or any(j.type != "R" for j in self.joints)):
            raise ValueError("a coupled (tendon-driven) finger has exactly two revolute joints")

    @property
    def n_actuators(self) -> int:
        """1 for a coupled (tendon-driven) finger, else one per joint."""
        return 1 if self.coupling is not None else len(self.joints)

    @property
    def input_lo(self) -> np.ndarray:
        """(n_actuators,) lowest set point of each actuator: the open stops, or 0 for a tendon."""
        return np.zeros(1) if self.coupling is not None else self.lo

    @property
    def input_hi(self) -> np.ndarray:
        """(n_actuators,) highest set point of each actuator: the closed stops, or 1 for a tendon."""
        return np.ones(1) if self.coupling is not None else self.hi

    @property
    def sign(self) -> float:
        """+1 for a right finger, -1 for a left one (the mirror factor on x)."""
        return 1.0 if self.side == "right" else -1.0

    @property
    def u_max(self) -> float:
        """Largest energy the finger can store: sum_i tau_i K_i (hi_i - lo_i).

        For a coupled finger, the motor's: tension times the full tendon travel (its input span).
        """
        if self.coupling is not None:
            return float(motor_weight(self))
        return float(np.sum(self.weights * (self.hi - self.lo)))

    def kernel_arrays(self) -> tuple[np.ndarray, ...]:
        """(types int64 0=R 1=P, lengths, angles, base_right (2,), sign) for the compiled kernels."""
        types = np.array([0 if j.type == "R" else 1 for j in self.joints], dtype=np.int64)
        lengths = np.array([j.length for j in self.joints], dtype=float)
        angles = np.array([j.angle for j in self.joints], dtype=float)
        base_r = np.array([self.sign * self.base[0], self.base[1]], dtype=float)
        return types, lengths, angles, base_r, self.sign

    def mirrored(self) -> "Finger":
        """The mirror image about the y axis (a right finger becomes a left one and vice versa)."""
        return Finger(self.joints, (-self.base[0], self.base[1]), "left" if self.side == "right" else "right",
                      self.coupling)


@dataclass(frozen=True)
class Hand(HandTotals):
    """A named set of independent fingers placed in the hand frame."""

    name: str
    fingers: tuple[Finger, ...]
    palm_width: float | None = None
    source: str = field(default="", compare=False)
    #: (length unit, torque unit) declared by the hand file's ``units`` (e.g. ("m", "N m")); None: normalised
    #: units (total finger length 1).  Only labels figures; no computation depends on it.
    units: tuple[str, str] | None = field(default=None, compare=False)

    def split_inputs(self, setpoints) -> list[np.ndarray]:
        """Split hand inputs (..., n_actuators) into per-finger arrays (..., n_actuators_k)."""
        return self._split(setpoints, [f.n_actuators for f in self.fingers])

    def split_joints(self, config) -> list[np.ndarray]:
        """Split hand configurations (..., n_joints) into per-finger arrays (..., n_joints_k)."""
        return self._split(config, [f.n_joints for f in self.fingers])

    def split(self, setpoints) -> list[np.ndarray]:
        """Split hand set points (..., n_actuators) or configurations (..., n_joints) per finger.

        The two coincide for fully actuated hands; with coupled fingers the last axis tells them
        apart (inputs have fewer columns), see :meth:`split_inputs` and :meth:`split_joints`.
        """
        sp = np.asarray(setpoints, dtype=float)
        if sp.shape[-1] == self.n_actuators:
            return self.split_inputs(sp)
        if sp.shape[-1] == self.n_joints:
            return self.split_joints(sp)
        raise ValueError(f"expected {self.n_actuators} inputs or {self.n_joints} joint values, got {sp.shape[-1]}")

    @staticmethod
    def _split(values, counts) -> list[np.ndarray]:
        sp = np.asarray(values, dtype=float)
        if sp.shape[-1] != sum(counts):
            raise ValueError(f"expected {sum(counts)} values on the last axis, got {sp.shape[-1]}")
        return split_last_axis(sp, counts)

    def to_dict(self) -> dict:
        """Plain-data form (the hand-file schema), for saving with results."""
        return {
            "name": self.name,
            **({"palm_width": self.palm_width} if self.palm_width is not None else {}),
            **({"units": {"length": self.units[0], "torque": self.units[1]}} if self.units else {}),
            "fingers": [
                {
                    "side": f.side,
                    "base": list(f.base),
                    "joints": [
                        {"type": j.type, "length": j.length, "range": list(j.range),
                         # a coupled finger's only motor is its tendon's (coupling.tension)
                         **({"torque": j.torque, "transmission": j.transmission} if f.coupling is None else {}),
                         **({"angle": j.angle} if j.type == "P" else {})}
                        for j in f.joints
                    ],
                    **({"coupling": f.coupling.to_dict()} if f.coupling is not None else {}),
                }
                for f in self.fingers
            ],
        }
