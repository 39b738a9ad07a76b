"""`cagekit metric --tol`: the per-pose refined scores with error estimates (issue 17), a thin front of
:func:`cagekit.metrics.adaptive.refined_scores`; accuracy against fine uniform grids is tested in
tests/metrics/test_adaptive.py."""

from __future__ import annotations

import json

import pytest

from cagekit.cli.main import main

ARGS = ["metric", "builtin:t42f", "--object", "circle:radius=0.15", "--nx", "6", "--ny", "4"]


def test_tol_json_reports_the_refined_scores_and_their_errors(capsys):
    from cagekit.energy.field import PoseGrid
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand
    from cagekit.metrics.adaptive import refined_scores

    assert main([*ARGS, "--tol", "0.02", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    o = out["objects"][0]
    hand, shape = load_hand("builtin:t42f"), parse_object("circle:radius=0.15")
    ref = refined_scores(hand, shape, PoseGrid.default(hand, shape, 6, 4, 6), tol=0.02)
    # The CLI is the API's numbers, one object: H = H_O, H_err = H_O_err.
    assert out["H"] == o["H_O"] == pytest.approx(ref.H_O, rel=1e-12)
    assert out["H_err"] == o["H_O_err"] == pytest.approx(ref.H_O_err, rel=1e-12)
    assert out["converged"] and o["converged"]
    # Converged to the tolerance: the estimate is a small fraction of the score (measured 0.53%).
    assert 0 < out["H_err"] <= 0.02 * out["H"]
    # Refinement only adds inputs: at least the uniform start's score (measured 0.01168 against its start).
    assert out["H"] >= o["uniform"]["H_O"]


def test_tol_table_and_bad_values(capsys):
    assert main([*ARGS, "--tol", "0.05"]) == 0
    text = capsys.readouterr().out
    assert "H = " in text and "+-" in text and "converged" in text
    for bad in ("0", "1", "-0.1", "nan"):
        assert main([*ARGS, "--tol", bad]) == 2
        err = capsys.readouterr().err
        assert "--tol" in err and "between 0 and 1" in err and "Traceback" not in err


@pytest.mark.parametrize("argv, dest", [(["metric", "builtin:t42f", "--object", "circle:radius=0.15", "--tol"], "tol"),
                                        (["sweep", "planar", "--out", "s.sqlite", "--tol"], "tol"),
                                        (["sweep", "planar", "--out", "s.sqlite", "--refine-tol"], "refine_tol")])
def test_tol_given_without_a_value_is_the_issues_default_of_one_percent(argv, dest):
    from cagekit.cli.main import build_parser

    assert getattr(build_parser().parse_args(argv), dest) == 0.01
    assert getattr(build_parser().parse_args(argv + ["0.05"]), dest) == 0.05
    assert getattr(build_parser().parse_args(argv[:-1]), dest) is None  # not given: off


def test_metric_engine_polish_gives_the_reference_solvers_scores(capsys):
    """``cagekit metric --engine polish``: the uniform scores of polished energies, the same as the reference
    solver's field gives (its energies within 1e-8 U_max: tests/energy/test_field_api.py) to 1e-6 relative."""
    argv = ["metric", "builtin:t42f", "--object", "circle:radius=0.2", "--nx", "5", "--ny", "4", "--nbeta", "1",
            "--per-joint", "3", "--json"]
    got = {}
    for engine in ("fast", "polish", "reference"):
        assert main(argv + ["--engine", engine]) == 0
        got[engine] = json.loads(capsys.readouterr().out)
        assert got[engine]["engine"] == engine
    ref, pol = got["reference"], got["polish"]
    assert ref["M_avg"] > 0
    for key in ("H", "M_avg"):
        assert pol[key] == pytest.approx(ref[key], rel=1e-6, abs=1e-12)
    # not vacuous: the fast engine's H is off by 5e-5 relative here (measured), the polish's by 5e-9
    assert abs(got["fast"]["H"] - ref["H"]) > 100 * abs(pol["H"] - ref["H"])


@pytest.mark.parametrize("extra", [["--engine", "polish", "--tol", "0.05"]])
def test_metric_engine_with_tol_exits_2(capsys, extra):
    rc = main(["metric", "builtin:t42f", "--object", "circle:radius=0.2", "--nx", "5", "--ny", "4", *extra])
    err = capsys.readouterr().err
    assert rc == 2 and "--engine" in err and "Traceback" not in err
