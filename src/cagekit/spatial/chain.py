"""General spatial serial chains: joints with arbitrary fixed transforms and axes (docs: The model,
Fingers, joints and set points; Spatial hands).

A DH table (:mod:`cagekit.spatial.model`) is one way to write a finger; this is the general one, the
form MJCF and URDF files use.  Same hand frame, same energy model, same engine algorithm
(:mod:`cagekit.spatial.chainengine`), same metrics.

**Joint j** carries a fixed ``frame`` (4, 4): its joint frame in the previous joint's *body* frame (for
the first joint: in the finger's base frame).  The joint moves its body about (R, angle q) or along
(P, distance q) the unit ``axis`` given in the joint frame::

    body_j = body_{j-1} @ frame_j @ motion(axis_j, q_j)        (body_0 = the finger base)

**Links.**  Joint j drives the link of its body: a polyline of ``points`` (m, 3) in the body frame,
each piece a capsule of the joint's ``radius``; by default from the body origin to the next joint's
frame origin (the last joint: to the finger's ``tip``).  A prismatic joint with ``slider`` true also has
the slider segment from its joint-frame origin to its body origin (the DH prismatic link's d part).
``collide: false`` links move the chain but never touch objects (part of the palm).

**Mirror** as in :mod:`cagekit.spatial.model`: the finger is the mirror image (y -> -y) of the chain.
Tendon coupling (``cagekit.underactuated``) is not supported for general chains.

**Coupled joints.**  A joint with ``follows = (k, ratio, offset)`` has no motor: q_j = offset + ratio q_k,
k an earlier joint of the finger with its own motor (a rigid linear coupling, as an MJCF joint equality or
a URDF mimic joint).  The finger's coordinates (``n_joints``, ``lo``, ``hi``, ``weights``, set points and
configurations) are then those of its motorised joints only; each one's range is narrowed to keep its
followers within theirs.  :meth:`ChainFinger.joint_values` maps coordinates to every joint's value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from cagekit.kinematics.model import ChainArrays

__all__ = ["ChainJoint", "ChainFinger", "dh_as_chain", "axis_rotation"]


def axis_rotation(axis, q: float) -> np.ndarray:
    """(3, 3) rotation by angle ``q`` (rad) about the unit vector ``axis`` (Rodrigues)."""
    u = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(q) * K + (1.0 - math.cos(q)) * (K @ K)


def _rigid(T) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4) or not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-9) \
            or np.linalg.det(T[:3, :3]) < 0:
        raise ValueError("a joint frame must be a rigid 4x4 transform (a proper rotation)")
    return T


@dataclass(frozen=True, eq=False)
class ChainJoint:
    """One joint of a general chain (module docstring).

    Attributes
    ----------
    type : {"R", "P"}
    frame : (4, 4) float
        Joint frame in the previous body frame.
    axis : (3,) float
        Unit joint axis in the joint frame.
    range : (float, float)
        Hard stops (lo, hi); lo is the open position, positive displacement closes.
    torque, transmission : float
        tau (N m, or N for P) and K as in :class:`cagekit.spatial.model.DHJoint`.
    points : (m, 3) float or None
        Link polyline in the body frame (None: body origin to the next joint frame / the tip).
    radius : float or None
        Capsule radius of the link (None: the finger's ``link_radius``).
    slider : bool
        P only: include the slider segment (joint-frame origin to body origin).
    collide : bool
    name : str
    reach : float
        Set by :class:`ChainFinger`: the largest distance from this joint's frame origin to a point of its
        link or to the next joint's frame origin (plus the largest |q| of a P joint).
    follows : (int, float, float) or None
        (k, ratio, offset): q = offset + ratio q_k, joint k an earlier motorised joint (module docstring).
    """

    type: str
    frame: np.ndarray
    axis: np.ndarray
    range: tuple[float, float]
    torque: float = 1.0
    transmission: float = 1.0
    points: np.ndarray | None = None
    radius: float | None = None
    slider: bool = False
    collide: bool = True
    name: str = ""
    reach: float = 0.0
    follows: tuple | None = None

    def __post_init__(self):
        if self.type not in ("R", "P"):
            raise ValueError(f"joint type must be 'R' or 'P', got {self.type!r}")
        object.__setattr__(self, "frame", _rigid(self.frame))
        a = np.asarray(self.axis, dtype=float).reshape(3)
        n = np.linalg.norm(a)
        if not n > 0:
            raise ValueError("a joint axis must be a non-zero vector")
        object.__setattr__(self, "axis", a / n)
        object.__setattr__(self, "range", (float(self.range[0]), float(self.range[1])))
        if self.points is not None:
            object.__setattr__(self, "points", np.asarray(self.points, dtype=float).reshape(-1, 3))
        if self.follows is not None:
            k, r, c = self.follows
            object.__setattr__(self, "follows", (int(k), float(r), float(c)))

    @property
    def weight(self) -> float:
        """tau * K, the energy per unit of joint displacement."""
        return self.torque * self.transmission

    def to_dict(self) -> dict:
        d = {"type": self.type, "name": self.name,
             "frame": {"origin": self.frame[:3, 3].tolist(), "x": self.frame[:3, 0].tolist(),
                       "z": self.frame[:3, 2].tolist()},
             "axis": self.axis.tolist(), "range": list(self.range), "torque": self.torque,
             "transmission": self.transmission}
        if self.points is not None:
            d["link"] = self.points.tolist()
        if self.radius is not None:
            d["radius"] = self.radius
        if self.slider:
            d["slider"] = True
        if not self.collide:
            d["collide"] = False
        if self.follows is not None:
            d["follows"] = {"joint": self.follows[0], "ratio": self.follows[1], "offset": self.follows[2]}
        if not self.name:
            del d["name"]
        return d


@dataclass(frozen=True, eq=False)
class ChainFinger(ChainArrays):
    """A general serial chain placed on the palm (duck-types :class:`cagekit.spatial.model.SpatialFinger`).

    Attributes
    ----------
    joints : tuple of ChainJoint
    tip : (3,) float
        Fingertip in the last body frame (end of the last link when its ``points`` are not given).
    base : (4, 4) float
        The finger's base frame in the hand frame (the first joint's ``frame`` is relative to it).
    mirror : bool
    link_radius : float
        Default capsule radius of the links.
    name : str
    """

    joints: tuple[ChainJoint, ...]
    tip: np.ndarray = field(default_factory=lambda: np.zeros(3))
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    mirror: bool = False
    link_radius: float = 0.0
    name: str = ""
    coupling: None = None

    def __post_init__(self):
        if not self.joints:
            raise ValueError("a chain finger needs at least one joint")
        object.__setattr__(self, "base", _rigid(self.base))
        object.__setattr__(self, "tip", np.asarray(self.tip, dtype=float).reshape(3))
        js = list(self.joints)
        for i, j in enumerate(js):
            pts = self._link_points(js, i)
            ext = max([float(np.linalg.norm(p)) for p in pts] + [0.0])
            if i + 1 < len(js):
                ext = max(ext, float(np.linalg.norm(js[i + 1].frame[:3, 3])))
            slide = max(abs(j.range[0]), abs(j.range[1])) if j.type == "P" else 0.0
            js[i] = replace(j, reach=ext + slide)
        object.__setattr__(self, "joints", tuple(js))
        for i, j in enumerate(js):
            if j.follows is not None:
                k, r, _ = j.follows
                if not (0 <= k < i) or js[k].follows is not None or r == 0:
                    raise ValueError(f"joint {i} follows joint {k}: it must be an earlier joint with its own motor, "
                                     "and the ratio must be non-zero")
        if js[0].follows is not None:
            raise ValueError("the first joint cannot follow another")
        if not self.lo.size or np.any(self.lo >= self.hi):
            raise ValueError("a coupled joint's range leaves its motor no motion (the ranges do not overlap)")

    # --- coordinates: the motorised joints ------------------------------------------------------------
    @property
    def motorised(self) -> tuple[int, ...]:
        """Indices of the joints with their own motor (all joints when none is coupled)."""
        return tuple(i for i, j in enumerate(self.joints) if j.follows is None)

    @property
    def n_joints(self) -> int:
        """Coordinates of the finger: its motorised joints."""
        return len(self.motorised)

    @property
    def n_chain(self) -> int:
        """Joints of the chain, coupled ones included."""
        return len(self.joints)

    def _range(self, i: int) -> tuple[float, float]:
        lo, hi = self.joints[i].range
        for j in self.joints:
            if j.follows is not None and j.follows[0] == i:
                _, r, c = j.follows
                a, b = sorted(((j.range[0] - c) / r, (j.range[1] - c) / r))
                lo, hi = max(lo, a), min(hi, b)
        return lo, hi

    @property
    def lo(self) -> np.ndarray:
        return np.array([self._range(i)[0] for i in self.motorised])

    @property
    def hi(self) -> np.ndarray:
        return np.array([self._range(i)[1] for i in self.motorised])

    @property
    def weights(self) -> np.ndarray:
        """(n_joints,) tau K of the motorised joints."""
        return np.array([self.joints[i].weight for i in self.motorised])

    def coupling_arrays(self):
        """(drive (n_chain,) int64: the coordinate driving each joint; ratio, offset (n_chain,))."""
        col = {i: c for c, i in enumerate(self.motorised)}
        drive = np.array([col[i] if j.follows is None else col[j.follows[0]] for i, j in enumerate(self.joints)],
                         dtype=np.int64)
        ratio = np.array([1.0 if j.follows is None else j.follows[1] for j in self.joints])
        offset = np.array([0.0 if j.follows is None else j.follows[2] for j in self.joints])
        return drive, ratio, offset

    def joint_values(self, q) -> np.ndarray:
        """Coordinates (..., n_joints) -> every joint's value (..., n_chain)."""
        q = np.asarray(q, dtype=float)
        drive, ratio, offset = self.coupling_arrays()
        return offset + ratio * q[..., drive]

    # --- geometry -----------------------------------------------------------------------------------
    def _link_points(self, joints, i: int) -> np.ndarray:
        j = joints[i]
        if j.points is not None:
            return j.points
        end = joints[i + 1].frame[:3, 3] if i + 1 < len(joints) else self.tip
        return np.array([np.zeros(3), end])

    def link_points(self, i: int) -> np.ndarray:
        """(m, 3) link polyline of joint i (chain index) in its body frame (module docstring)."""
        return self._link_points(self.joints, i)

    def link_radius_of(self, i: int) -> float:
        r = self.joints[i].radius
        return float(self.link_radius if r is None else r)

    @property
    def max_radius(self) -> float:
        return max(self.link_radius_of(i) for i in range(self.n_chain))

    # --- actuators (as SpatialFinger without a tendon) -----------------------------------------------
    @property
    def n_lead(self) -> int:
        return self.n_joints

    @property
    def n_actuators(self) -> int:
        return self.n_joints

    @property
    def input_lo(self) -> np.ndarray:
        return self.lo

    @property
    def input_hi(self) -> np.ndarray:
        return self.hi

    @property
    def u_max(self) -> float:
        return float(np.sum(self.weights * (self.hi - self.lo)))

    @property
    def reach(self) -> float:
        """An upper bound of the distance from :attr:`base_origin` (the first joint's origin) to any point of
        the finger."""
        return float(sum(j.reach for j in self.joints) + self.max_radius)

    @property
    def base_origin(self) -> np.ndarray:
        o = (self.base @ self.joints[0].frame)[:3, 3].copy()
        if self.mirror:
            o[1] = -o[1]
        return o

    # --- compiled-kernel arrays ---------------------------------------------------------------------
    def kernel_arrays(self):
        """(types (n,) int64 0=R 1=P, fixed (n, 12) [R row-major, t] (the first includes the base),
        axis (n, 3), seg (m, 6) body-frame segments [a, b], seg_start (n + 1,) int64, seg_r (m,),
        slider_r (n,) (the slider capsule's radius, < 0: none), mirror sign, largest radius, then the
        couplings: drive, ratio, offset (n,) (:meth:`coupling_arrays`), level (n,) int64 (the coordinate
        whose grid level places joint j: the last motorised joint up to j) and block (n_joints + 1,) int64
        (joints block[k]..block[k + 1] - 1 are placed at level k)); n = the chain's joints."""
        n = self.n_chain
        types = np.array([0 if j.type == "R" else 1 for j in self.joints], dtype=np.int64)
        fixed = np.empty((n, 12))
        axis = np.empty((n, 3))
        slider_r = np.full(n, -1.0)
        segs, rads, start = [], [], [0]
        for i, j in enumerate(self.joints):
            F = self.base @ j.frame if i == 0 else j.frame
            fixed[i, :9] = F[:3, :3].ravel()
            fixed[i, 9:] = F[:3, 3]
            axis[i] = j.axis
            r = self.link_radius_of(i)
            if j.collide:
                if j.type == "P" and j.slider:
                    slider_r[i] = r
                P = self.link_points(i)
                for a, b in zip(P[:-1], P[1:]):
                    if np.linalg.norm(b - a) > 0:
                        segs.append(np.concatenate([a, b]))
                        rads.append(r)
            start.append(len(segs))
        seg = np.array(segs, dtype=float).reshape(-1, 6)
        drive, ratio, offset = self.coupling_arrays()
        level = np.maximum.accumulate(drive)  # the coordinate whose grid level places joint j
        block = np.searchsorted(level, np.arange(self.n_joints + 1)).astype(np.int64)
        return (types, fixed, axis, seg, np.array(start, dtype=np.int64), np.array(rads, dtype=float), slider_r,
                -1.0 if self.mirror else 1.0, float(self.max_radius), drive, ratio, offset, level.astype(np.int64),
                block)

    def to_dict(self) -> dict:
        return {"name": self.name, "base": {"origin": self.base[:3, 3].tolist(), "x": self.base[:3, 0].tolist(),
                                            "z": self.base[:3, 2].tolist()},
                "mirror": bool(self.mirror), "link_radius": self.link_radius, "tip": self.tip.tolist(),
                "joints": [j.to_dict() for j in self.joints]}

    def __eq__(self, other) -> bool:
        return isinstance(other, ChainFinger) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(repr(self.to_dict()))


def dh_as_chain(finger) -> ChainFinger:
    """The DH finger ``finger`` (:class:`cagekit.spatial.model.SpatialFinger`, no tendon) as a general chain.

    Joint i's frame is ``Tz(d) Tx(a) Rx(alpha)`` of the previous row then ``Rz(theta)`` of its own; its axis
    is z; its link is the DH polyline (0, 0, 0) -> (0, 0, d) -> (a, 0, d) (a P joint: the slider, then
    (0, 0, 0) -> (a, 0, 0)).  The two give the same points to rounding.  The finger's ``joint_names`` (if any)
    become the joints' ``name``.
    """
    from cagekit.spatial.model import rot_x, rot_z, transform

    if finger.coupling is not None:
        raise ValueError("tendon-coupled fingers have no general-chain form")
    joints = []
    prev = np.eye(4)
    names = getattr(finger, "joint_names", None) or ("",) * len(finger.joints)
    for j, name in zip(finger.joints, names):
        frame = prev @ transform(rot_z(j.theta))
        if j.type == "R":
            pts = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, j.d], [j.a, 0.0, j.d]])
            prev = transform(None, (0.0, 0.0, j.d)) @ transform(None, (j.a, 0.0, 0.0)) @ transform(rot_x(j.alpha))
        else:
            pts = np.array([[0.0, 0.0, 0.0], [j.a, 0.0, 0.0]])
            prev = transform(None, (j.a, 0.0, 0.0)) @ transform(rot_x(j.alpha))
        joints.append(ChainJoint(j.type, frame, (0.0, 0.0, 1.0), j.range, j.torque, j.transmission, pts, None,
                                 j.type == "P", j.collide, name))
    tip = joints[-1].points[-1]
    return ChainFinger(tuple(joints), tip, finger.base, finger.mirror, finger.link_radius, finger.name)
