"""Plants the closed loop runs against: the simulated hand and object (docs: The model, Planning).

A plant holds the object's true position and offers three calls::

    plant.reset(position)        # place the object
    plant.observe() -> (2,)      # a (possibly noisy) measurement of its position
    plant.apply(input) -> dict   # command one library input and let the object settle

``model`` (:class:`ModelPlant`) is the energy model itself: commanded to an input, the object
follows that map's energy downhill until it rests (:func:`cagekit.planning.interp.descend`): the
hand reaches the commanded set point and the object settles before the next observation.
``step_length`` optionally bounds how far the object moves per step instead (the controller
observes again and re-plans while the object is still moving, after at most that path length: a
control period); gradient edges are one grid step long, so a step length of one grid spacing
makes the plant move about one gradient edge per step.  Settle edges
(:func:`cagekit.planning.graph.settle_graph`) are this plant's own noise-free outcome from each
node, computed with the same descent and the same ``step_length``: noise off, the plant does
exactly what the settle planner simulates.

Its three noise sources are all off by default and all drawn from one seeded generator:

``position_noise``
    Standard deviation (length units of the library) of a Gaussian error added to each rest
    position, for what the model leaves out (friction, dynamics, model error): the object does not
    settle exactly where the energy says.
``actuation_noise``
    Standard deviation of the error of the executed set point, as a fraction of each actuator's
    range (for the ``fingers`` family, of the closing parameter in [0, 1]).  The executed input is
    then generally not one of the library's, and its energy map is interpolated (multilinearly)
    between the maps of the neighbouring library inputs, finger by finger.
``observation_noise``
    Standard deviation of a Gaussian error of each measurement (the sensor), length units.

Other plants register in :data:`PLANTS` by name as ``"module:attribute"`` of a class or factory
taking ``(field, **options)``; the physics plant of the MuJoCo issue is expected at
``cagekit.sim.plant:MujocoPlant`` and needs the ``cagekit[sim]`` extra.
"""

from __future__ import annotations

import importlib
import math
import itertools

import numpy as np

from cagekit.energy.field import EnergyField
from cagekit.errors import UserError
from cagekit.planning.graph import default_min_force
from cagekit.planning.interp import BOUNDARY, MAX_STEPS, REST, TRAVEL, UNDEFINED, descend

__all__ = ["ModelPlant", "PLANTS", "make_plant", "InputInterpolator"]

#: Plant name -> "module:attribute" (see the module docstring).
PLANTS = {
    "model": "cagekit.planning.plant:ModelPlant",
    "mujoco": "cagekit.sim.plant:MujocoPlant",
}

_STATUS = {REST: "rest", BOUNDARY: "boundary", UNDEFINED: "undefined", MAX_STEPS: "max_steps", TRAVEL: "travel"}


def make_plant(name: str, field: EnergyField, **options):
    """Instantiate the plant registered as ``name`` (UserError naming the choices or the extra)."""
    if name not in PLANTS:
        raise UserError(f"unknown plant {name!r}; allowed: {', '.join(PLANTS)}", source="--plant")
    mod, attr = PLANTS[name].split(":")
    try:
        factory = getattr(importlib.import_module(mod), attr)
    except (ModuleNotFoundError, AttributeError) as exc:
        extra = " (install the extra: pip install 'cagekit[sim]')" if name == "mujoco" else ""
        raise UserError(f"the {name!r} plant is not available{extra}: {exc}", source="--plant") from None
    return factory(field, **options)


class _FingerAxes:
    """How one finger's library set points are laid out, for interpolating between them.

    Either on a line (one closing parameter, the ``fingers`` family) or on a Cartesian grid of
    per-joint values (the ``joints`` family); anything else cannot be interpolated.
    """

    def __init__(self, setpoints: np.ndarray, lo: np.ndarray, hi: np.ndarray):
        sp = np.asarray(setpoints, dtype=float)
        self.n_rows = len(sp)
        self.kind = "const"
        if len(sp) == 1:
            return
        span = hi - lo
        d = sp[-1] - sp[0]
        t = (sp - sp[0]) @ d / float(d @ d) if float(d @ d) > 0 else None
        if t is not None and np.allclose(sp, sp[0] + t[:, None] * d, atol=1e-9 * max(1.0, float(np.max(span)))):
            order = np.argsort(t)
            if np.all(np.diff(t[order]) > 1e-12):
                # Parameter normalised by the finger's full closing range, so that noise is a
                # fraction of the actuator range.
                full = float(np.max(np.abs(d) / np.where(span > 0, span, 1.0)))
                self.kind = "line"
                self.axes = [t[order] * full]
                self.rows = order
                self.shape = (len(sp),)
                self.to_param = lambda row: np.array([t[row] * full])
                return
        axes = [np.unique(sp[:, j]) for j in range(sp.shape[1])]
        if int(np.prod([len(a) for a in axes])) == len(sp):
            lookup = {tuple(r): i for i, r in enumerate(sp)}
            rows = np.empty([len(a) for a in axes], dtype=np.int64)
            for idx in itertools.product(*[range(len(a)) for a in axes]):
                key = tuple(a[k] for a, k in zip(axes, idx))
                if key not in lookup:
                    break
                rows[idx] = lookup[key]
            else:
                sc = np.where(span > 0, span, 1.0)
                self.kind = "grid"
                self.axes = [(a - lo[j]) / sc[j] for j, a in enumerate(axes)]
                self.rows = rows
                self.shape = rows.shape
                self.to_param = lambda row: (sp[row] - lo) / sc
                return
        self.kind = "other"

    def weights(self, u: np.ndarray) -> list[tuple[int, float]]:
        """Rows and weights of the multilinear interpolation at parameters ``u`` (clamped)."""
        cells = []
        for a, v in zip(self.axes, u):
            v = min(max(float(v), a[0]), a[-1])
            k = int(np.clip(np.searchsorted(a, v) - 1, 0, len(a) - 2))
            t = (v - a[k]) / (a[k + 1] - a[k])
            cells.append(((k, 1.0 - t), (k + 1, t)))
        out = []
        for combo in itertools.product(*cells):
            wgt = float(np.prod([c[1] for c in combo]))
            if wgt > 0.0:
                idx = tuple(c[0] for c in combo)
                out.append((int(self.rows[idx] if self.kind == "grid" else self.rows[idx[0]]), wgt))
        return out


class InputInterpolator:
    """Energy and force maps of inputs near the library's, interpolated finger by finger.

    Parameters
    ----------
    field : EnergyField
        The library.  Each finger's set points must lie on a line or a Cartesian grid (both
        library families do); otherwise a ValueError says so.
    """

    def __init__(self, field: EnergyField):
        self.field = field
        self.axes = []
        from cagekit.planning.library import actuator_range

        for k, f in enumerate(field.hand.fingers):
            ax = _FingerAxes(field.finger_setpoints[k], *actuator_range(f))
            if ax.kind == "other":
                raise ValueError(f"finger {k + 1}'s set points are neither on a line nor on a grid: "
                                 "actuation noise cannot be interpolated for this library")
            self.axes.append(ax)

    def perturbed_maps(self, input_index: int, sigma: float, rng: np.random.Generator):
        """(energy (nx, ny), forces (nx, ny, 2), executed per-finger parameters) of a noisy input."""
        f = self.field
        energy = 0.0
        force = 0.0
        params = []
        for k, ax in enumerate(self.axes):
            row = int(f.index[input_index, k])
            if ax.kind == "const":
                rows = [(row, 1.0)]
                params.append([])
            else:
                u = ax.to_param(row) + sigma * rng.standard_normal(len(ax.axes))
                rows = ax.weights(u)
                params.append([float(v) for v in u])
            for r, wgt in rows:
                energy = energy + wgt * f.finger_energy[k][r, :, :, 0]
                force = force + wgt * f.finger_gradients[k][r, :, :, 0, :2]
        return energy, force, params


class ModelPlant:
    """The energy model as a plant (see the module docstring).

    Parameters
    ----------
    field : EnergyField
        The library whose maps drive the object.
    position_noise, actuation_noise, observation_noise : float
        Noise levels (module docstring); all 0 by default.
    min_force : float, optional
        Rest threshold; default that of the graph (:func:`default_min_force`).
    step_length : float
        Longest path the object moves per step (default inf: until it rests).
    seed : int or numpy Generator, optional
    """

    name = "model"

    def __init__(self, field: EnergyField, *, position_noise: float = 0.0, actuation_noise: float = 0.0,
                 observation_noise: float = 0.0, min_force: float | None = None, step_length: float = math.inf,
                 seed=None):
        for nm, v in (("position_noise", position_noise), ("actuation_noise", actuation_noise),
                      ("observation_noise", observation_noise)):
            if not (np.isfinite(v) and v >= 0):
                raise UserError(f"must be a finite number >= 0, got {v}", source=f"--{nm.replace('_', '-')}")
        self.field = field
        self.position_noise = float(position_noise)
        self.actuation_noise = float(actuation_noise)
        self.observation_noise = float(observation_noise)
        if not (step_length > 0):
            raise UserError(f"must be > 0 (or inf: until the object rests), got {step_length}", source="--step-length")
        self.step_length = float(step_length)
        self.min_force = default_min_force(field.hand) if min_force is None else float(min_force)
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        g = field.grid
        self.x, self.y = g.x, g.y
        self._energy = field.energy()[:, :, :, 0]
        self._forces = np.ascontiguousarray(field.gradient()[:, :, :, 0, :2])
        self._interp = InputInterpolator(field) if self.actuation_noise > 0 else None
        self._pos = np.array([g.x.mean(), g.y.mean()])

    @property
    def position(self) -> np.ndarray:
        """The object's true position (x, y)."""
        return self._pos.copy()

    def reset(self, position) -> None:
        p = np.asarray(position, dtype=float)[:2]
        self._pos = np.array([np.clip(p[0], self.x[0], self.x[-1]), np.clip(p[1], self.y[0], self.y[-1])])

    def observe(self) -> np.ndarray:
        if self.observation_noise > 0:
            return self._pos + self.observation_noise * self.rng.standard_normal(2)
        return self._pos.copy()

    def maps(self, input_index: int):
        """(energy (nx, ny), forces (nx, ny, 2)) of a library input, without noise."""
        return self._energy[input_index], self._forces[input_index]

    def apply(self, input_index: int) -> dict:
        """Command library input ``input_index``; the object settles.  Returns what happened."""
        info = {"input": int(input_index)}
        if self._interp is not None:
            e, w, params = self._interp.perturbed_maps(int(input_index), self.actuation_noise, self.rng)
            info["executed"] = params
        else:
            e, w = self.maps(int(input_index))
        p, n, status = descend(w, self.x, self.y, self._pos, self.min_force, max_travel=self.step_length)
        if self.position_noise > 0:
            p = p + self.position_noise * self.rng.standard_normal(2)
        self.reset(p)
        info.update({"descent_steps": n, "status": _STATUS[status], "position": [float(v) for v in self._pos]})
        return info
