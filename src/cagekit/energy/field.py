"""Energy fields over pose grids, their valid-pose masks and gradient fields (docs: The model, The energy forward model).

A field keeps one energy array per finger (fingers are independent and energies add), so a hand
input is an index into each finger's set points; the hand energy and gradient are sums.  This
keeps Cartesian products of finger inputs cheap and is the Minkowski-sum structure the metrics use.

Rotation is made commensurate with translation through the object's characteristic length rho
(:attr:`Shape.radius`): the rotational coordinate is ``rho * beta`` and the third gradient
component is ``-(1 / rho) dU/dbeta``, a force at the object's rim.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from cagekit.energy.fieldbase import FingerEnergies
from cagekit.energy.gradients import gradient
from cagekit.energy.grids import PoseGrid, check_nbeta, finger_setpoint_grid, setpoint_grid  # noqa: F401  (re-exports)
from cagekit.errors import UserError
from cagekit.geometry.distance import shape_min_y
from cagekit.geometry.shapes import Shape, parse_object
from cagekit.kinematics.model import Hand

__all__ = ["PoseGrid", "EnergyField", "compute_field", "setpoint_grid", "finger_setpoint_grid", "load_field"]


@dataclass(frozen=True, eq=False)
class EnergyField(FingerEnergies):
    """Energies of a hand and an object over a pose grid for a set of actuation inputs.

    Attributes
    ----------
    hand : Hand
    shape : Shape
        The *object* (a :class:`~cagekit.geometry.shapes.Shape`), not an array shape: the grid's
        array shape is ``grid.shape``, (nx, ny, nb).
    grid : PoseGrid
    finger_setpoints : tuple of (S_k, n_k) float
        Distinct set points of each finger.
    finger_energy : tuple of (S_k, nx, ny, nb) float
        U* per finger set point and pose; NaN where the object overlaps that open finger.  Poses
        where the object overlaps the palm keep their finger energies: use :attr:`defined`.
    index : (n_inputs, n_fingers) int
        Hand input i uses set point ``index[i, k]`` of finger k.
    finger_displaced : tuple of (S_k, nx, ny, nb, n_k) float, or None
    engine, version : str
    meta : dict
    """

    hand: Hand
    shape: Shape
    grid: PoseGrid
    finger_setpoints: tuple
    finger_energy: tuple
    index: np.ndarray
    finger_displaced: tuple | None = None
    engine: str = "fast"
    version: str = ""
    meta: dict = field(default_factory=dict)

    # --- hand-level views --------------------------------------------------------------------
    def __repr__(self) -> str:
        lib = self.meta.get("library") if isinstance(self.meta, dict) else None
        extra = f", library={lib.get('family', '?')!r}" if isinstance(lib, dict) else ""
        return (f"EnergyField(hand={self.hand.name!r}, object={self.shape.spec!r}, grid={self.grid.shape}, "
                f"n_inputs={self.n_inputs}, engine={self.engine!r}{extra})")

    @property
    def n_inputs(self) -> int:
        """Number of hand inputs (rows of :attr:`index`)."""
        return len(self.index)

    @property
    def inputs(self) -> np.ndarray:
        """(n_inputs, n_actuators) hand set points."""
        return np.concatenate([sp[self.index[:, k]] for k, sp in enumerate(self.finger_setpoints)], axis=1)

    def energy(self, inputs=None) -> np.ndarray:
        """Hand energy U* (n, nx, ny, nb) for input indices ``inputs`` (default: all n_inputs).

        The sum of the finger energies.  NaN where the object overlaps an open finger (for every input),
        and, for fields computed with ``palm_poses=False``, where it overlaps the palm; other poses that
        overlap the palm keep finite energies, so mask with :attr:`defined` (or :attr:`valid`).
        """
        idx = self.index if inputs is None else self.index[np.atleast_1d(inputs)]
        return sum(self.finger_energy[k][idx[:, k]] for k in range(len(self.finger_energy)))

    def displaced(self, inputs=None) -> np.ndarray:
        """Displaced hand configurations (n, nx, ny, nb, n_actuators)."""
        if self.finger_displaced is None:
            raise ValueError("this field was computed without displaced configurations")
        idx = self.index if inputs is None else self.index[np.atleast_1d(inputs)]
        return np.concatenate([self.finger_displaced[k][idx[:, k]] for k in range(len(self.finger_displaced))],
                              axis=-1)

    def _palm_clear(self) -> np.ndarray:
        return shape_min_y(self.shape, self.grid.poses) >= -1e-9

    @cached_property
    def valid(self) -> np.ndarray:
        """(nx, ny, nb) bool valid poses: defined, and every finger can reach the object."""
        return self.defined & np.all(self.reached, axis=0)

    @cached_property
    def finger_gradients(self) -> tuple:
        """Per finger, (S_k, nx, ny, nb, 3) generalised forces w = -grad U (beta scaled by rho)."""
        return tuple(gradient(e, self.grid, self.shape, self.defined) for e in self.finger_energy)

    def gradient(self, inputs=None) -> np.ndarray:
        """Hand generalised forces w = -grad_q U (not +grad U), shape (n, nx, ny, nb, 3).

        The sum of the finger gradients (:attr:`finger_gradients`) for input indices ``inputs``
        (default: all n_inputs).  Components (-dU/dx, -dU/dy, -(1/rho) dU/dbeta), rho the object's
        :attr:`Shape.radius`.  Finite differences: central where both neighbours along an axis are
        :attr:`defined`, one-sided where one is.  NaN at undefined poses (not :attr:`defined`), and in
        the component of an axis along which a defined pose has no defined neighbour (e.g. the lowest
        row of a rotational object where only one orientation is defined, or a pose walled in by the
        palm and the fingers): such poses can be :attr:`valid` and still carry NaN.
        """
        idx = self.index if inputs is None else self.index[np.atleast_1d(inputs)]
        return sum(self.finger_gradients[k][idx[:, k]] for k in range(len(self.finger_gradients)))

    # --- persistence -------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the field and its metadata (hand, object, grid, inputs, engine, version) to .npz."""
        path = Path(path)
        meta = {
            "hand": self.hand.to_dict(),
            "object": self.shape.spec,
            "grid": self.grid.to_dict(),
            "engine": self.engine,
            "version": self.version,
            "n_fingers": len(self.finger_energy),
            "meta": self.meta,
        }
        arrays = {"index": self.index, "meta_json": np.array(json.dumps(meta))}
        for k in range(len(self.finger_energy)):
            arrays[f"setpoints_{k}"] = self.finger_setpoints[k]
            arrays[f"energy_{k}"] = self.finger_energy[k]
            if self.finger_displaced is not None:
                arrays[f"displaced_{k}"] = self.finger_displaced[k]
        with open(path, "wb") as fh:
            np.savez_compressed(fh, **arrays)
        return path


def load_field(path: str | Path) -> EnergyField:
    """Read a field written by :meth:`EnergyField.save`."""
    from cagekit.kinematics.handfile import hand_from_dict

    path = Path(path)
    try:
        data = np.load(path, allow_pickle=False)
        meta = json.loads(str(data["meta_json"]))
    except (OSError, ValueError, KeyError) as exc:
        raise UserError(f"not a cagekit field file ({exc})", source=str(path)) from None
    nf = meta["n_fingers"]
    disp = tuple(data[f"displaced_{k}"] for k in range(nf)) if "displaced_0" in data else None
    g = meta["grid"]
    return EnergyField(
        hand=hand_from_dict(meta["hand"], source=str(path)),
        shape=parse_object(meta["object"]),
        grid=PoseGrid(np.array(g["x"]), np.array(g["y"]), np.array(g["beta"])),
        finger_setpoints=tuple(data[f"setpoints_{k}"] for k in range(nf)),
        finger_energy=tuple(data[f"energy_{k}"] for k in range(nf)),
        index=data["index"],
        finger_displaced=disp,
        engine=meta["engine"],
        version=meta["version"],
        meta=meta.get("meta", {}),
    )


def _finger_inputs(hand: Hand, inputs, finger_setpoints):
    if (inputs is None) == (finger_setpoints is None):
        raise ValueError("give exactly one of inputs (n, n_actuators) or finger_setpoints (one array per finger)")
    if finger_setpoints is not None:
        sps = [np.atleast_2d(np.asarray(s, dtype=float)) for s in finger_setpoints]
        # The product index in itertools.product's order (last finger fastest), built as an array: a list of
        # tuples costs ~113 bytes per pair where this costs 8 per finger and pair (#17: 15,625^2 pairs).
        axes = np.meshgrid(*[np.arange(len(s), dtype=np.int64) for s in sps], indexing="ij")
        return sps, np.stack([a.ravel() for a in axes], axis=1).reshape(-1, len(sps))
    parts = hand.split(np.atleast_2d(np.asarray(inputs, dtype=float)))
    sps, cols = [], []
    for p in parts:
        u, inv = np.unique(p, axis=0, return_inverse=True)
        sps.append(u)
        cols.append(inv.reshape(-1))
    return sps, np.stack(cols, axis=1).astype(np.int64)


def check_setpoints(hand: Hand, setpoints, source: str = "--setpoint") -> np.ndarray:
    """Validate hand set points (..., n_actuators): finite and inside every joint range."""
    sp = np.asarray(setpoints, dtype=float)
    if sp.shape[-1] != hand.n_actuators:
        raise UserError(f"expected {hand.n_actuators} set points (finger by finger, joint by joint), "
                        f"got {sp.shape[-1]}", source=source)
    if not np.all(np.isfinite(sp)):
        raise UserError("set points must be finite numbers (no NaN or inf)", source=source)
    lo, hi = hand.lo, hand.hi
    bad = np.argwhere((sp < lo - 1e-12) | (sp > hi + 1e-12))
    if len(bad):
        j = int(bad[0][-1])
        raise UserError(f"set point {j + 1} = {sp[tuple(bad[0])]:.6g} is outside its joint range "
                        f"[{lo[j]:.6g}, {hi[j]:.6g}]", source=source)
    return sp


def compute_field(hand: Hand | str, shape: Shape | str, grid: PoseGrid | None = None, *, inputs=None, finger_setpoints=None,
                  engine: str = "fast", displaced: bool = False, progress: bool = False,
                  sizes=None, palm_poses: bool = True, independent: bool = False) -> EnergyField:
    """Energy field of ``hand`` and ``shape`` over ``grid``.

    Parameters
    ----------
    hand : Hand or str
        A hand, or a reference for :func:`cagekit.kinematics.handfile.load_hand` (``builtin:t42f``, a
        YAML path).
    shape : Shape or str
        The object, or a spec for :func:`cagekit.geometry.shapes.parse_object` (``circle:radius=0.15``).
    grid : PoseGrid, optional
        Default :meth:`PoseGrid.default`.
    inputs : (n, n_actuators) float, optional
        Hand set points.  Or:
    finger_setpoints : list of (S_k, n_k) float, optional
        Per-finger set points; the hand inputs are their Cartesian product.
    engine : {"fast", "polish", "reference"}
        ``"polish"``: the fast engine (independent mode) with every answer in contact polished by a local solve
        of the reference program (:func:`cagekit.energy.polish.polish_energy`; tendon-coupled fingers: the
        reference solver), i.e. the model's own energies at about 1/6-1/10 of the reference solver's cost: the
        fast engine's closing moves miss configurations reached around the object (up to 0.67 U_max at 0.5% of
        one design's contact pairs, docs/design.md).
    displaced : bool
        Keep the displaced configurations.
    sizes : per-finger joint-grid resolutions for the fast engine (default per finger).
    palm_poses : bool
        Also compute the poses where the object overlaps the palm (never :attr:`EnergyField.defined`,
        so no metric uses them); False leaves them NaN, which saves their cost in sweeps.
    independent : bool
        Fast engine: each finger set point's energies a function of that set point and the pose only, not of
        the other set points of the field (:func:`cagekit.energy.fast.finger_energy`; the engine's docstring,
        "The batch and the answer"), so that fields of different set-point lists agree where they share a
        set point (adaptive refinement of the inputs, issue #17).  Recorded as ``meta["independent"]``
        when set.  The reference engine solves every pair on its own anyway.  Default False (unchanged).

    Examples
    --------
    >>> from cagekit import circle, load_hand
    >>> hand, disc = load_hand("builtin:t42f"), circle(0.15)
    >>> field = compute_field(hand, disc, PoseGrid.default(hand, disc, 5, 4, 1),
    ...                       finger_setpoints=setpoint_grid(hand, 3))
    >>> field.n_inputs, field.energy().shape, field.gradient().shape  # 3 x 3 set points per finger, squared
    (81, (81, 5, 4, 1), (81, 5, 4, 1, 3))
    """
    from cagekit import __version__
    from cagekit.kinematics.handfile import load_hand

    hand = load_hand(hand)
    shape = parse_object(shape)
    grid = PoseGrid.default(hand, shape) if grid is None else grid
    sps, index = _finger_inputs(hand, inputs, finger_setpoints)
    for f, s in zip(hand.fingers, sps):
        check_setpoints(Hand("finger", (f,)), s, source="setpoints")
    poses = grid.flat
    keep = None if palm_poses else (shape_min_y(shape, grid.poses) >= -1e-9).ravel()
    energies, disps = [], []
    mirror = _mirror_map(grid, shape) if engine in ("fast", "polish") else None
    for k, (f, sp) in enumerate(zip(hand.fingers, sps)):
        twin = _mirror_twin(hand, sps, k) if mirror is not None and (sizes is None or sizes[k] == sizes[0]) else None
        if twin is not None:
            # Finger k is the mirror image of an earlier finger with the same set points: its
            # energy at (x, y, beta) is the twin's at (-x, y, -beta) (exact, no new computation).
            ix, ib = mirror
            e = energies[twin][:, ix][:, :, :, ib]
            energies.append(e)
            disps.append(disps[twin][:, ix][:, :, :, ib] if displaced else None)
            continue
        if engine == "fast":
            from cagekit.energy.fast import finger_energy

            sz = None if sizes is None else sizes[k]

            def solve(P, f=f, sp=sp, sz=sz):
                return finger_energy(f, shape, P, sp, sizes=sz, independent=independent)
        elif engine == "polish" and f.coupling is None:
            from cagekit.energy.polish import polished_finger_energy

            def solve(P, f=f, sp=sp, sz=None if sizes is None else sizes[k]):
                return polished_finger_energy(f, shape, P, sp, sizes=sz)
        elif engine in ("reference", "polish"):  # the polish of a tendon-coupled finger is the reference solver
            def solve(P, f=f, sp=sp, k=k):
                return _reference_finger(f, shape, P, sp, progress=progress, label=f"finger {k + 1}")
        else:
            raise UserError(f"unknown engine {engine!r}; allowed: fast, polish, reference", source="--engine")
        if keep is None:
            e, d = solve(poses)
        else:
            e = np.full((len(sp), len(poses)), np.nan)
            d = np.full((len(sp), len(poses), f.n_joints), np.nan)
            e[:, keep], d[:, keep] = solve(poses[keep])
        energies.append(e.reshape((len(sp),) + grid.shape))
        disps.append(d.reshape((len(sp),) + grid.shape + (f.n_joints,)) if displaced else None)
    meta = {"independent": True} if (independent and engine == "fast") or engine == "polish" else {}
    return EnergyField(hand, shape, grid, tuple(sps), tuple(energies), index,
                       tuple(disps) if displaced else None, engine, __version__, meta)


def _mirror_map(grid: PoseGrid, shape: Shape):
    """Index maps (ix, ib) taking each grid pose to its mirror (-x, y, -beta), or None."""
    if not shape.mirror_symmetric:
        return None
    x = grid.x
    ix = np.arange(len(x))[::-1]
    if not np.allclose(x[ix], -x, atol=1e-12):
        return None
    b = grid.beta
    if len(b) == 1 and (b[0] == 0.0 or not shape.rotational):
        return ix, np.array([0])
    period = shape.period if math.isfinite(shape.period) else 2 * math.pi
    mb = np.mod(-b, period)
    ib = []
    for v in mb:
        d = np.abs(np.mod(b - v + period / 2, period) - period / 2)
        k = int(np.argmin(d))
        if d[k] > 1e-9:
            return None
        ib.append(k)
    return ix, np.array(ib)


def _mirror_twin(hand: Hand, sps, k: int):
    f = hand.fingers[k]
    for t in range(k):
        if hand.fingers[t].mirrored() == f and sps[t].shape == sps[k].shape and np.array_equal(sps[t], sps[k]):
            return t
    return None


def _reference_finger(finger, shape, poses, setpoints, progress=False, label=""):
    from cagekit.energy.reference import solve_finger

    E = np.empty((len(setpoints), len(poses)))
    D = np.empty((len(setpoints), len(poses), finger.n_joints))
    pairs = [(i, p) for i in range(len(setpoints)) for p in range(len(poses))]
    it = pairs
    if progress:
        from cagekit.progress import track

        it = track(pairs, description=f"reference {label}")
    for i, p in it:
        sol = solve_finger(finger, shape, poses[p], setpoints[i])
        E[i, p] = sol.energy
        D[i, p] = sol.displaced
    return E, D
