"""Settling experiments: does the object settle where the energy model says (``cagekit validate``)?

For each trial (seeded, the same trials for every friction coefficient):

1. **Input**: uniform in the actuators' ranges (joint set points; a tendon's input in [0, 1]).
2. **Start pose**: uniform among the valid poses of the input's field (:func:`predict.coarse_field`)
   where the commanded fingers touch the object (U* > 0: otherwise nothing moves), jittered within
   its grid cell, with a uniform orientation in the cell for non-circular objects.
3. **Model** (:mod:`cagekit.sim.predict`, for the simulation's contact shape): the force
   w = -grad U at the start, the local minimum reached by descending from the start, whether it
   is distinct, and the global (deepest held) minimum.
4. **Physics**, per friction (:meth:`HandSim.settle`): the object placed, the fingers open and
   commanded to the input while the object is held (``held``, the default: the model's
   assumption that every finger presses on the object when it starts to move) or free
   (``free``), then left to move until it rests (or 8 s).

Measures, all in finger lengths L and in the field's metric (x, y, rho beta; beta compared modulo
the symmetry period, ignored for circles): the *settle error* |rest pose - local minimum| (and
against the global minimum), the *direction cosine* between the first displacement and w, and
*ejections*: the object left the workspace, or it ended touching no finger at a pose where the
hand does not hold it (not :func:`cagekit.energy.basins.held_mask` at the nearest grid pose).

The summary restricts the settle error and direction statistics to trials whose local minimum is
distinct (:func:`predict.is_distinct`; a plateau, such as a loose cage where U = 0 over a region,
predicts no rest point) and the direction cosine to trials where the model predicts motion
(|w| > ``W_MIN`` F0) and the object moved; objects that never moved are counted as ``stuck``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cagekit.geometry.shapes import Shape
from cagekit.kinematics.model import Hand
from cagekit.sim.params import SimParams
from cagekit.sim.scales import finger_length, force_scale
from cagekit.sim.predict import (EnergyProbe, coarse_field, descend, global_minimum, is_distinct,
                                 pose_distance)

__all__ = ["Trial", "SimOutcome", "Experiment", "run_experiment", "sample_trial", "summarize", "W_MIN",
           "percentile_or_none"]

#: Forces below this fraction of F0 predict no motion (no direction to compare).
W_MIN = 0.01


@dataclass
class SimOutcome:
    """One trial at one friction."""

    friction: float
    final: np.ndarray
    rested: bool
    first_direction: np.ndarray
    ejected: bool
    contacts: int
    penetration: float
    settle_error: float
    global_error: float
    cosine: float
    time: float
    path: np.ndarray

    def to_dict(self) -> dict:
        return {"friction": self.friction, "final": _l(self.final), "rested": self.rested,
                "first_direction": _l(self.first_direction), "ejected": self.ejected, "contacts": self.contacts,
                "penetration": self.penetration, "settle_error": _n(self.settle_error),
                "global_error": _n(self.global_error), "cosine": _n(self.cosine), "time": self.time,
                "path": [_l(p) for p in self.path]}


@dataclass
class Trial:
    """One start pose and input, the model's predictions and the simulations."""

    index: int
    setpoint: np.ndarray
    start: np.ndarray
    start_energy: float
    force: np.ndarray
    local_min: np.ndarray
    local_energy: float
    local_path: np.ndarray
    distinct: bool
    global_min: np.ndarray | None
    global_held: bool
    sims: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"index": self.index, "setpoint": _l(self.setpoint), "start": _l(self.start),
                "start_energy": self.start_energy, "force": _l(self.force), "local_min": _l(self.local_min),
                "local_energy": _n(self.local_energy), "local_path": [_l(p) for p in self.local_path],
                "distinct": self.distinct, "global_min": None if self.global_min is None else _l(self.global_min),
                "global_held": self.global_held, "sims": [s.to_dict() for s in self.sims]}


@dataclass
class Experiment:
    """All trials of a run, with what is needed to redraw them."""

    hand: Hand
    shape: Shape
    contact: Shape
    params: SimParams
    frictions: list
    seed: int
    trials: list
    protocol: str = "held"

    def summary(self) -> list[dict]:
        return summarize(self)

    def to_dict(self) -> dict:
        from dataclasses import asdict

        return {"hand": self.hand.to_dict(), "object": self.shape.spec, "contact_object": self.contact.spec,
                "thickness": self.params.thickness, "params": asdict(self.params),
                "finger_length": finger_length(self.hand), "rho": self.contact.radius,
                "frictions": list(self.frictions), "seed": self.seed, "protocol": self.protocol,
                "summary": self.summary(), "trials": [t.to_dict() for t in self.trials]}


def _n(v):
    return None if v is None or not np.isfinite(v) else float(v)


def _l(a):
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, dtype=float).reshape(-1)]


def sample_trial(hand: Hand, contact: Shape, rng: np.random.Generator, max_tries: int = 200):
    """A random input and a valid start pose where the commanded fingers touch the object.

    Returns ``(setpoint, start, field)`` (the field: :func:`predict.coarse_field` of the input).
    """
    lo, hi = hand.lo, hand.hi
    tol = 1e-6 * hand.u_max
    for _ in range(max_tries):
        sp = lo + rng.uniform(0.0, 1.0, hand.n_actuators) * (hi - lo)
        fld, idx = coarse_field(hand, contact, sp)
        E = fld.energy(idx)[0]
        cand = np.argwhere(fld.valid & (np.nan_to_num(E, nan=0.0) > tol))
        if not len(cand):
            continue
        probe = EnergyProbe(hand, contact, sp)
        g = fld.grid
        dx = g.x[1] - g.x[0]
        dy = g.y[1] - g.y[0]
        db = (contact.period / len(g.beta)) if (contact.rotational and len(g.beta) > 1) else 0.0
        for _ in range(20):
            ix, iy, ib = cand[int(rng.integers(len(cand)))]
            pose = np.array([g.x[ix] + rng.uniform(-0.5, 0.5) * dx, g.y[iy] + rng.uniform(-0.5, 0.5) * dy,
                             g.beta[ib] + rng.uniform(-0.5, 0.5) * db])
            e = probe.energy(pose[None, :])[0]
            if np.isfinite(e) and e > tol:
                return sp, pose, fld
        return sp, np.array([g.x[ix], g.y[iy], g.beta[ib]]), fld
    raise RuntimeError("no input found whose fingers touch the object at a valid pose")


def _held_at(fld, idx: int, pose) -> bool:
    from cagekit.energy.basins import held_mask

    g = fld.grid
    if not (g.x[0] - 1e-9 <= pose[0] <= g.x[-1] + 1e-9 and pose[1] <= g.y[-1] + 1e-9):
        return False
    ix = int(np.argmin(np.abs(g.x - pose[0])))
    iy = int(np.argmin(np.abs(g.y - pose[1])))
    if len(g.beta) > 1:
        per = fld.shape.period
        ib = int(np.argmin(np.abs(np.mod(g.beta - pose[2] + per / 2, per) - per / 2)))
    else:
        ib = 0
    return bool(held_mask(fld, idx)[ix, iy, ib])


def run_experiment(hand: Hand, shape: Shape, frictions=(0.0, 0.2, 0.5, 1.0), trials: int = 40, seed: int = 0,
                   params: SimParams | None = None, progress: bool = False, max_time: float = 8.0,
                   path_points: int = 60, protocol: str = "held") -> Experiment:
    """Run the settling experiments (module docstring); the same trials for every friction.

    ``protocol`` is how the fingers start (:mod:`cagekit.sim.engine`): ``held`` (default) closes
    them on the held object before releasing it, ``free`` lets them sweep in and push it.
    """
    if protocol not in ("held", "free"):
        raise ValueError(f"unknown protocol {protocol!r}; allowed: held, free")
    from cagekit.progress import progress_bar
    from cagekit.sim.engine import HandSim

    params = SimParams() if params is None else params
    L = finger_length(hand)
    F0 = force_scale(hand)
    rng = np.random.default_rng(seed)
    sims = {float(mu): HandSim(hand, shape, params.with_friction(mu)) for mu in frictions}
    contact = next(iter(sims.values())).contact
    rho, period = contact.radius, contact.period
    out = []
    with progress_bar(disable=not progress) as bar:
        task = bar.add_task(f"validate {hand.name}", total=trials)
        for t in range(trials):
            sp, start, fld = sample_trial(hand, contact, rng)
            probe = EnergyProbe(hand, contact, sp)
            e0 = float(probe.energy(start[None, :])[0])
            w = probe.force(start, h=0.002 * L)
            loc = descend(probe, start, L)
            distinct = is_distinct(probe, loc.pose, loc.energy, L)
            glob, held = global_minimum(probe, fld, 0, L)
            trial = Trial(t, sp, start, e0, w, loc.pose, loc.energy, loc.path, distinct,
                          None if glob is None else glob.pose, held)
            wn = float(np.linalg.norm(w))
            for mu, sim in sims.items():
                r = sim.settle(start, sp, protocol=protocol, max_time=max_time)
                final = r.final
                err = float(pose_distance(final, loc.pose, rho, period)) / L
                gerr = math.nan if glob is None else float(pose_distance(final, glob.pose, rho, period)) / L
                cos = math.nan
                if wn > W_MIN * F0 and np.all(np.isfinite(r.first_direction)):
                    cos = float(np.dot(r.first_direction, w) / wn)
                ejected = bool(r.left or (r.contacts == 0 and not _held_at(fld, 0, final)))
                step = max(1, len(r.poses) // path_points)
                path = np.vstack([r.poses[::step], r.poses[-1:]])
                trial.sims.append(SimOutcome(mu, final, r.rested, r.first_direction, ejected, r.contacts,
                                             r.penetration, err, gerr, cos, float(r.times[-1]), path))
            out.append(trial)
            bar.advance(task)
    return Experiment(hand, shape, contact, params, [float(m) for m in frictions], seed, out, protocol)


def percentile_or_none(v, q):
    """The ``q`` th percentile of the finite values of ``v`` (None and NaN skipped); None when none."""
    v = np.asarray([x for x in v if x is not None and np.isfinite(x)], dtype=float)
    return None if not len(v) else float(np.percentile(v, q))


def summarize(exp: Experiment) -> list[dict]:
    """One entry per friction (see the module docstring for which trials enter which statistic)."""
    F0 = force_scale(exp.hand)
    out = []
    for k, mu in enumerate(exp.frictions):
        rows = [(t, t.sims[k]) for t in exp.trials]
        dist = [(t, s) for t, s in rows if t.distinct]
        moving = [(t, s) for t, s in dist if np.linalg.norm(t.force) > W_MIN * F0]
        out.append({
            "friction": mu,
            "trials": len(rows),
            "settle_error_median": percentile_or_none([s.settle_error for _, s in dist], 50),
            "settle_error_p90": percentile_or_none([s.settle_error for _, s in dist], 90),
            "direction_cosine_median": percentile_or_none([s.cosine for _, s in moving], 50),
            "ejected": int(sum(s.ejected for _, s in rows)),
            "distinct": len(dist),
            "direction_trials": int(sum(np.isfinite(s.cosine) for _, s in moving)),
            "stuck": int(sum(not np.isfinite(s.cosine) for _, s in moving)),
            "settle_error_global_median": percentile_or_none([s.global_error for _, s in dist], 50),
            "settle_error_median_all": percentile_or_none([s.settle_error for _, s in rows], 50),
            "direction_cosine_median_all": percentile_or_none([s.cosine for _, s in rows], 50),
            "ejected_distinct": int(sum(s.ejected for _, s in dist)),
            "rested": int(sum(s.rested for _, s in rows)),
            "max_penetration": float(max(s.penetration for _, s in rows)) if rows else None,
        })
    return out
