"""Settle edges and the settle planner: construction on hand-made fields, the search, plan reuse,
and the acceptance (>= 95 % noise-free success among goals with a path) on real hand libraries."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cagekit.geometry import circle
from cagekit.kinematics import load_hand
from cagekit.planning.graph import DEFAULT_EDGES, build_graph, settle_graph
from cagekit.planning.interp import descend, descend_many
from cagekit.planning.library import build_library, library_grid
from cagekit.planning.loop import default_eta, run_closed_loop, run_trials
from cagekit.planning.plant import ModelPlant
from cagekit.planning.planner import Planner

from .synthetic import bowl_library, conveyor_library, grid

MIN_F = 1e-3


def _forces(lib):
    return lib.gradient()[:, :, :, 0, :2]


def test_default_edge_model_is_settle():
    assert DEFAULT_EDGES == "settle"
    lib = bowl_library([(0.0, 0.6)])
    assert build_graph(lib).kind == "settle" and Planner(lib).kind == "settle"
    assert build_graph(lib, edges="gradient").kind == "gradient"
    from cagekit.errors import UserError

    with pytest.raises(UserError, match="allowed: gradient, settle"):
        build_graph(lib, edges="nope")


def test_settle_edges_of_bowls_go_to_the_bowl_centre():
    # Two bowls, centred on grid points (2, 3) and (6, 5): from every node, map k's edge goes to
    # the node of its centre, and the edge keeps where the object rests (at the centre).
    g = grid(9, 9)
    cells = [(2, 3), (6, 5)]
    lib = bowl_library([(g.x[i], g.y[j]) for i, j in cells], g)
    gr = settle_graph(_forces(lib), lib.valid[:, :, 0], g.x, g.y, MIN_F)
    n = gr.n_nodes
    assert n == 81 and gr.kind == "settle" and gr.rest.shape == (gr.n_edges, 2)
    for k, (i, j) in enumerate(cells):
        sel = gr.label == k
        # Every node but the centre itself (it stays put: no edge).
        assert sel.sum() == n - 1
        assert np.all(gr.dst[sel] == gr.node_of[i, j])
        assert gr.node_of[i, j] not in gr.src[sel]
        np.testing.assert_allclose(gr.rest[sel], np.tile((g.x[i], g.y[j]), (n - 1, 1)), atol=0.02)
    assert gr.dropped == {"stays": 2, "ejected": 0, "leaves": 0, "undefined": 0}
    # Edges ordered by tail node, then input; out_ptr indexes them.
    assert np.all(np.diff(gr.src) >= 0)
    u = gr.node_of[4, 4]
    np.testing.assert_array_equal(gr.label[gr.out_ptr[u]:gr.out_ptr[u + 1]], [0, 1])


def test_settle_edges_are_the_plants_noise_free_outcome():
    g = grid(9, 9)
    lib = bowl_library([(0.03, 0.47), (-0.21, 0.81), (0.33, 0.36)], g)
    gr = build_graph(lib, min_force=MIN_F)
    plant = ModelPlant(lib, min_force=MIN_F)
    for e in range(0, gr.n_edges, 7):
        plant.reset(gr.positions[gr.src[e]])
        plant.apply(int(gr.label[e]))
        np.testing.assert_array_equal(plant.position, gr.rest[e])       # bit for bit
        assert gr.node_of[gr.nearest_cell(plant.position)] == gr.dst[e]


def test_settle_edges_drop_ejected_and_leaving_and_follow_the_step_length():
    lib = conveyor_library()
    g = lib.grid
    w = _forces(lib)
    # Until rest, a uniform conveyor pushes the object out of the grid (or pins it on the palm
    # side, the bottom edge, which it cannot leave: it stays there).
    gr = settle_graph(w, lib.valid[:, :, 0], g.x, g.y, 1.0)
    assert gr.dropped["ejected"] > 0
    for k, d in enumerate([(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0)]):
        assert not np.any(gr.label == k), k                           # every node ejected (or stays)
    # Observed after two grid spacings: each edge is two cells along the conveyor.
    h = float(g.x[1] - g.x[0])
    gr2 = settle_graph(w, lib.valid[:, :, 0], g.x, g.y, 1.0, step_length=2 * h)
    assert gr2.step_length == pytest.approx(2 * h)
    sel = gr2.label == 0                                              # +x
    np.testing.assert_array_equal(gr2.cells[gr2.dst[sel]] - gr2.cells[gr2.src[sel]], np.tile((2, 0), (sel.sum(), 1)))
    assert sel.sum() == (9 - 2) * 9
    # A bowl centred on a cell that is not a node: the object rests outside the workspace.
    bl = bowl_library([(g.x[4], g.y[4])], g)
    nodes = np.ones((9, 9), bool)
    nodes[4, 4] = False
    gr3 = settle_graph(_forces(bl), nodes, g.x, g.y, MIN_F)
    assert gr3.n_edges == 0 and gr3.dropped["leaves"] == 80


def test_descend_many_equals_descend():
    lib = bowl_library([(0.03, 0.47), (-0.21, 0.81)], grid(9, 9))
    w = _forces(lib)
    g = lib.grid
    rng = np.random.default_rng(1)
    starts = np.stack([rng.uniform(g.x[0], g.x[-1], 30), rng.uniform(g.y[0], g.y[-1], 30)], axis=1)
    maps = rng.integers(0, 2, 30)
    p, n, s = descend_many(w, g.x, g.y, starts, maps, MIN_F)
    for k in range(30):
        q, nk, sk = descend(w[maps[k]], g.x, g.y, starts[k], MIN_F)
        np.testing.assert_array_equal(q, p[k])
        assert (nk, sk) == (n[k], s[k])


def _staircase():
    """Conveyors observed after one grid spacing: a settle graph with multi-step plans."""
    lib = conveyor_library()
    h = float(lib.grid.x[1] - lib.grid.x[0])
    return lib, h, build_graph(lib, step_length=h)


def test_settle_planner_finds_and_executes_a_multi_step_plan():
    lib, h, gr = _staircase()
    p = Planner(lib, gr, eta=0.5 * h)
    start, goal = gr.positions[gr.node_of[0, 1]], gr.positions[gr.node_of[5, 1]]
    st = p.step(start, goal)
    assert st.has_path and st.kind == "settle" and not st.reused
    assert list(st.inputs) == [0] * 5                                  # five steps of the +x conveyor
    assert math.hypot(*(st.predicted[-1] - goal)) <= 0.5 * h
    np.testing.assert_allclose(st.waypoint, st.predicted[0])
    np.testing.assert_array_equal(p.simulate(start, st.inputs), st.predicted)
    plant = ModelPlant(lib, step_length=h)
    t = run_closed_loop(p, plant, start, goal, eta=0.5 * h, max_iter=10)
    assert t.success and t.had_path and t.n_steps == 5
    # Noise off, every later step keeps the plan, and the plant does what it predicts.
    assert [s.plan.reused for s in t.steps] == [False, True, True, True, True]
    for s in t.steps:
        np.testing.assert_array_equal(s.after, s.plan.predicted[0])


def test_settle_planner_no_plan_budget_and_eta():
    lib, h, gr = _staircase()
    start, goal = gr.positions[gr.node_of[0, 0]], gr.positions[gr.node_of[6, 6]]
    assert Planner(lib, gr, eta=0.5 * h).step(start, goal).has_path
    # One descent cannot find a six-step plan.
    st = Planner(lib, gr, eta=0.5 * h, budget=1).step(start, goal)
    assert st.path is None and not st.has_path and st.descents == 1
    # Maps pushing right only: nothing reaches a goal on the left.
    X = np.meshgrid(lib.grid.x, lib.grid.y, indexing="ij")[0]
    from .synthetic import library

    right = library(np.stack([10 * (5 - X)] * 2))
    pr = Planner(right, build_graph(right, step_length=h), eta=0.5 * h)
    g2 = pr.graph
    st = pr.step(g2.positions[g2.node_of[5, 4]], g2.positions[g2.node_of[1, 4]])
    assert st.path is None and st.input == -1 and st.descents == 0      # the cost-to-go says so at once
    t = run_closed_loop(pr, ModelPlant(right, step_length=h), g2.positions[g2.node_of[5, 4]],
                        g2.positions[g2.node_of[1, 4]], eta=0.5 * h, max_iter=10)
    assert t.reason == "no_path" and not t.had_path and t.n_steps == 0
    # A plan must end within eta of the goal, not merely at a goal candidate node.
    st = Planner(lib, gr, eta=0.5 * h).step(start + (0.3 * h, 0.0), gr.positions[gr.node_of[3, 0]])
    assert st.has_path and math.hypot(*(st.predicted[-1] - gr.positions[gr.node_of[3, 0]])) <= 0.5 * h


def test_settle_planner_replans_when_the_object_is_off_its_plan():
    lib, h, gr = _staircase()
    p = Planner(lib, gr, eta=0.5 * h)
    start, goal = gr.positions[gr.node_of[0, 0]], gr.positions[gr.node_of[5, 0]]
    first = p.step(start, goal)
    assert len(first.inputs) == 5
    # The object went elsewhere (noise): the rest of the old plan no longer ends at the goal.
    moved = gr.positions[gr.node_of[1, 3]]
    again = p.step(moved, goal, previous=first)
    assert again.has_path and not again.reused
    assert math.hypot(*(again.predicted[-1] - goal)) <= 0.5 * h
    # Where the old plan predicted: kept.
    kept = p.step(first.predicted[0], goal, previous=first)
    assert kept.reused and list(kept.inputs) == list(first.inputs[1:])


@pytest.fixture(scope="module")
def t42f_library():
    hand = load_hand("builtin:t42f")
    shape = circle(0.2)
    return build_library(hand, shape, library_grid(hand, shape, 20, 12), n=10)


def test_acceptance_noise_off_on_a_t42f_library(t42f_library):
    """Issue 7: with the model plant, noise off, >= 95 % success among goals that have a path, on
    a real (engine-computed) library with the default settings (settle edges, m, eta, budget)."""
    lib = t42f_library
    exp = run_trials(lib, 60, seed=0)
    s = exp.summary()
    assert exp.trials[0].last_plan.kind == "settle"
    assert s["reachable_goals"] >= 20                                   # not a vacuous rate
    assert s["success_rate"] >= 0.95
    assert exp.successes() == round(s["success_rate"] * s["reachable_goals"])


def test_acceptance_noise_off_on_the_t42_example_in_metres():
    # The fully actuated T42 in metres (the example's hand until 2026-12; the under-actuated builtin:t42_mm
    # now runs with the dissertation's gradient edges, tests/planning/test_example.py).
    from cagekit.kinematics.handfile import load_hand

    hand = load_hand("builtin:t42f_mm")
    shape = circle(0.022)
    lib = build_library(hand, shape, library_grid(hand, shape, 20, 12), n=10)
    s = run_trials(lib, 60, seed=1).summary()
    assert s["reachable_goals"] >= 15 and s["success_rate"] >= 0.95


def test_moderate_noise_runs_and_is_reproducible(t42f_library):
    lib = t42f_library
    h = default_eta(lib)
    kw = dict(seed=3, position_noise=0.25 * h, observation_noise=0.25 * h, actuation_noise=0.02)
    a, b = run_trials(lib, 20, **kw), run_trials(lib, 20, **kw)
    assert a.summary() | {"step_latency_ms": None} == b.summary() | {"step_latency_ms": None}
    assert 0 <= (a.summary()["success_rate"] or 0) <= 1
