"""The closed loop (receding horizon) and goal-reaching experiments (docs: The model, Planning).

:func:`run_closed_loop` observes the object, stops with success when the observation is within
``eta`` of the goal, otherwise re-plans (:meth:`Planner.step`, given the last step's plan),
executes only the selected input on the plant, and repeats.  It fails when the first step finds no
path (or no input can move the object toward it), when the plant pushes the object out of the hand,
or after ``max_iter`` executed steps.  After the first step, a settle-graph planner that finds no
plan (noise has taken the object off its plan) makes its best-effort move instead of giving up;
with nothing to try it fails with ``no_path``.

:func:`run_trials` draws start and goal positions at random among the graph nodes (seeded; farther
apart than ``eta``, so that no trial is won before it starts) and runs one loop per pair.  Like the
dissertation it reports how many goals had a path at the start and the success rate among those.
A goal "has a path" when the first step finds one *from the object's own position*
(:attr:`PlanStep.has_path`): with gradient edges, a path from the start node itself.  When the
start node has none but a neighbouring start candidate has, Algorithm 1 plans from that
neighbour and moves the object toward its first waypoint anyway; such trials are run, but neither
counted among the goals with a path nor in the success rate (:meth:`Experiment.neighbour_starts`
counts them).  With settle edges every plan is simulated from the object's position, so a plan
found through a neighbour's edges is a path from the start; a goal has a path when the search
finds a plan within its budget (:data:`cagekit.planning.planner.DEFAULT_BUDGET` descents).

Defaults where the dissertation gives no number: ``eta`` is one grid spacing (the larger of the x
and y spacings: the resolution at which the graph can tell positions apart) and ``max_iter`` 50.

The ``model`` plant moves the object until it rests (or ``step_length`` along its path), and with
the noise off it does exactly what the settle planner simulates: every goal it finds a plan for
is reached.  Algorithm 1 on gradient edges assumes one grid step per input and picks the input by
direction alone; settling carries the object far past the waypoint, often where no path leads on,
and it reaches a few per cent of the goals it has a path to (``benchmarks/bench_planning.py``
measures both edge models, with and without noise).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from cagekit.energy.field import EnergyField
from cagekit.planning.graph import DEFAULT_EDGES, build_graph
from cagekit.planning.planner import DEFAULT_M, Planner, default_eta
from cagekit.planning.step import PlanStep

__all__ = ["StepRecord", "Trial", "Experiment", "run_closed_loop", "run_trials", "default_eta",
           "DEFAULT_MAX_ITER"]

DEFAULT_MAX_ITER = 50


@dataclass(frozen=True, eq=False)
class StepRecord:
    """One executed step: the plan, its latency, and the object's true motion."""

    plan: PlanStep
    latency_s: float
    before: np.ndarray
    after: np.ndarray
    info: dict


@dataclass(eq=False)
class Trial:
    """One closed-loop run.

    Attributes
    ----------
    start, goal : (2,) float
    success : bool
        The observation came within ``eta`` of the goal.
    reason : str
        ``reached``, ``no_path``, ``no_input`` (no input's force at the observed position is large
        enough to move the object), ``ejected`` (the plant pushed the object out through the outer
        edge of the library's grid: out of the hand) or ``max_iter``.
    had_path : bool
        The first step found a path from the object's own position (:attr:`PlanStep.has_path`),
        or the start was already within ``eta``.
    start_rank : int
        The start candidate of the first step's path (0: the object's own node; -1: no path).
    steps : list of StepRecord
        The executed steps.
    latencies_s : list of float
        Every re-planning step's time (snap, search, select), the final one without a path too.
    final, final_observed : (2,) float
        True and observed position at the end.
    """

    start: np.ndarray
    goal: np.ndarray
    success: bool = False
    reason: str = ""
    had_path: bool = False
    start_rank: int = -1
    steps: list = field(default_factory=list)
    latencies_s: list = field(default_factory=list)
    final: np.ndarray | None = None
    final_observed: np.ndarray | None = None
    last_plan: PlanStep | None = None
    eta: float = 0.0

    def __repr__(self) -> str:
        return (f"Trial(start={_pt(self.start)}, goal={_pt(self.goal)}, success={self.success}, "
                f"reason={self.reason!r}, n_steps={self.n_steps})")

    @property
    def n_steps(self) -> int:
        """Number of executed steps."""
        return len(self.steps)


def run_closed_loop(planner: Planner, plant, start, goal, *, eta: float, max_iter: int = DEFAULT_MAX_ITER) -> Trial:
    """Drive the object from ``start`` to ``goal`` (positions x, y) on ``plant`` (module docstring)."""
    start = np.asarray(start, dtype=float)[:2]
    goal = np.asarray(goal, dtype=float)[:2]
    plant.reset(start)
    trial = Trial(start, goal, eta=float(eta))
    goal_nodes = planner.snap(goal)
    previous = None
    for it in range(max_iter + 1):
        obs = np.asarray(plant.observe(), dtype=float)
        trial.final_observed = obs
        if math.hypot(*(obs - goal)) <= eta:
            trial.success, trial.reason = True, "reached"
            if it == 0:
                trial.had_path, trial.start_rank = True, 0
            break
        if it == max_iter:
            trial.reason = "max_iter"
            break
        t0 = time.perf_counter()
        step = planner.step(obs, goal, goal_nodes, eta=eta, previous=previous)
        trial.latencies_s.append(time.perf_counter() - t0)
        trial.last_plan = step
        if it == 0:
            trial.had_path = step.has_path
            trial.start_rank = step.start_rank
            if step.path is None:
                trial.reason = "no_path"
                break
        if step.input < 0:
            trial.reason = "no_path" if step.path is None else "no_input"
            break
        before = plant.position
        info = plant.apply(step.input)
        trial.steps.append(StepRecord(step, trial.latencies_s[-1], before, plant.position, info))
        previous = step
        if info.get("status") in ("boundary", "left"):
            # Pushed out through the outer edge of the mapped workspace: the object leaves the hand.
            trial.reason = "ejected"
            break
    trial.final = plant.position
    return trial


@dataclass(eq=False)
class Experiment:
    """Results of :func:`run_trials`.

    Attributes
    ----------
    trials : list of Trial
    eta, max_iter, m
        The loop and planner settings used.
    plant : str
        The plant's name; ``options`` its options.
    hand, object : str
        The library's hand name and object spec ("" when not known).
    """

    trials: list
    eta: float
    max_iter: int
    m: int
    plant: str
    options: dict
    hand: str = ""
    object: str = ""

    def __repr__(self) -> str:
        return (f"Experiment(hand={self.hand!r}, object={self.object!r}, plant={self.plant!r}, "
                f"trials={len(self.trials)}, successes={self.successes()}, reasons={self.reasons()}, "
                f"eta={self.eta:.4g}, m={self.m}, max_iter={self.max_iter})")

    def summary(self) -> dict:
        """``{"trials", "reachable_goals", "success_rate", "median_steps", "step_latency_ms"}``.

        ``success_rate`` is over the trials whose goal had a path (None when none had);
        ``median_steps`` over the successful trials (None when none succeeded); the latency
        percentiles over every re-planning step of every trial.
        """
        reach = [t for t in self.trials if t.had_path]
        ok = [t for t in reach if t.success]
        lat = np.array([v for t in self.trials for v in t.latencies_s]) * 1e3
        return {
            "trials": len(self.trials),
            "reachable_goals": len(reach),
            "success_rate": (len(ok) / len(reach)) if reach else None,
            "median_steps": float(np.median([t.n_steps for t in ok])) if ok else None,
            "step_latency_ms": {"p50": float(np.percentile(lat, 50)) if len(lat) else None,
                                "p95": float(np.percentile(lat, 95)) if len(lat) else None},
        }

    def reasons(self) -> dict:
        """How many trials ended each way (``reached``, ``no_path``, ``max_iter``, ...)."""
        out: dict = {}
        for t in self.trials:
            out[t.reason] = out.get(t.reason, 0) + 1
        return out

    def neighbour_starts(self) -> int:
        """Trials whose first path started at a neighbouring start candidate, not at the start's
        own node (gradient edges; not counted among the goals with a path)."""
        return sum(1 for t in self.trials if not t.had_path and t.start_rank > 0)

    def successes(self) -> int:
        """Trials that reached their goal and had a path (the success rate's numerator)."""
        return sum(1 for t in self.trials if t.had_path and t.success)


def _pt(p) -> str:
    if p is None:
        return "None"
    return "(" + ", ".join(f"{float(v):.4g}" for v in np.ravel(p)) + ")"


def draw_pairs(positions: np.ndarray, n: int, rng: np.random.Generator, min_distance: float = 0.0) -> np.ndarray:
    """(n, 2) start and goal node ids drawn uniformly among the nodes, farther apart than
    ``min_distance`` (pairs already within the success radius would be trivial trials)."""
    positions = np.asarray(positions, dtype=float)
    n_nodes = len(positions)
    out = np.empty((n, 2), dtype=np.int64)
    k = 0
    for _ in range(1000):
        s = rng.integers(0, n_nodes, n)
        g = rng.integers(0, n_nodes, n)
        ok = np.hypot(*(positions[s] - positions[g]).T) > min_distance
        take = min(int(ok.sum()), n - k)
        out[k:k + take] = np.stack([s[ok][:take], g[ok][:take]], axis=1)
        k += take
        if k == n:
            return out
    raise ValueError(f"cannot draw start/goal pairs farther apart than {min_distance:g} among {n_nodes} nodes")


def run_trials(field: EnergyField, n_goals: int, *, seed=None, plant: str = "model", m: int = DEFAULT_M,
               eta: float | None = None, max_iter: int = DEFAULT_MAX_ITER, graph=None, planner=None,
               edges: str = DEFAULT_EDGES, progress: bool = False, **plant_options) -> Experiment:
    """Closed-loop trials between random node pairs of the library's graph.

    Parameters
    ----------
    field : EnergyField
        The library.
    n_goals : int
        Number of trials (one random goal each, from a random start).
    seed : int, optional
        Seeds the start/goal draws and, independently, the plant's noise.
    plant : str
        A name in :data:`cagekit.planning.plant.PLANTS`.
    m, eta, max_iter
        Planner and loop settings (defaults: :data:`DEFAULT_M`, :func:`default_eta`, 50).
    graph, planner : optional
        A graph or a planner to use (default: the ``edges`` graph of ``field``, built with the
        plant's ``step_length`` and ``min_force`` when given, so that settle edges describe the
        plant).
    edges : {"settle", "gradient"}
        Edge model of the graph built when none is given.
    plant_options
        Passed to the plant (e.g. ``position_noise``, ``actuation_noise``, ``observation_noise``,
        ``step_length``).
    """
    from cagekit.planning.plant import make_plant

    ss = np.random.SeedSequence(seed)
    pair_ss, plant_ss = ss.spawn(2)
    if graph is None and planner is None:
        kw = {}
        if plant == "model" and edges == "settle" and plant_options.get("step_length") is not None:
            kw["step_length"] = float(plant_options["step_length"])
        graph = build_graph(field, plant_options.get("min_force"), edges=edges, **kw)
    elif graph is None:
        graph = planner.graph
    eta = default_eta(field) if eta is None else float(eta)
    planner = Planner(field, graph, m=m, eta=eta) if planner is None else planner
    pl = make_plant(plant, field, seed=np.random.default_rng(plant_ss), **plant_options)
    pos = graph.positions
    pairs = draw_pairs(pos, int(n_goals), np.random.default_rng(pair_ss), min_distance=eta)
    it = range(len(pairs))
    if progress:
        from cagekit.progress import track

        it = track(it, description="trials", total=len(pairs))
    trials = [run_closed_loop(planner, pl, pos[pairs[i, 0]], pos[pairs[i, 1]], eta=eta, max_iter=max_iter) for i in it]
    return Experiment(trials, eta, int(max_iter), int(planner.m), plant, dict(plant_options),
                      hand=field.hand.name, object=field.shape.spec)
