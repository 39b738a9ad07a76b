"""Workspace grids, 6-D energy fields and their gradients for spatial hands (docs: The model, The energy forward model; The metrics; Spatial hands).

**Workspace.**  Object positions on a Cartesian grid centred on the palm (x, y symmetric about the palm
centre) and raised half a cube side (the lowest layer is the object resting on the palm, z = s / 2),
times a set of object orientations (:func:`cagekit.spatial.objects.cube_orientations`).  A pose is
*defined* when the object does not overlap the palm (z = 0 plane) or any open finger; a finger *reaches*
it when some input makes it touch the object.  M_avg averages over the *defined* poses (no overlap with
the palm or an open finger): the planar rule that every finger must reach the pose does not fit spatial
hands whose fingers work side by side (the Allegro's index and ring fingers cannot both touch a 30 mm
cube), and the 6-D radius is 0 anyway where too few fingers reach (:attr:`SpatialField.all_reach` keeps
the planar rule for reference).

**Gradient.**  gamma_theta(q) = -grad_q U*(theta, q) in the 6-D pose space by central differences on a
stencil around each workspace pose: +-h along the hand axes for the translations, and rotations by
+-h / rho about the hand axes (R -> exp([+-(h / rho) e_k]x) R) for the rotations, rho the object's
characteristic length (:attr:`Solid.radius`).  The rotational components are -(1 / rho) dU/dphi (a
force at the rim, as the planar field's rho * beta coordinate), which with the step h / rho is simply
-(U+ - U-) / (2 h): all six components are forces in the same units.  Where one side of the stencil is
undefined (the object overlaps the palm or an open finger there) the difference is one-sided; where
both are, the component is NaN (the pose's vector set is then flat: radius 0).

Fingers are independent and energies add, so the field keeps one energy array per finger; the hand's
gradient set at a pose is the Minkowski sum of the fingers' sets (docs: The model, The metrics).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from cagekit.energy.fieldbase import FingerEnergies
from cagekit.energy.gradients import gradient6
from cagekit.spatial.model import SpatialFinger, SpatialHand
from cagekit.spatial.objects import Solid, compose_rotvec, cube_orientations, solid_min_z

__all__ = ["Workspace", "SpatialField", "compute_spatial_field", "finger_inputs", "stencil_poses"]


@dataclass(frozen=True, eq=False)
class Workspace:
    """Positions x (nx,), y (ny,), z (nz,) and orientations (K, 3) rotation vectors."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    orientations: np.ndarray

    @staticmethod
    def default(solid: Solid, n=(5, 5, 4), half_width: float = 0.3, height: float = 0.6,
                n_orient: int = 4) -> "Workspace":
        """The grid centred on the palm, raised half a cube side: x, y in [-half_width, half_width],
        z in [s/2, s/2 + height] (s the object's side), ``n_orient`` orientations (one for a sphere)."""
        return Workspace.centred(solid, n, (half_width, half_width), height, n_orient)

    @staticmethod
    def study(solid: Solid, n=(5, 5, 3), height: float = 0.6, n_orient: int = 3,
              half_width: float = 0.5) -> "Workspace":
        """The ranking's workspace since 2026-12: the same for every hand (docs: The model, The metrics), centred on the
        palm and raised half a cube side, x, y in [-half_width, half_width] (0.5: the normalised palm of
        the largest built-in hands), ``height`` above the resting layer."""
        return Workspace.centred(solid, n, (half_width, half_width), height, n_orient)

    @staticmethod
    def for_hand(hand: SpatialHand, solid: Solid, n=(5, 5, 3), height: float = 0.6,
                 n_orient: int = 3) -> "Workspace":
        """A workspace sized to the hand's own palm (the ranking's before 2026-12; ``workspace="palm"``):
        centred on the palm and raised half a cube side, spanning the palm (x in [-palm_x, palm_x],
        y in [-palm_y, palm_y]) and ``height`` above the resting layer."""
        return Workspace.centred(solid, n, hand.palm, height, n_orient)

    @staticmethod
    def centred(solid: Solid, n, half_extents, height: float, n_orient: int) -> "Workspace":
        """The grid centred on the palm, raised half the object's side: x in [-hx, hx], y in [-hy, hy]
        (``half_extents`` (hx, hy)), z in [s/2, s/2 + height], ``n`` = (nx, ny, nz) points, ``n_orient``
        orientations (one for a sphere)."""
        nx, ny, nz = n
        s2 = 0.5 * solid.side
        orient = cube_orientations(n_orient) if solid.rotational else np.zeros((1, 3))
        hx, hy = half_extents
        return Workspace(np.linspace(-hx, hx, nx), np.linspace(-hy, hy, ny), s2 + np.linspace(0.0, height, nz),
                         orient)

    @property
    def shape(self) -> tuple[int, int, int, int]:
        return (len(self.x), len(self.y), len(self.z), len(self.orientations))

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    @cached_property
    def poses(self) -> np.ndarray:
        """(nx, ny, nz, K, 6) poses."""
        X, Y, Z, K = np.meshgrid(self.x, self.y, self.z, np.arange(len(self.orientations)), indexing="ij")
        return np.concatenate([np.stack([X, Y, Z], -1), self.orientations[K]], axis=-1)

    @property
    def flat(self) -> np.ndarray:
        return self.poses.reshape(-1, 6)

    def to_dict(self) -> dict:
        return {"x": self.x.tolist(), "y": self.y.tolist(), "z": self.z.tolist(),
                "orientations": self.orientations.tolist()}


def stencil_poses(poses: np.ndarray, h: float, rho: float) -> np.ndarray:
    """(P, 13, 6): each pose, then +-h along x, y, z and rotations +-h / rho about x, y, z (hand axes)."""
    P = len(poses)
    out = np.repeat(poses[:, None, :], 13, axis=1)
    for k in range(3):
        out[:, 1 + 2 * k, k] += h
        out[:, 2 + 2 * k, k] -= h
    for k in range(3):
        for s, col in ((1.0, 7 + 2 * k), (-1.0, 8 + 2 * k)):
            d = np.zeros((P, 3))
            d[:, k] = s * h / rho
            out[:, col, 3:] = compose_rotvec(d, poses[:, 3:])
    return out


def finger_inputs(finger: SpatialFinger, per_joint: int = 4, tendon_inputs: int | None = None) -> np.ndarray:
    """Cartesian product of evenly spaced set points over each actuator's range; (S, n_actuators).

    A tendon's input u runs over [0, 1] (``tendon_inputs`` values, default ``2 * per_joint``: one actuator
    closes the whole finger, so it gets a finer grid).
    """
    axes = [np.linspace(lo, hi, per_joint) for lo, hi in zip(finger.input_lo[: finger.n_lead],
                                                             finger.input_hi[: finger.n_lead])]
    if finger.coupling is not None:
        axes.append(np.linspace(0.0, 1.0, tendon_inputs or 2 * per_joint))
    return np.array(list(itertools.product(*axes)), dtype=float)


@dataclass(frozen=True, eq=False)
class SpatialField(FingerEnergies):
    """Per-finger energies of a spatial hand and one object over a workspace and its gradient stencil.

    Attributes
    ----------
    finger_inputs : tuple of (S_k, n_k) float
    finger_energy : tuple of (S_k, P, 13) float
        U* per input, workspace pose (flat, C order of :attr:`Workspace.poses`) and stencil point.
    h : float
        Translational stencil step (rotations: h / rho).
    """

    hand: SpatialHand
    solid: Solid
    workspace: Workspace
    finger_inputs: tuple
    finger_energy: tuple
    h: float
    meta: dict = field(default_factory=dict)

    @cached_property
    def palm_ok(self) -> np.ndarray:
        """(P, 13) bool: the object at that stencil pose does not overlap the palm."""
        st = stencil_poses(self.workspace.flat, self.h, self.solid.radius)
        return solid_min_z(self.solid, st) >= -1e-9

    def _palm_clear(self) -> np.ndarray:
        return self.palm_ok.copy()

    def _rest_energy(self, e: np.ndarray) -> np.ndarray:
        return e[:, :, 0]  # the stencil centre: the workspace pose itself

    @cached_property
    def valid(self) -> np.ndarray:
        """(P,) bool: the pose is defined (no overlap with the palm or an open finger) and some finger
        reaches it (module docstring)."""
        return self.defined[:, 0] & np.any(self.reached, axis=0)

    @cached_property
    def all_reach(self) -> np.ndarray:
        """(P,) bool: defined and *every* finger reaches it (the planar valid-pose rule)."""
        return self.defined[:, 0] & np.all(self.reached, axis=0)

    @cached_property
    def finger_gradients(self) -> tuple:
        """Per finger (S_k, P, 6) generalised forces -grad U (rotations scaled by rho; module docstring)."""
        return tuple(gradient6(e, self.defined, self.h) for e in self.finger_energy)


def compute_spatial_field(hand: SpatialHand, solid: Solid, workspace: Workspace | None = None, *,
                          per_joint: int = 4, tendon_inputs: int | None = None, h: float = 0.025, sizes=None,
                          inputs=None, progress=None, independent: bool = False) -> SpatialField:
    """Energies of every finger of ``hand`` over the workspace stencil (module docstring).

    Parameters
    ----------
    per_joint, tendon_inputs
        Input grid per finger (:func:`finger_inputs`), unless ``inputs`` (one (S_k, n_k) array per finger).
    h : float
        Translational stencil step (normalised length).
    sizes : list of per-finger joint-grid sizes, optional (default :func:`cagekit.spatial.engine.default_sizes`).
    progress : callable(k, n_fingers), optional
    independent : bool
        Each finger input's energies a function of that input and the pose only, not of the other inputs
        (:func:`cagekit.spatial.engine.finger_energy`), so that fields of different input lists agree where
        they share an input (adaptive refinement, issue #17).  Recorded as ``meta["independent"]`` when set.
        Default False (unchanged).
    """
    from cagekit.spatial.engine import finger_energy

    ws = Workspace.default(solid) if workspace is None else workspace
    st = stencil_poses(ws.flat, h, solid.radius).reshape(-1, 6)
    ins, energies = [], []
    for k, f in enumerate(hand.fingers):
        sp = finger_inputs(f, per_joint, tendon_inputs) if inputs is None else np.asarray(inputs[k], dtype=float)
        e, _ = finger_energy(f, solid, st, sp, sizes=None if sizes is None else sizes[k], independent=independent)
        ins.append(sp)
        energies.append(e.reshape(len(sp), ws.size, 13))
        if progress is not None:
            progress(k + 1, len(hand.fingers))
    return SpatialField(hand, solid, ws, tuple(ins), tuple(energies), float(h),
                        {"independent": True} if independent else {})
