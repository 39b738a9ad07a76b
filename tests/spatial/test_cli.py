"""``cagekit rank spatial``, ``cagekit metric`` with a spatial hand, and ``cagekit plot spatial``."""

import json

import pytest

from tests.cli.helpers import run_cli


def test_rank_spatial_json_contract(capsys):
    code, out, err = run_cli(capsys, "rank", "spatial", "--hands", "t42f", "model_qf", "--preset", "test", "--json")
    assert code == 0
    d = json.loads(out)
    assert set(d) == {"elapsed_s", "preset", "workspace", "hands"} and d["elapsed_s"] >= 0 and d["preset"] == "test"
    assert d["workspace"] == "fixed"  # the same workspace for every hand (SPEC section 4)
    assert [set(h) for h in d["hands"]] == [{"name", "actuators", "M_avg"}] * 2
    by = {h["name"]: h for h in d["hands"]}
    assert by["t42f"]["actuators"] == 4 and by["model_qf"]["actuators"] == 10
    # sorted by M_avg, highest first
    assert d["hands"][0]["M_avg"] >= d["hands"][1]["M_avg"]
    # a planar two-finger hand pushes only in its plane: no 6-D ball
    assert by["t42f"]["M_avg"] == 0.0 and by["model_qf"]["M_avg"] > 0.0


def test_rank_spatial_detail_and_errors(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "rank", "spatial", "--hands", "t42", "--preset", "test", "--json", "--detail",
                           "--figure", str(tmp_path / "rank.png"))
    assert code == 0
    d = json.loads(out)
    h = d["hands"][0]
    assert h["actuators"] == 2 and h["objects"][0]["poses"] > 0 and d["peak_rss_mb"] > 0
    assert (tmp_path / "rank.png").stat().st_size > 1000
    code, _, err = run_cli(capsys, "rank", "spatial", "--hands", "nope", "--json")
    assert code == 2 and "unknown built-in spatial hand" in err and len(err.strip().splitlines()) == 1
    code, _, err = run_cli(capsys, "rank", "spatial", "--hands", "t42f", "--object", "cube:edge=1")
    assert code == 2 and "cube takes side" in err


def test_metric_accepts_a_spatial_hand(capsys):
    code, out, _ = run_cli(capsys, "metric", "spatial:t42f", "--object", "cube:side=0.3", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["H"] is None and d["M_avg"] == 0.0 and d["U_max"] == pytest.approx(9.42477796076938)
    assert d["objects"][0]["object"] == "cube:side=0.3" and d["objects"][0]["Q"] > 0


@pytest.mark.parametrize("view,hand", [("hand", "model_qf"), ("slices", "t42f")])
def test_plot_spatial_views(capsys, tmp_path, view, hand):
    out = tmp_path / f"{view}.png"
    code, _, err = run_cli(capsys, "plot", "spatial", view, hand, "--out", str(out))
    assert code == 0, err
    assert out.stat().st_size > 5000


def test_plot_spatial_ranking_and_bad_input(capsys, tmp_path):
    rank = tmp_path / "rank.json"
    rank.write_text(json.dumps({"elapsed_s": 1.0, "hands": [{"name": "a", "actuators": 4, "M_avg": 0.1},
                                                            {"name": "b", "actuators": 2, "M_avg": 0.3}]}))
    code, _, _ = run_cli(capsys, "plot", "spatial", "ranking", str(rank), "--out", str(tmp_path / "r.png"))
    assert code == 0 and (tmp_path / "r.png").stat().st_size > 5000
    code, _, err = run_cli(capsys, "plot", "spatial", "hand", "t42f", "--input", "1,2", "--out",
                           str(tmp_path / "x.png"))
    assert code == 2 and "expected 4 inputs" in err
