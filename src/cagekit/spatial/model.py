"""Immutable models of spatial (3-D) fingers and hands, Denavit-Hartenberg chains (docs: The model, Fingers, joints and set points; Spatial hands).

**Hand frame.**  Origin at the palm centre, the palm in the x-y plane, z out of the palm toward the
object (objects live at z > 0).

**Joints.**  Each joint is one row of standard Denavit-Hartenberg parameters (a, alpha, d, theta):
the transform from frame i-1 to frame i is ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` and joint i moves about
(R) or along (P) the z axis of frame i-1.  For a revolute joint the joint variable q is added to the
row's theta (its offset).  For a prismatic joint the row's d is the slider's *nominal length* l (it
sets the default range, as the planar ``length`` of a P joint does) and the joint variable is the
extension d itself.  A positive displacement closes the finger; ``range[0]`` is the open stop.

**Links.**  Joint i drives the link from the origin of frame i-1 to the origin of frame i: a segment
of length d along z_{i-1} (the slider of a P joint, or a fixed offset), then a segment of length a
along x_i.  Zero-length parts are skipped, and so are links marked ``collide: false`` (part of the palm:
a slider running in it, a swivel arm under it).  Each link is a capsule of the finger's ``link_radius``
around those segments (0: zero-thickness segments, the planar model's links).

**Fingers** carry a base transform (frame 0 in the hand frame, a rigid 4x4 transform) and an
optional ``mirror`` flag: the finger is then the mirror image, about the hand's x-z plane (y -> -y),
of the chain described (as a planar left finger mirrors a right one), so that one description serves
fingers facing each other across the palm.

**Under-actuated fingers** carry a :class:`~cagekit.kinematics.model.Coupling`: their last two
joints (revolute, proximal then distal) are driven by one tendon against torsion springs, exactly as
in :mod:`cagekit.underactuated` (input u in [0, 1], excursion e = r_p x_p + r_d x_d); any joints
before them (a spread joint) keep their own motors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cagekit.constants import DEFAULT_PINION_RADIUS
from cagekit.kinematics.model import ChainArrays, Coupling, HandTotals, split_last_axis

__all__ = ["DHJoint", "SpatialFinger", "SpatialHand", "Coupling", "transform", "rot_x", "rot_y", "rot_z"]


def rot_x(a: float) -> np.ndarray:
    """(3, 3) rotation matrix by angle ``a`` (rad) about the x axis (right-handed, active)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """(3, 3) rotation matrix by angle ``a`` (rad) about the y axis (right-handed, active)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """(3, 3) rotation matrix by angle ``a`` (rad) about the z axis (right-handed, active)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def transform(R=None, p=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 rigid transform from a rotation (3, 3) and a translation (3,)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


@dataclass(frozen=True)
class DHJoint:
    """One joint: its DH row, hard stops and motor.

    Attributes
    ----------
    type : {"R", "P"}
    a, alpha, d, theta : float
        Standard DH parameters (module docstring: for P, d is the nominal slider length).
    range : (float, float)
        Hard stops (lo, hi) of the joint variable; lo is the open position.
    torque : float
        Motor torque tau (force for a P joint's pinion torque, see ``transmission``).
    transmission : float
        K: 1 for a direct revolute joint, 1 / r for a rack and pinion of radius r.
    collide : bool
        False for a link that is part of the palm (a slider in the palm, a swivel arm under it): it moves the
        chain but does not touch objects.
    """

    type: str
    a: float
    alpha: float
    d: float
    theta: float
    range: tuple[float, float]
    torque: float = 1.0
    transmission: float = 1.0
    collide: bool = True

    @staticmethod
    def revolute(a: float, alpha: float = 0.0, d: float = 0.0, theta: float = 0.0, range=(0.0, math.pi / 2),
                 torque: float = 1.0, transmission: float = 1.0, collide: bool = True) -> "DHJoint":
        return DHJoint("R", float(a), float(alpha), float(d), float(theta), (float(range[0]), float(range[1])),
                       float(torque), float(transmission), bool(collide))

    @staticmethod
    def prismatic(d: float, a: float = 0.0, alpha: float = 0.0, theta: float = 0.0, range=None, torque: float = 1.0,
                  pinion_radius: float = DEFAULT_PINION_RADIUS, collide: bool = True) -> "DHJoint":
        rng = (d / 2, d) if range is None else range
        return DHJoint("P", float(a), float(alpha), float(d), float(theta), (float(rng[0]), float(rng[1])),
                       float(torque), 1.0 / pinion_radius, bool(collide))

    @property
    def weight(self) -> float:
        """tau * K, the energy per unit of joint displacement."""
        return self.torque * self.transmission

    @property
    def reach(self) -> float:
        """Largest length of the link this joint drives (|a| plus the largest |d|)."""
        dmax = max(abs(self.range[0]), abs(self.range[1])) if self.type == "P" else abs(self.d)
        return abs(self.a) + dmax


@dataclass(frozen=True, eq=False)
class SpatialFinger(ChainArrays):
    """A DH serial chain placed on the palm.

    Attributes
    ----------
    joints : tuple of DHJoint
    base : (4, 4) float
        Frame 0 (joint 1's axis is its z axis) in the hand frame.
    mirror : bool
        The finger is the mirror image about the hand's x-z plane of the chain described.
    link_radius : float
        Capsule radius of every link (0: segments).
    coupling : Coupling, optional
        Tendon driving the last two (revolute) joints; see the module docstring.
    name : str
    joint_names : tuple of str, optional
        The joints' names, base to tip (hand-file key ``joint_names``; e.g. an imported model's joints), one
        per joint, distinct and non-empty; None: unnamed.  A general-chain finger keeps its joints' names on
        its joints (:attr:`cagekit.spatial.chain.ChainJoint.name`); :func:`cagekit.spatial.chain.dh_as_chain`
        carries these there.
    """

    joints: tuple[DHJoint, ...]
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    mirror: bool = False
    link_radius: float = 0.0
    coupling: Coupling | None = None
    name: str = ""
    joint_names: tuple[str, ...] | None = None

    def __post_init__(self):
        B = np.asarray(self.base, dtype=float)
        if B.shape != (4, 4) or not np.allclose(B[:3, :3] @ B[:3, :3].T, np.eye(3), atol=1e-9) \
                or np.linalg.det(B[:3, :3]) < 0:
            raise ValueError("base must be a rigid 4x4 transform (a proper rotation; use mirror for mirror images)")
        object.__setattr__(self, "base", B)
        if self.joint_names is not None:
            names = tuple(self.joint_names)
            if len(names) != len(self.joints) or not all(isinstance(n, str) and n for n in names) \
                    or len(set(names)) != len(names):
                raise ValueError(f"joint_names must be {len(self.joints)} distinct non-empty strings (one per joint), "
                                 f"got {list(names)!r}")
            object.__setattr__(self, "joint_names", names)
        if self.coupling is not None:
            if len(self.joints) < 2 or any(j.type != "R" for j in self.joints[-2:]):
                raise ValueError("a coupled finger's last two joints (proximal, distal) must be revolute")

    # --- joints and actuators (n_joints, lo, hi, weights: ChainArrays) ---------------------------
    @property
    def n_lead(self) -> int:
        """Joints with their own motor ahead of a tendon pair (all joints when not coupled)."""
        return self.n_joints - 2 if self.coupling is not None else self.n_joints

    @property
    def n_actuators(self) -> int:
        return self.n_lead + (1 if self.coupling is not None else 0)

    @property
    def input_lo(self) -> np.ndarray:
        """(n_actuators,): joint open stops, then 0 for a tendon."""
        lo = self.lo[: self.n_lead]
        return np.append(lo, 0.0) if self.coupling is not None else lo

    @property
    def input_hi(self) -> np.ndarray:
        hi = self.hi[: self.n_lead]
        return np.append(hi, 1.0) if self.coupling is not None else hi

    @property
    def u_max(self) -> float:
        """Largest energy the finger's motors can store: sum of tau K span, plus the tendon motor's."""
        lead = float(np.sum((self.weights * (self.hi - self.lo))[: self.n_lead]))
        if self.coupling is None:
            return lead
        from cagekit.kinematics.tendon import motor_weight

        return lead + float(motor_weight(self.planar_tendon_finger()))

    @property
    def reach(self) -> float:
        """An upper bound of the distance from the base origin to any point of the finger."""
        return float(sum(j.reach for j in self.joints)) + self.link_radius

    @property
    def base_origin(self) -> np.ndarray:
        o = self.base[:3, 3].copy()
        if self.mirror:
            o[1] = -o[1]
        return o

    def planar_tendon_finger(self):
        """The tendon pair as a planar coupled finger (same stops and coupling), for the tendon physics of
        :mod:`cagekit.underactuated` (free swing, unobstructed rest, motor weight)."""
        from cagekit.kinematics.model import Finger, Joint

        if self.coupling is None:
            raise ValueError("this finger has no tendon coupling")
        jp, jd = self.joints[-2:]
        return Finger((Joint.revolute(max(jp.a, 1e-9), jp.range), Joint.revolute(max(jd.a, 1e-9), jd.range)),
                      (0.0, 0.0), "right", self.coupling)

    # --- compiled-kernel arrays -----------------------------------------------------------------
    def kernel_arrays(self):
        """(types (n,) int64 0=R 1=P, dh (n, 4) [a, alpha, d, theta], base (4, 4), mirror sign, link radius,
        collide (n,) int64 1 = the link touches objects)."""
        types = np.array([0 if j.type == "R" else 1 for j in self.joints], dtype=np.int64)
        dh = np.array([[j.a, j.alpha, j.d, j.theta] for j in self.joints], dtype=float).reshape(-1, 4)
        collide = np.array([1 if j.collide else 0 for j in self.joints], dtype=np.int64)
        return (types, dh, np.ascontiguousarray(self.base), -1.0 if self.mirror else 1.0, float(self.link_radius),
                collide)

    def to_dict(self) -> dict:
        d = {
            "name": self.name,
            "base": self.base.tolist(),
            "mirror": bool(self.mirror),
            "link_radius": self.link_radius,
            "joints": [{"type": j.type, "a": j.a, "alpha": j.alpha, "d": j.d, "theta": j.theta,
                        "range": list(j.range), "torque": j.torque, "transmission": j.transmission,
                        **({} if j.collide else {"collide": False})}
                       for j in self.joints],
        }
        if self.joint_names is not None:
            d["joint_names"] = list(self.joint_names)
        if self.coupling is not None:
            d["coupling"] = self.coupling.to_dict()
        return d

    def __eq__(self, other) -> bool:
        return isinstance(other, SpatialFinger) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(repr(self.to_dict()))


@dataclass(frozen=True, eq=False)
class SpatialHand(HandTotals):
    """A named set of independent spatial fingers on a palm.

    ``palm`` is the palm's half-extents (x, y) in the hand frame (for figures; the palm is the plane
    z = 0 for the energy model: objects must not go below it).
    """

    name: str
    fingers: tuple[SpatialFinger, ...]
    palm: tuple[float, float] = (0.5, 0.5)
    description: str = ""
    source: str = field(default="", compare=False)
    #: Groups of (finger index, joint index) driven by one actuator with one set point (hand file key
    #: ``shared_inputs``); the fingers still settle independently for a given command.
    shared_inputs: tuple = ()

    @property
    def n_actuators(self) -> int:
        """Actuators: the fingers' inputs, less one for every joint beyond the first in a shared group."""
        return sum(f.n_actuators for f in self.fingers) - sum(len(g) - 1 for g in self.shared_inputs)

    @property
    def underactuated(self) -> bool:
        return any(f.coupling is not None for f in self.fingers)

    def split(self, inputs) -> list[np.ndarray]:
        """Hand inputs (..., n_actuators) -> per-finger inputs (..., n_actuators_k)."""
        return split_last_axis(inputs, [f.n_actuators for f in self.fingers])

    def to_dict(self) -> dict:
        d = {"name": self.name, "palm": list(self.palm), "description": self.description,
             "fingers": [f.to_dict() for f in self.fingers]}
        if self.shared_inputs:
            d["shared_inputs"] = [[list(p) for p in g] for g in self.shared_inputs]
        return d
