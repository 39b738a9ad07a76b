"""Spatial objects (cubes, boxes, spheres) and the 6-D object pose.

**Pose parameterisation.**  A pose is q = (x, y, z, rx, ry, rz): the body frame's origin in the hand
frame and its orientation as a *rotation vector* r = theta * axis (axis-angle; R = exp([r]x), Rodrigues'
formula).  The rotation vector has no gimbal lock, is zero for the reference orientation, and its
small increments are rotations about the hand axes, which is what the 6-D gradient needs: the
rotational gradient components are taken with respect to small rotations ``exp([h e_k]x) R`` about the
hand-frame axes (see :mod:`cagekit.spatial.field`).

**Commensurate units.**  Every solid has a characteristic length rho (:attr:`Solid.radius`, its
circumradius: half the space diagonal of a box, the radius of a sphere), as the planar shapes do: a
rotation by phi moves the farthest boundary point by rho * phi, so the rotational coordinates are
rho * phi and the rotational gradient components are -(1 / rho) dU/dphi (a force at the rim).

A solid is described in its own body frame, centred on its reference point; spec strings:
``cube:side=S``, ``box:x=X,y=Y,z=Z`` (full edge lengths), ``sphere:radius=R``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from cagekit.errors import UserError
from cagekit.geometry.specs import fmt_number as _fmt
from cagekit.geometry.specs import positive, spec_params, split_spec

__all__ = ["Solid", "cube", "box", "sphere", "parse_solid", "rotation_matrix", "rotation_vector",
           "compose_rotvec", "solid_min_z", "cube_orientations"]


@dataclass(frozen=True)
class Solid:
    """A convex solid in its body frame: a box (half-extents) or a sphere.

    Attributes
    ----------
    kind : {"cube", "box", "sphere"}
    spec : str
        Canonical spec string, the solid's identity.
    half : (float, float, float)
        Box half-extents (sphere: (r, r, r)).
    """

    kind: str
    spec: str
    half: tuple[float, float, float]

    @property
    def is_sphere(self) -> bool:
        return self.kind == "sphere"

    @cached_property
    def params(self) -> np.ndarray:
        """``[kind, hx, hy, hz, r]`` for :mod:`cagekit.spatial.kernels` (kind 0 box, 1 sphere)."""
        hx, hy, hz = self.half
        return np.array([1.0 if self.is_sphere else 0.0, hx, hy, hz, hx if self.is_sphere else 0.0])

    @cached_property
    def radius(self) -> float:
        """Characteristic length rho: the circumradius (largest distance from the centre to the boundary)."""
        return float(self.half[0]) if self.is_sphere else float(np.linalg.norm(self.half))

    @property
    def rotational(self) -> bool:
        """False for a sphere (its energy does not depend on its orientation)."""
        return not self.is_sphere

    @property
    def side(self) -> float:
        """Edge length of a cube (the largest edge of a box; a sphere's diameter)."""
        return 2.0 * max(self.half)

    def vertices(self, pose=None) -> np.ndarray:
        """Box corners (8, 3), body frame or at ``pose``."""
        hx, hy, hz = self.half
        v = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return v if pose is None else transform_points(v, pose)

    def __str__(self) -> str:
        return self.spec


def cube(side: float, *, source: str | None = None) -> Solid:
    """A cube of edge ``side`` (normalised length) centred on its reference point, edges along the body axes.

    ``source`` names where the value came from in a :class:`~cagekit.errors.UserError` (non-positive side).
    """
    s = positive("side", side, source, bools=False) / 2
    return Solid("cube", f"cube:side={_fmt(2 * s)}", (s, s, s))


def box(x: float, y: float, z: float, *, source: str | None = None) -> Solid:
    """A box of edge lengths (x, y, z) (normalised lengths) along the body axes, centred on its reference point.

    ``source`` names where the values came from in a :class:`~cagekit.errors.UserError` (a non-positive edge).
    """
    h = tuple(positive(n, v, source, bools=False) / 2 for n, v in (("x", x), ("y", y), ("z", z)))
    return Solid("box", f"box:x={_fmt(2 * h[0])},y={_fmt(2 * h[1])},z={_fmt(2 * h[2])}", h)


def sphere(radius: float, *, source: str | None = None) -> Solid:
    """A sphere of radius ``radius`` (normalised length) centred on its reference point.

    Its energy does not depend on the orientation, so workspaces give it one orientation.  ``source``
    names where the value came from in a :class:`~cagekit.errors.UserError` (non-positive radius).
    """
    r = positive("radius", radius, source, bools=False)
    return Solid("sphere", f"sphere:radius={_fmt(r)}", (r, r, r))


_KINDS = {"cube": (cube, ("side",)), "box": (box, ("x", "y", "z")), "sphere": (sphere, ("radius",))}
_ALLOWED = "cube:side=S, box:x=X,y=Y,z=Z, sphere:radius=R"


def parse_solid(spec, *, source: str = "--object") -> Solid:
    """Parse ``cube:side=0.3``, ``box:x=0.3,y=0.2,z=0.1`` or ``sphere:radius=0.15`` (each parameter once)."""
    if isinstance(spec, Solid):
        return spec
    text = str(spec).strip()
    m = split_spec(text)
    if not m or m[0].lower() not in _KINDS:
        raise UserError(f"cannot read spatial object {text!r}; expected one of: {_ALLOWED}", source=source)
    fn, names = _KINDS[m[0].lower()]
    # NaN and inf are refused by the constructors (a positive finite number).
    return fn(**spec_params(text, m[0], m[1], names, source, unknown_field=False, finite=False), source=source)


# --- rotations ------------------------------------------------------------------------------------------
def rotation_matrix(rotvec) -> np.ndarray:
    """R = exp([r]x) for rotation vectors (..., 3) -> (..., 3, 3) (Rodrigues)."""
    r = np.asarray(rotvec, dtype=float)
    th = np.linalg.norm(r, axis=-1)[..., None, None]
    K = np.zeros(r.shape[:-1] + (3, 3))
    K[..., 0, 1] = -r[..., 2]
    K[..., 0, 2] = r[..., 1]
    K[..., 1, 0] = r[..., 2]
    K[..., 1, 2] = -r[..., 0]
    K[..., 2, 0] = -r[..., 1]
    K[..., 2, 1] = r[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(th > 1e-8, np.sin(th) / th, 1.0 - th ** 2 / 6)
        b = np.where(th > 1e-8, (1.0 - np.cos(th)) / th ** 2, 0.5 - th ** 2 / 24)
    return np.eye(3) + a * K + b * (K @ K)


def rotation_vector(R) -> np.ndarray:
    """Inverse of :func:`rotation_matrix` (angle in [0, pi]); (..., 3, 3) -> (..., 3)."""
    R = np.asarray(R, dtype=float)
    tr = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    th = np.arccos(tr)
    v = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    s = np.sin(th)
    out = np.where((s > 1e-6)[..., None], v * (th / (2 * np.where(s > 1e-6, s, 1.0)))[..., None], 0.5 * v)
    # near pi: axis from the symmetric part
    near = th > math.pi - 1e-4
    if np.any(near):
        Rn = R[near]
        M = (Rn + np.swapaxes(Rn, -1, -2)) / 2 - np.eye(3) * np.cos(th[near])[..., None, None]
        axes = []
        for m in M:
            k = int(np.argmax(np.diag(m)))
            a = m[k] / math.sqrt(max(m[k, k], 1e-300))
            axes.append(a / np.linalg.norm(a))
        axes = np.array(axes)
        sgn = np.sign(np.einsum("...i,...i->...", axes, v[near]) + 1e-300)
        out[near] = axes * (th[near] * np.where(sgn == 0, 1, sgn))[..., None]
    return out


def compose_rotvec(delta, rotvec) -> np.ndarray:
    """Rotation vector of exp([delta]x) exp([rotvec]x) (a rotation ``delta`` about hand axes, applied after)."""
    return rotation_vector(rotation_matrix(delta) @ rotation_matrix(rotvec))


def transform_points(pts, pose) -> np.ndarray:
    """Body-frame points (m, 3) to the hand frame at ``pose`` (6,)."""
    pose = np.asarray(pose, dtype=float)
    return np.asarray(pts) @ rotation_matrix(pose[3:]).T + pose[:3]


def solid_min_z(solid: Solid, poses) -> np.ndarray:
    """Lowest hand-frame z of the solid at each pose (..., 6) -> (...): below 0 it overlaps the palm."""
    poses = np.asarray(poses, dtype=float)
    if solid.is_sphere:
        return poses[..., 2] - solid.half[0]
    R = rotation_matrix(poses[..., 3:])
    h = np.asarray(solid.half)
    # support in direction -z: sum_k h_k |R[2, k]|
    return poses[..., 2] - np.abs(R[..., 2, :]) @ h


def cube_orientations(n: int = 4, seed: int = 0) -> np.ndarray:
    """A set of ``n`` cube orientations as rotation vectors (n, 3), deterministic.

    The first is the reference orientation (faces aligned with the hand axes); then a 45-degree turn
    about the palm normal z, a 30-degree tilt about x, and a generic orientation (the cube standing on
    an edge and turned); further ones are drawn uniformly on SO(3) with ``seed``.  A cube's orientation
    matters modulo its 24 symmetries, so a few well-spread orientations sample it.
    """
    base = [np.zeros(3), np.array([0.0, 0.0, math.pi / 4]), np.array([math.pi / 6, 0.0, 0.0]),
            rotation_vector(rotation_matrix(np.array([0.0, 0.0, math.pi / 6]))
                            @ rotation_matrix(np.array([0.0, math.pi / 4, 0.0])))]
    out = base[:n]
    rng = np.random.default_rng(seed)
    while len(out) < n:
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        w, x, y, z = q
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        out.append(rotation_vector(R))
    return np.array(out, dtype=float)
