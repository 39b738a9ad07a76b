"""A planar sweep with refined inputs (``--tol``, issue 17 item 3): errors in the store and the summary, ties."""

from __future__ import annotations

import json

import pytest

from cagekit.cli.main import main
from cagekit.design.planar import PlanarConfig, load_planar_config, score_hand
from cagekit.design.store import read_store, read_timings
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


PRUNE_CONFIG = """topologies: [R, RR]
p_values: [0.25, 0.5]
d_values: [0.3, 0.4]
objects: ["circle:radius=0.275"]
nx: 8
ny: 4
nbeta: 1
"""


def test_refinement_stage_refined_to_a_tolerance_prunes_by_the_screening(tmp_path, capsys):
    """``--refine-tol``: the uniform screening keeps each topology's --refine-top best, the stage scores them with
    refined_scores (H_err stored), and the summary states the rule and how many it pruned."""
    from cagekit.design.refine import candidates

    (tmp_path / "c.yaml").write_text(PRUNE_CONFIG)
    out = tmp_path / "s.sqlite"
    rc = main(["sweep", "planar", "--config", str(tmp_path / "c.yaml"), "--refine-top", "1", "--refine-tol",
               str(TOL), "--out", str(out), "--workers", "1", "--no-progress", "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert rc == 0
    _, screened = read_store(out)
    _, refined = read_store(out, "refine_tol")
    assert read_store(out, "refine")[1] == []  # the uniform refinement stage is another stage
    kept = candidates(screened, 1, ties=True)
    r_scores = [x["score"] for x in screened if x["params"]["topology"] == "R"]
    assert len(r_scores) == 2 and r_scores[0] == r_scores[1] == 0.0  # R screens at 0: both tied at the cut
    assert len(screened) == 6 and len(refined) == len(kept) == 3  # R: one design per p (both); RR: 2 p x 2 d
    assert sorted(r["id"] for r in refined) == sorted(i for i, _ in kept)
    r = summary["refine"]
    assert r["tol"] == TOL and r["pruned"] == 3 and r["candidates"] == 3 and "3 of 6 are pruned" in r["rule"]
    assert "every design tied with the 1th" in r["rule"]
    # each refined design's scoring time is stored beside it (not in the results) and summarised by joint count
    times = read_timings(out, "refine_tol")
    assert sorted(times) == sorted(i for i, _ in kept) and all(0.0 < t < 600.0 for t in times.values())
    by = r["seconds_by_joints"]
    assert {k: v["designs"] for k, v in by.items()} == {"1": 2, "2": 1}  # R-p0..., R-p1...; the RR at the cut
    assert by["2"]["median_s"] == by["2"]["max_s"] == round(times[next(i for i, _ in kept if i.startswith("RR"))], 3)
    assert len(read_timings(out)) == 6  # the screening's designs are timed too
    cfg = load_planar_config(str(tmp_path / "c.yaml"), tol=TOL).to_dict()
    designs = {d.id: d for d in load_planar_config(str(tmp_path / "c.yaml")).designs()}
    for row in refined:  # the stage's score is the refined score of the design, bit for bit
        d = designs[row["id"]]
        again = score_hand(d.id, d.params(), d.hand(), cfg)
        assert row["extra"]["tol"] == TOL and again.score == row["score"]
        assert again.extra["H_err"] == row["extra"]["H_err"]
        e = summary["by_topology"][row["params"]["topology"]]
        mine = [x for x in refined if x["params"]["topology"] == row["params"]["topology"]]
        if row["id"] != e["best_id"]:
            assert len(mine) > 1 and row["score"] <= e["best_H"]
            continue
        assert e["best_H"] == row["score"] and e["best_H_err"] == row["extra"]["H_err"]
        if row["params"]["topology"] == "RR":  # top 1 of 4: the best is at the cut, 3 pruned below it
            assert e["best_screen_rank"] == 1 and e["best_at_cut"] is True
        else:  # R: both kept (tied), none pruned, so nothing lies below the cut
            assert e["best_at_cut"] is False
    assert summary["by_topology"]["RR"]["best_H"] > 0.0  # the RR circle is not vacuous
    assert summary["best"]["H_err"] is not None
    assert main(["plot", "sweep", str(out), "--out", str(tmp_path / "sweep.png")]) == 0
    assert (tmp_path / "sweep_ranking.png").stat().st_size > 10_000
    capsys.readouterr()
    assert main(["report", "--planar", str(out), "--out", str(tmp_path / "rep")]) == 0
    report = (tmp_path / "rep" / "report.md").read_text()
    rr = summary["by_topology"]["RR"]
    assert "3 of 6 are pruned" in report and f"{rr['best_H']:.5g} +- {rr['best_H_err']:.2g}" in report
    assert main(["sweep", "export", str(out), "--refine-tol", "--out", str(tmp_path / "r.csv")]) == 0
    assert len((tmp_path / "r.csv").read_text().splitlines()) == 4  # header and the 3 refined designs
    # both refinements share the file: the uniform one added by resuming (its top 1, without ties), the screening
    # not scored again
    rc = main(["sweep", "planar", "--config", str(tmp_path / "c.yaml"), "--refine-top", "1", "--out", str(out),
               "--resume", "--workers", "1", "--no-progress", "--json"])
    assert rc == 0 and len(read_store(out, "refine")[1]) == 2 and len(read_store(out, "refine_tol")[1]) == 3


@pytest.mark.parametrize("extra", [["--refine-tol", "0"], ["--refine-tol", "0.05", "--tol", "0.05"],
                                   ["--refine-tol", "0.05", "--refine-top", "0"]])
def test_bad_refine_tol_exits_2(tmp_path, capsys, extra):
    (tmp_path / "c.yaml").write_text(PRUNE_CONFIG)
    rc = main(["sweep", "planar", "--config", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "bad.sqlite"),
               "--no-progress", *extra])
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err and "--refine-tol" in err
    assert not (tmp_path / "bad.sqlite").exists()


def test_candidates_keep_the_designs_tied_with_the_last_kept_when_asked():
    from cagekit.design.refine import candidates, cut_score

    def row(i, t, score):
        return {"id": i, "params": {"topology": t}, "score": score}

    rows = [row("A1", "R", 0.0), row("A2", "R", 0.0), row("A3", "R", 0.0),
            row("B1", "RR", 3.0), row("B2", "RR", 2.0), row("B3", "RR", 2.0), row("B4", "RR", 1.0),
            row("C1", "PR", 5.0), row("C2", "PR", None)]
    assert [i for i, _ in candidates(rows, 2)] == ["A1", "A2", "C1", "C2", "B1", "B2"]
    assert [i for i, _ in candidates(rows, 2, ties=True)] == ["A1", "A2", "A3", "C1", "C2", "B1", "B2", "B3"]
    assert [i for i, _ in candidates(rows, 1, ties=True)] == ["A1", "A2", "A3", "C1", "B1"]
    assert cut_score(rows, "RR", 2) == (2.0, True)
    assert cut_score(rows, "R", 1) == (0.0, False)
    assert cut_score(rows, "PR", 1) == (5.0, True)
