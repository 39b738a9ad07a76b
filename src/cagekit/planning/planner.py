"""Receding-horizon planners over a library's graph (docs: The model, Planning).

One re-planning step goes from an observed object position to a goal; the caller executes only
the selected input, observes again and re-plans (:mod:`cagekit.planning.loop`).  Which planner
runs depends on the graph's edge model (:mod:`cagekit.planning.graph`).

**Gradient edges: the dissertation's Algorithm 1.**

1. *Snap*: the ``m`` graph nodes nearest to the observed start and the ``m`` nearest to the goal
   (``scipy.spatial.cKDTree``), each ordered by distance.
2. *Search*: for each start candidate in that order, and for each goal candidate in its order,
   the shortest path (fewest edges, breadth-first search); the first pair with a path wins.  One
   search from a start candidate serves all goal candidates: it visits every node reachable from
   it, so the first goal candidate it reaches, in goal order, is the answer for that start.  When
   the object's own node (the nearest candidate) has no path, the path therefore starts at a
   neighbouring node (:attr:`PlanStep.start_rank` > 0), and the step still heads from the
   *observed* position to that path's first waypoint.
3. *Select*: the input whose generalised force at the *observed* start (interpolated between the
   grid positions) makes the smallest angle with the direction to the first waypoint: the second
   node of the path, or the goal itself when start and goal snap to the same node.  Inputs whose
   force there is below the graph's threshold cannot move the object and are not candidates.

**Settle edges (the default): search with the model's own predictions.**  A settle edge records
where the object comes to rest from a *node*; the object itself rests between nodes, and from an
off-node position the same input can end elsewhere (settling is sensitive to where it starts), so
following edges blindly fails as Algorithm 1 does.  The step therefore checks every step of a plan
by simulating it, from the observed position, with the library's model (the descent of the
``model`` plant, :func:`cagekit.planning.interp.descend`, noise off):

1. *Snap*: as above; the goal's ``m`` candidates define the heuristic, the start's give the
   first inputs to try.
2. *Search*: the cost-to-go of every node, its fewest settle edges to a goal candidate (reverse
   breadth-first search; cached for the goal), guides a best-first search over *simulated*
   positions: it starts at the observed position; the inputs to try from a simulated position are
   the labels of the settle edges of its node (at the start, of its ``m`` start candidates), each
   ranked by steps so far plus ``weight`` times the cost-to-go of the node its edge predicts
   (deeper first among equals); the best-ranked is simulated (one descent), and the position it
   ends at becomes a new search state, ranked by the cost-to-go of the node it really reached.
   The search ends when a simulated position is within ``eta`` of the goal (a plan: the inputs
   along the way, and where each leaves the object), or after ``budget`` descents, or when no
   input is left (no plan).  Each node is expanded once (the first simulated position to reach
   it).  ``weight`` 1 is A*; the default 2 is greedier and finds the long plans of a plant
   observed after a short step within the budget, at the price of plans a little longer than
   the shortest.
3. *Select*: the first input of the plan.  Its outcome is the plan's first predicted position,
   exactly what the ``model`` plant does with the noise off.

With ``previous`` (the last step's plan), a step first re-simulates the rest of that plan from the
newly observed position and keeps it when it still ends within ``eta`` of the goal (noise off it
always does); otherwise it searches afresh.  When the search finds no plan but has simulated first
inputs, :attr:`PlanStep.input` is the one that reached the node of lowest cost-to-go (a best-effort
move, :attr:`PlanStep.path` None): the loop makes it only after the first step, when noise has
taken the object off its plan.

Noise off, the plant is exactly the model the search simulates, so every plan found is executed as
planned; what the edge model then decides is how many goals get a plan, and with noise, how well
re-planning recovers.  ``budget`` bounds the work of one step: 400 descents (each 10-50 us on
the built-in libraries) by default; a step that keeps its plan costs one descent per remaining
input, so in a noise-free run most steps take about 0.1 ms, and the slowest are first steps that
spend the whole budget without finding a plan.
"""

from __future__ import annotations

import math
import numpy as np
from scipy.spatial import cKDTree

from cagekit.energy.field import EnergyField
from cagekit.planning.bfs import bfs_first_goal, bfs_path, reverse_bfs, trace_path
from cagekit.planning.graph import EnergyGraph, build_graph
from cagekit.planning.interp import descent_steps, interp_vectors
from cagekit.planning.settle import node_at, rollout, settle_search
from cagekit.planning.step import PlanStep

__all__ = ["Planner", "PlanStep", "bfs_path", "select_input", "default_eta", "DEFAULT_M", "DEFAULT_BUDGET"]

#: Default number of nearest nodes the start and the goal snap to.
DEFAULT_M = 5

#: Default limit of descents (simulated inputs) in one settle-graph step.
DEFAULT_BUDGET = 400

#: Default weight of the cost-to-go in the settle search's priority (1: A*; 2: greedier, finds
#: long plans within the budget).
DEFAULT_WEIGHT = 2.0


def default_eta(field: EnergyField) -> float:
    """The default success radius: one grid spacing, the larger of the library's x and y spacings
    (the resolution at which the graph can tell positions apart)."""
    g = field.grid
    return float(max(np.max(np.diff(g.x)), np.max(np.diff(g.y))))


def select_input(forces: np.ndarray, direction, min_force: float) -> tuple[int, float]:
    """The input whose force makes the smallest angle with ``direction``.

    Parameters
    ----------
    forces : (n, 2) float
        Generalised force of each input at the current position (NaN where undefined).
    direction : (2,) float
        Desired direction of motion.
    min_force : float
        Forces shorter than this are not candidates.

    Returns
    -------
    index : int
        -1 when no input can move the object (or the direction is zero).
    angle : float
        Angle (rad) between that input's force and the direction (NaN when none).
    """
    d = np.asarray(direction, dtype=float)
    dn = math.hypot(d[0], d[1])
    f = np.asarray(forces, dtype=float)
    mag = np.hypot(f[:, 0], f[:, 1])
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(mag) & (mag >= min_force)
    if dn == 0.0 or not ok.any():
        return -1, math.nan
    cos = np.full(len(f), -np.inf)
    cos[ok] = (f[ok] @ d) / (mag[ok] * dn)
    i = int(np.argmax(cos))
    return i, float(math.acos(min(1.0, max(-1.0, cos[i]))))


def _angle(f, d) -> float:
    fn, dn = float(np.hypot(*f)), float(np.hypot(*d))
    if not (fn > 0 and dn > 0) or not np.all(np.isfinite(f)):
        return math.nan
    return float(math.acos(min(1.0, max(-1.0, float(f @ d) / (fn * dn)))))


class Planner:
    """Snap, search and select over a library's graph (module docstring).

    Parameters
    ----------
    field : EnergyField
        The library (one orientation).
    graph : EnergyGraph, optional
        Default :func:`build_graph` of ``field`` (settle edges).
    m : int
        Nearest nodes the start and the goal snap to.
    eta : float, optional
        Success radius around the goal (settle edges: where a plan may end); default
        :func:`default_eta`.  :meth:`step` can override it.
    budget : int
        Settle edges: most descents (simulated inputs) per step.
    """

    def __init__(self, field: EnergyField, graph: EnergyGraph | None = None, *, m: int = DEFAULT_M,
                 eta: float | None = None, budget: int = DEFAULT_BUDGET, weight: float = DEFAULT_WEIGHT):
        if m < 1:
            raise ValueError(f"m must be at least 1, got {m}")
        if budget < 1:
            raise ValueError(f"budget must be at least 1, got {budget}")
        self.field = field
        self.graph = build_graph(field) if graph is None else graph
        if self.graph.n_nodes == 0:
            raise ValueError("the graph has no nodes")
        self.m = int(min(m, self.graph.n_nodes))
        self.eta = default_eta(field) if eta is None else float(eta)
        self.budget = int(budget)
        if not weight >= 1:
            raise ValueError(f"weight must be >= 1, got {weight}")
        self.weight = float(weight)
        self.kind = self.graph.kind
        self.tree = cKDTree(self.graph.positions)
        self.forces = np.ascontiguousarray(field.gradient()[:, :, :, 0, :2])
        adj = self.graph.adjacency
        n = self.graph.n_nodes
        self._indptr = adj.indptr.astype(np.int64)
        self._indices = adj.indices.astype(np.int64)
        self._parent = np.empty(n, dtype=np.int64)
        self._queue = np.empty(n, dtype=np.int64)
        if self.kind == "settle":
            g = self.graph
            at = adj.T.tocsr()
            at.sort_indices()
            self._indptr_t = at.indptr.astype(np.int64)
            self._indices_t = at.indices.astype(np.int64)
            self._out_ptr = g.out_ptr
            self._e_dst = np.ascontiguousarray(g.dst, dtype=np.int64)
            self._e_lab = np.ascontiguousarray(g.label, dtype=np.int64)
            self._x = np.ascontiguousarray(g.x, dtype=float)
            self._y = np.ascontiguousarray(g.y, dtype=float)
            self._node_of = np.ascontiguousarray(g.node_of, dtype=np.int64)
            self._step0, self._step_min = descent_steps(g.x, g.y)
            cap_s = self.budget + 1
            # Proposals: the start candidates' edges, each expanded state's edges, each state itself.
            cap_p = (self.budget + 1 + self.m) * max(field.n_inputs, 1) + self.budget + 1
            self._sx, self._sy = np.empty(cap_s), np.empty(cap_s)
            self._s_parent, self._s_label, self._s_depth = (np.empty(cap_s, dtype=np.int64) for _ in range(3))
            self._p_state, self._p_label, self._p_child, self._p_depth = (np.empty(cap_p, dtype=np.int64)
                                                                          for _ in range(4))
            self._hf = np.empty(cap_p)
            self._hs, self._hp = np.empty(cap_p, dtype=np.int64), np.empty(cap_p, dtype=np.int64)
            self._closed = np.zeros(n, dtype=np.bool_)
            self._lab_seen = np.zeros(field.n_inputs, dtype=np.bool_)
            self._cost = np.empty(n)
            self._cost_key = None

    def __repr__(self) -> str:
        f = self.field
        return (f"Planner(hand={f.hand.name!r}, object={f.shape.spec!r}, kind={self.kind!r}, "
                f"n_nodes={self.graph.n_nodes}, n_edges={self.graph.n_edges}, n_inputs={f.n_inputs}, "
                f"m={self.m}, eta={self.eta:.4g}, budget={self.budget})")

    # --- the three parts of a step --------------------------------------------------------------
    def snap(self, p) -> np.ndarray:
        """The ``m`` nodes nearest to ``p`` (x, y), nearest first: (m,) int."""
        _, idx = self.tree.query(np.asarray(p, dtype=float)[:2], k=self.m)
        return np.atleast_1d(idx).astype(np.int64)

    def search(self, start_nodes, goal_nodes) -> np.ndarray | None:
        """Shortest path of the first (start, goal) candidate pair that has one, or None."""
        return self._search(start_nodes, goal_nodes)[0]

    def _search(self, start_nodes, goal_nodes):
        goals = np.asarray(goal_nodes, dtype=np.int64)
        for rank, s in enumerate(np.asarray(start_nodes, dtype=np.int64)):
            r = bfs_first_goal(self._indptr, self._indices, int(s), goals, self._parent, self._queue)
            if r >= 0:
                return trace_path(self._parent, int(goals[r])), rank
        return None, -1

    def cost_to_go(self, goal_nodes) -> np.ndarray:
        """(N,) fewest edges from every node to any of ``goal_nodes`` (inf: none reachable)."""
        key = tuple(int(v) for v in goal_nodes)
        if key != self._cost_key:
            reverse_bfs(self._indptr_t, self._indices_t, np.asarray(goal_nodes, dtype=np.int64), self._cost,
                        self._queue)
            self._cost_key = key
        return self._cost

    def forces_at(self, p) -> np.ndarray:
        """(n_inputs, 2) generalised force of every input at position ``p`` (interpolated)."""
        g = self.graph
        return interp_vectors(self.forces, g.x, g.y, p)

    def select(self, observed, waypoint, allowed=None) -> tuple[int, np.ndarray, float]:
        """(input, its force (2,), angle) best matching the direction observed -> waypoint.

        ``allowed`` restricts the candidates (input indices); when none of them can move the
        object at ``observed``, every input is a candidate.
        """
        f = self.forces_at(observed)
        d = np.asarray(waypoint, float) - np.asarray(observed, float)
        i = -1
        if allowed is not None and len(allowed):
            j, ang = select_input(f[allowed], d, self.graph.min_force)
            i = int(allowed[j]) if j >= 0 else -1
        if i < 0:
            i, ang = select_input(f, d, self.graph.min_force)
        return i, (f[i] if i >= 0 else np.full(2, np.nan)), ang

    def simulate(self, observed, inputs) -> np.ndarray | None:
        """Where the model (noise off) leaves the object after each of ``inputs`` in turn, from
        ``observed``: (K, 2), or None when a step does not come to a stop (the object is ejected)."""
        labels = np.ascontiguousarray(inputs, dtype=np.int64)
        out = np.empty((len(labels), 2))
        g = self.graph
        step0, step_min = descent_steps(g.x, g.y)
        ok = rollout(self.forces, np.asarray(g.x, float), np.asarray(g.y, float), g.min_force, step0, step_min,
                     g.step_length, float(observed[0]), float(observed[1]), labels, out)
        return out if ok else None

    # --- one whole step ---------------------------------------------------------------------------
    def step(self, observed, goal, goal_nodes=None, *, eta: float | None = None,
             previous: PlanStep | None = None) -> PlanStep:
        """Snap, search and select from ``observed`` toward ``goal`` (positions x, y).

        ``goal_nodes`` can pass the goal's snapped candidates, which do not change between steps;
        ``eta`` overrides the planner's success radius; ``previous`` is the last step's plan
        (settle edges: kept when it still reaches the goal).
        """
        obs = np.asarray(observed, dtype=float)[:2]
        goal = np.asarray(goal, dtype=float)[:2]
        sn = self.snap(obs)
        gn = self.snap(goal) if goal_nodes is None else np.asarray(goal_nodes, dtype=np.int64)
        if self.kind == "settle":
            return self._settle_step(obs, goal, sn, gn, self.eta if eta is None else float(eta), previous)
        path, rank = self._search(sn, gn)
        if path is None:
            return PlanStep(obs, goal, sn, gn, None, None, -1, np.full(2, np.nan), math.nan, start_rank=-1)
        wp = self.graph.positions[path[1]] if len(path) > 1 else goal
        i, f, ang = self.select(obs, wp)
        return PlanStep(obs, goal, sn, gn, path, np.array(wp, dtype=float), i, f, ang, start_rank=rank,
                        inputs=np.array([i] if i >= 0 else [], dtype=np.int64))

    def _plan_step(self, obs, goal, sn, gn, inputs, predicted, rank, reused, descents) -> PlanStep:
        nodes = [int(sn[0])] + [int(node_at(self._node_of, self._x, self._y, p[0], p[1])) for p in predicted]
        i = int(inputs[0])
        f = self.forces_at(obs)[i]
        wp = np.array(predicted[0], dtype=float)
        return PlanStep(obs, goal, sn, gn, np.array(nodes, dtype=np.int64), wp, i, f, _angle(f, wp - obs),
                        kind="settle", start_rank=rank, inputs=np.asarray(inputs, dtype=np.int64),
                        predicted=np.asarray(predicted, dtype=float), reused=reused, descents=descents)

    def _settle_step(self, obs, goal, sn, gn, eta, previous) -> PlanStep:
        g = self.graph
        descents = 0
        if previous is not None and previous.kind == "settle" and previous.inputs is not None \
                and previous.path is not None and len(previous.inputs) > 1:
            rest = previous.inputs[1:]
            pred = self.simulate(obs, rest)
            descents += len(rest)
            if pred is not None and math.hypot(*(pred[-1] - goal)) <= eta:
                return self._plan_step(obs, goal, sn, gn, rest, pred, previous.start_rank, True, descents)
        cost = self.cost_to_go(gn)
        # First inputs to try: the labels of the start candidates' edges, nearest candidate first
        # (each label once).
        op = self._out_ptr
        root_e = np.concatenate([np.arange(op[s], op[s + 1]) for s in sn]) if len(sn) else np.zeros(0, np.int64)
        root_rank = np.concatenate([np.full(op[s + 1] - op[s], r) for r, s in enumerate(sn)])
        root_lab = self._e_lab[root_e]
        root_dst = self._e_dst[root_e]
        self._lab_seen[:] = False
        found, n_states, d, best = settle_search(
            self.forces, self._x, self._y, g.min_force, self._step0, self._step_min, g.step_length,
            self._node_of, self._out_ptr, self._e_dst, self._e_lab, cost, root_lab, root_dst, obs[0], obs[1],
            goal[0], goal[1], eta, self.budget, self.weight, self._sx, self._sy, self._s_parent, self._s_label,
            self._s_depth,
            self._p_state, self._p_label, self._p_child, self._p_depth, self._hf, self._hs, self._hp,
            self._closed, self._lab_seen)
        descents += int(d)
        if found < 0:
            i = int(self._s_label[best]) if best >= 0 else -1
            f = self.forces_at(obs)[i] if i >= 0 else np.full(2, np.nan)
            wp = np.array([self._sx[best], self._sy[best]]) if best >= 0 else None
            return PlanStep(obs, goal, sn, gn, None, wp, i, f, _angle(f, wp - obs) if wp is not None else math.nan,
                            kind="settle", start_rank=-1, inputs=np.array([i] if i >= 0 else [], dtype=np.int64),
                            predicted=None if wp is None else wp[None], descents=descents)
        labels, pred = [], []
        k = found
        while k > 0:
            labels.append(int(self._s_label[k]))
            pred.append((self._sx[k], self._sy[k]))
            k = int(self._s_parent[k])
        labels, pred = labels[::-1], np.array(pred[::-1])
        first = labels[0]
        ranks = root_rank[root_lab == first]
        return self._plan_step(obs, goal, sn, gn, labels, pred, int(ranks.min()) if len(ranks) else 0, False,
                               descents)
