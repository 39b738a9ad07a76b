"""A planar sweep with refined inputs (``--tol``, issue 17 item 3): errors in the store and the summary, ties."""

from __future__ import annotations

import json

import pytest

from cagekit.cli.main import main
from cagekit.design.planar import PlanarConfig, load_planar_config, score_hand
from cagekit.design.store import read_store
from cagekit.geometry.shapes import parse_object
from cagekit.metrics.adaptive import refined_scores

CONFIG = """topologies: [RR]
p_values: [0.5]
d_values: [0.3, 0.4]
objects: ["circle:radius=0.275"]
nx: 8
ny: 4
nbeta: 1
"""
TOL = 0.05


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    d = tmp_path_factory.mktemp("tol")
    (d / "c.yaml").write_text(CONFIG)
    out = d / "s.sqlite"
    args = ["sweep", "planar", "--config", str(d / "c.yaml"), "--tol", str(TOL), "--out", str(out), "--workers", "1",
            "--no-progress", "--json"]
    return d, out, args


def test_refined_sweep_stores_scores_with_their_errors(swept, capsys):
    d, out, args = swept
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    meta, rows = read_store(out)
    assert len(rows) == 2 and "refine" not in summary  # the uniform refinement stage is replaced
    cfg = load_planar_config(str(d / "c.yaml"), tol=TOL).to_dict()
    for row in rows:
        assert row["extra"]["tol"] == TOL and row["extra"]["H_err"] >= 0.0
        # the stored score is refined_scores' on the study grid, bit for bit
        design = next(x for x in PlanarConfig(topologies=("RR",), p_values=(0.5,), d_values=(0.3, 0.4)).designs()
                      if x.id == row["id"])
        again = score_hand(design.id, design.params(), design.hand(), cfg)
        assert again.score == row["score"] and again.extra["H_err"] == row["extra"]["H_err"]
    from cagekit.design.planar import study_grid

    shape = parse_object("circle:radius=0.275")
    design = next(x for x in PlanarConfig(topologies=("RR",), p_values=(0.5,), d_values=(0.4,)).designs())
    direct = refined_scores(design.hand(), shape, study_grid(shape, 8, 4, 1), tol=TOL, sizes=[(49, 25)] * 2)
    row = next(r for r in rows if r["id"] == design.id)
    assert row["score"] == direct.H_O and row["extra"]["H_err"] == direct.H_O_err
    # the summary: each topology's best with its error, and the designs not ordered against it
    best = summary["best"]
    e = summary["by_topology"]["RR"]
    assert best["H_err"] == e["best_H_err"] and best["tol"] == TOL
    other = next(r for r in rows if r["id"] != e["best_id"])
    b = next(r for r in rows if r["id"] == e["best_id"])
    overlap = other["score"] + other["extra"]["H_err"] >= b["score"] - b["extra"]["H_err"]
    assert e["tied"] == ([other["id"]] if overlap else [])


def test_tol_changes_the_hash_only_when_given():
    base = PlanarConfig()
    assert "tol" not in base.to_dict()  # stores of uniform sweeps keep their hash
    assert PlanarConfig(tol=0.01).to_dict()["tol"] == 0.01


@pytest.mark.parametrize("extra", [["--tol", "0"], ["--tol", "1.5"], ["--tol", "0.01", "--refine-top", "2"]])
def test_bad_tol_exits_2(swept, capsys, extra):
    d, out, _ = swept
    rc = main(["sweep", "planar", "--config", str(d / "c.yaml"), "--out", str(d / "bad.sqlite"), "--no-progress",
               *extra])
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err and ("--tol" in err or "--refine-top" in err)


def test_plot_of_a_refined_sweep_adds_the_ranking(swept, tmp_path, capsys):
    d, out, args = swept
    if not out.exists():
        assert main(args) == 0
    capsys.readouterr()
    assert main(["plot", "sweep", str(out), "--out", str(tmp_path / "s.png")]) == 0
    assert (tmp_path / "s.png").stat().st_size > 0 and (tmp_path / "s_ranking.png").stat().st_size > 0
