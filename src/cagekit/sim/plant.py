"""The ``mujoco`` plant of closed-loop planning (``cagekit plan run --plant mujoco``).

It offers the plant interface of :mod:`cagekit.planning.plant`::

    plant = MujocoPlant(field, friction=0.2, seed=rng)   # what make_plant("mujoco", field, ...) builds
    plant.reset(position)        # place the object (x, y[, beta]); the fingers open
    plant.observe() -> (2,)      # its position, plus optional Gaussian sensor noise
    plant.apply(input) -> dict   # command library input ``input`` and simulate until it rests
    plant.position -> (2,)       # the true position

and, for use outside the planner, a stateless step::

    plant = MujocoPlant(hand, shape, friction=0.2)
    new_pose = plant.step(pose, hand_input)   # (x, y, beta) -> (x, y, beta)

The plant keeps its physical state between :meth:`apply` calls, as a real hand does: the first
command after :meth:`reset` closes the fingers on the held object and releases it (the ``held``
protocol of :mod:`cagekit.sim.engine`); each later command ramps the servos from the current
command to the new one with the object free.  :meth:`step` always starts afresh (open fingers,
held closing, release).

The library field describes the object as the energy model sees it, with zero-thickness links.
The simulation's links are capsules of radius r, so a circle of radius R is simulated with radius
R - r and the contacts are those of the library exactly; other shapes are simulated as they are
and their contacts are those of the shape inflated by r (r = thickness / 2, 0.01 finger lengths
by default).
"""

from __future__ import annotations

import numpy as np

from cagekit.errors import UserError
from cagekit.geometry.shapes import Shape, circle
from cagekit.kinematics.model import Hand
from cagekit.sim.params import SimParams
from cagekit.sim.scales import finger_length

__all__ = ["MujocoPlant"]

#: Options of the model plant that have no meaning here (the physics decides where the object rests).
_IGNORED = {"min_force", "step_length"}


def _sim_shape(shape: Shape, radius: float) -> Shape:
    """The object to simulate so that its contact shape with links of ``radius`` is ``shape``
    (exact for circles; other shapes unchanged, see the module docstring)."""
    if shape.kind == "circle" and len(shape.discs) == 1 and not shape.polys and shape.discs[0][2] > radius:
        return circle(shape.discs[0][2] - radius)
    return shape


class MujocoPlant:
    """A MuJoCo physics plant (see the module docstring).

    Parameters
    ----------
    source : EnergyField or Hand
        The planning library (its hand, object and inputs), or a hand (then give ``shape``).
    shape : Shape, optional
        The object, with a hand.
    friction : float
        Coulomb friction of the object's contacts.
    params : SimParams, optional
        Other physical parameters (``friction`` overrides theirs).
    observation_noise : float
        Standard deviation of the position measurement (length units).
    actuation_noise : float
        Standard deviation of the executed set point, as a fraction of each actuator's range.
    position_noise : float
        Must be 0: the physics decides where the object rests.
    max_time : float
        Simulated seconds per command before giving up on rest.
    seed : int or numpy Generator, optional
    """

    name = "mujoco"

    def __init__(self, source, shape: Shape | None = None, *, friction: float = 0.2, params: SimParams | None = None,
                 observation_noise: float = 0.0, actuation_noise: float = 0.0, position_noise: float = 0.0,
                 max_time: float = 8.0, seed=None, **options):
        from cagekit.sim.engine import HandSim

        unknown = sorted(set(options) - _IGNORED)
        if unknown:
            raise UserError(f"unknown option(s) {', '.join(unknown)} for the mujoco plant; allowed: friction, "
                            "observation_noise, actuation_noise, max_time, seed", source="--plant")
        if position_noise:
            raise UserError("the mujoco plant has no position noise (the physics decides where the object rests); "
                            "use observation or actuation noise", source="--position-noise")
        for nm, v in (("friction", friction), ("observation_noise", observation_noise),
                      ("actuation_noise", actuation_noise)):
            if not (np.isfinite(v) and v >= 0):
                raise UserError(f"must be a finite number >= 0, got {v}", source=f"--{nm.replace('_', '-')}")
        if isinstance(source, Hand):
            if shape is None:
                raise ValueError("give the object shape with a hand")
            self.field, hand = None, source
        else:
            self.field, hand, shape = source, source.hand, source.shape
        self.hand, self.shape = hand, shape
        p = (SimParams() if params is None else params).with_friction(friction)
        r = 0.5 * p.thickness * finger_length(hand)
        self.sim = HandSim(hand, _sim_shape(shape, r), p)
        self.observation_noise = float(observation_noise)
        self.actuation_noise = float(actuation_noise)
        self.max_time = float(max_time)
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self._fresh = True
        self._pose = np.zeros(3)
        if self.field is not None:
            g = self.field.grid
            self.reset((float(np.mean(g.x)), float(np.mean(g.y))))

    # --- the planner's interface -----------------------------------------------------------------
    @property
    def position(self) -> np.ndarray:
        """The object's true position (x, y)."""
        return self._pose[:2].copy()

    @property
    def pose(self) -> np.ndarray:
        """The object's true pose (x, y, beta)."""
        return self._pose.copy()

    def reset(self, position) -> None:
        """Place the object at ``position`` (x, y[, beta]) with the fingers open."""
        p = np.asarray(position, dtype=float).reshape(-1)
        self._pose = np.array([p[0], p[1], p[2] if len(p) > 2 else 0.0])
        self.sim.place(self._pose)
        self._fresh = True

    def observe(self) -> np.ndarray:
        if self.observation_noise > 0:
            return self._pose[:2] + self.observation_noise * self.rng.standard_normal(2)
        return self._pose[:2].copy()

    def apply(self, input_index: int) -> dict:
        """Command library input ``input_index`` and simulate until the object rests."""
        if self.field is None:
            raise ValueError("apply() needs a library field; use step(pose, hand_input) with a hand")
        sp = self._executed(self.field.inputs[int(input_index)])
        if self._fresh:
            self.sim.close(sp)
            r = self.sim.release(max_time=self.max_time)
        else:
            r = self.sim.release(max_time=self.max_time, ramp_to=sp)
        self._fresh = False
        self._pose = r.final.copy()
        status = "left" if r.left else ("rest" if r.rested else "time_limit")
        return {"input": int(input_index), "executed": [float(v) for v in sp], "status": status,
                "position": [float(v) for v in self._pose[:2]], "beta": float(self._pose[2]),
                "sim_time": float(r.times[-1]), "contacts": int(r.contacts)}

    # --- stateless use ---------------------------------------------------------------------------
    def step(self, pose, hand_input) -> np.ndarray:
        """Place the object at ``pose`` with the fingers open, command ``hand_input`` (set points,
        n_actuators) and return the pose (x, y, beta) where the object rests (or is at ``max_time``)."""
        from cagekit.energy.field import check_setpoints

        sp = self._executed(check_setpoints(self.hand, np.asarray(hand_input, dtype=float), source="hand_input"))
        self.reset(pose)
        self.sim.close(sp)
        r = self.sim.release(max_time=self.max_time)
        self._fresh = False
        self._pose = r.final.copy()
        return self.pose

    def _executed(self, setpoint) -> np.ndarray:
        sp = np.asarray(setpoint, dtype=float)
        if self.actuation_noise > 0:
            lo, hi = self.hand.lo, self.hand.hi
            sp = np.clip(sp + self.actuation_noise * (hi - lo) * self.rng.standard_normal(len(sp)), lo, hi)
        return sp
