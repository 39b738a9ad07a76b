"""Compact one-line reprs of the planning objects (a notebook prints them whole)."""

from cagekit.planning.graph import build_graph
from cagekit.planning.loop import run_trials
from cagekit.planning.planner import Planner

from .synthetic import conveyor_library


def _check(obj, *names):
    r = repr(obj)
    assert len(r) < 300 and "\n" not in r, r
    assert " at 0x" not in r, r
    for n in names:
        assert n in r, (n, r)
    return r


def test_library_graph_planner_and_experiment_reprs():
    lib = conveyor_library()
    spec = lib.shape.spec
    _check(lib, "t42f", spec, "(9, 9, 1)", "n_inputs=8")
    for edges in ("gradient", "settle"):
        g = build_graph(lib, edges=edges)
        _check(g, f"n_nodes={g.n_nodes}", f"n_edges={g.n_edges}", edges)
        p = Planner(lib, g)
        _check(p, "t42f", spec, f"n_nodes={g.n_nodes}")
    exp = run_trials(lib, 5, seed=1, edges="gradient")
    _check(exp, "t42f", spec, "trials=5")
    _check(exp.trials[0], "reason=")


def test_real_library_repr():
    from cagekit.geometry import circle
    from cagekit.kinematics import load_hand
    from cagekit.planning.library import build_library, library_grid

    hand = load_hand("builtin:t42f")
    lib = build_library(hand, circle(0.15), library_grid(hand, circle(0.15), 6, 4), n=3)
    r = _check(lib, "t42f", "circle:radius=0.15", "library=")
    assert "fingers" in r
