"""The planar sweep's refinement stage: candidates, levels, the stage in the store, and the CLI flow."""

import json
import subprocess
import sys

import pytest

from cagekit.design.refine import candidates, check_levels, per_joint_for
from cagekit.design.store import SweepStore, read_store
from cagekit.errors import UserError

CONFIG = """topologies: [RR, RP]
p_values: [0.125, 0.375]
d_values: [0.2]
phi_values: [0.0, 1.5707963267948966]
objects: ["circle:radius=0.1", "square:side=0.25"]
nx: 8
ny: 4
nbeta: 1
per_joint: 3
refine_top: 1
refine_levels: {"1": 4, "2": 5, "3": 4}
"""
N_SCREEN = 2 + 4


def _row(i, topo, score):
    return {"id": i, "params": {"topology": topo}, "score": score, "extra": {}}


def test_candidates_take_each_topologys_best_in_a_stable_order():
    rows = [_row("a", "RR", 0.1), _row("b", "RR", 0.3), _row("c", "RR", None), _row("d", "RR", 0.3),
            _row("e", "P", 0.0), _row("f", "P", 0.0)]
    assert [i for i, _ in candidates(rows, 2)] == ["e", "f", "b", "d"]  # topologies by joints, then name; ties by id
    assert [i for i, _ in candidates(rows, 5)] == ["e", "f", "b", "d", "a", "c"]  # unscored last


def test_levels_are_checked():
    assert check_levels({"1": 25, 2: 13, "3": 7}) == {"1": 25, "2": 13, "3": 7}
    with pytest.raises(UserError, match="3-joint"):
        check_levels({"1": 25, "2": 13})
    with pytest.raises(UserError, match=">= 2"):
        check_levels({"1": 25, "2": 1, "3": 7})
    with pytest.raises(UserError, match="unknown joint count"):
        check_levels({"1": 25, "2": 13, "3": 7, "4": 5})


def test_per_joint_by_joint_count():
    from cagekit.design.topologies import PlanarDesign

    hand = PlanarDesign("RRP", 0.25, 0.2, (0.5,)).hand()
    assert per_joint_for(4, hand) == 4
    assert per_joint_for({"1": 25, "2": 13, "3": 7}, hand) == 7


def test_stage_lives_beside_the_sweep(tmp_path):
    from cagekit.design.store import DesignResult

    out = tmp_path / "s.sqlite"
    with pytest.raises(UserError, match="first stage"):
        SweepStore.create(out, "planar", {"a": 1}, stage="refine")
    st = SweepStore.create(out, "planar", {"a": 1})
    st.write([DesignResult("x", {"topology": "RR"}, 0.5, {"o": {"v": 1}}, {})])
    st.close()
    assert read_store(out, "refine") == ({}, [])
    st = SweepStore.create(out, "planar", {"a": 1, "per_joint": {"2": 5}}, stage="refine")
    st.write([DesignResult("x", {"topology": "RR"}, 0.7, {"o": {"v": 2}}, {})])
    st.close()
    meta, rows = read_store(out)
    rmeta, rrows = read_store(out, "refine")
    assert meta["config"] == {"a": 1} and rmeta["config"] == {"a": 1, "per_joint": {"2": 5}}
    assert [r["score"] for r in rows] == [0.5] and [r["score"] for r in rrows] == [0.7]
    with pytest.raises(UserError, match="--resume"):
        SweepStore.create(out, "planar", {"a": 1, "per_joint": {"2": 5}}, stage="refine")
    with pytest.raises(UserError, match="refine stage"):
        SweepStore.create(out, "planar", {"a": 2}, stage="refine", resume=True)


def _run(*args):
    return subprocess.run([sys.executable, "-m", "cagekit", *args], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    d = tmp_path_factory.mktemp("refine")
    (d / "cfg.yaml").write_text(CONFIG)
    out = d / "full.sqlite"
    r = _run("sweep", "planar", "--config", str(d / "cfg.yaml"), "--out", str(out), "--json", "--no-progress",
             "--workers", "1")
    assert r.returncode == 0, r.stderr
    return d, out, json.loads(r.stdout)


def _dump(path):
    dumps = []
    for stage in ("", "refine"):
        st = SweepStore.open(path, stage)
        dumps.append(st.dump())
        st.close()
    return dumps


def test_refined_scores_are_the_design_scores_at_the_finer_inputs(full):
    """The stage's H of each candidate equals scoring that design directly with 5 set points per joint."""
    from cagekit.design.planar import load_planar_config, score_planar_design
    from cagekit.design.topologies import PlanarDesign

    d, out, s = full
    r = dict(s["refine"])
    assert r.pop("seconds_by_joints")["2"]["designs"] == 2  # the two 2-joint candidates, each timed
    assert r == {"designs": 2, "top": 1, "per_joint": {"1": 4, "2": 5, "3": 4}}
    _, rows = read_store(out)
    _, refined = read_store(out, "refine")
    changed = []
    for t in ("RR", "RP"):
        e = s["by_topology"][t]
        screen = [r for r in rows if r["params"]["topology"] == t]
        assert e["screen_best_H"] == max(r["score"] for r in screen)
        (r,) = [r for r in refined if r["params"]["topology"] == t]
        assert r["id"] == e["screen_best_id"] == e["best_id"]
        conf = dict(load_planar_config(str(d / "cfg.yaml")).to_dict(), per_joint=5)
        direct = score_planar_design(PlanarDesign.from_params(r["params"]), conf).score
        assert e["best_H"] == pytest.approx(direct, rel=1e-12)
        changed.append(direct > 0 and direct != pytest.approx(e["screen_best_H"], rel=1e-3))
    assert any(changed)  # the finer inputs do change H (a stage that re-used the screening would not)
    assert s["best"]["H"] == max(s["by_topology"][t]["best_H"] for t in ("RR", "RP"))


def test_resume_across_the_stages_matches_the_uninterrupted_run(full, tmp_path):
    d, out, _ = full
    part = tmp_path / "part.sqlite"
    base = ["sweep", "planar", "--config", str(d / "cfg.yaml"), "--out", str(part), "--no-progress", "--workers", "1"]
    assert _run(*base, "--limit", str(N_SCREEN - 1)).returncode == 0
    assert read_store(part, "refine") == ({}, [])  # no refinement before the screening is complete
    assert _run(*base, "--resume", "--limit", "1").returncode == 0  # completes the screening only
    assert read_store(part, "refine")[1] == []
    r = _run(*base, "--resume", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["refine"]["designs"] == 2
    assert _dump(part) == _dump(out)


def test_refine_top_must_be_non_negative(tmp_path):
    r = _run("sweep", "planar", "--topologies", "R", "--refine-top", "-1", "--out", str(tmp_path / "x.sqlite"))
    assert r.returncode == 2 and "--refine-top" in r.stderr and "Traceback" not in r.stderr


def test_export_writes_the_refinement_stage(full, tmp_path):
    import csv

    _, out, s = full
    assert _run("sweep", "export", str(out), "--refine", "--out", str(tmp_path / "r.csv")).returncode == 0
    rows = list(csv.DictReader(open(tmp_path / "r.csv")))
    assert sorted(r["id"] for r in rows) == sorted(s["by_topology"][t]["best_id"] for t in ("RR", "RP"))
    assert {r["id"]: float(r["score"]) for r in rows} == {s["by_topology"][t]["best_id"]: s["by_topology"][t]["best_H"]
                                                         for t in ("RR", "RP")}


def test_bad_refine_levels_in_a_config_file(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text('topologies: [R]\nrefine_levels: {"1": 25, "2": 0, "3": 7}\n')
    r = _run("sweep", "planar", "--config", str(cfg), "--out", str(tmp_path / "x.sqlite"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert str(cfg) in r.stderr and "refine_levels" in r.stderr and ">= 2" in r.stderr


def test_levels_in_words():
    from cagekit.design.refine import describe_levels

    words = "25 / 13 / 7 set points per joint for fingers of 1 / 2 / 3 joints"
    assert describe_levels({"1": 25, "2": 13, "3": 7}) == words


def test_planar_kill_and_resume_matches_the_uninterrupted_run(full, tmp_path):
    """SIGKILL the planar CLI mid-screening, then --resume: both stages equal the uninterrupted run."""
    from tests.design.killing import kill_after

    d, out, _ = full
    part = tmp_path / "killed.sqlite"
    cmd = [sys.executable, "-m", "cagekit", "sweep", "planar", "--config", str(d / "cfg.yaml"), "--out", str(part),
           "--workers", "1", "--batch-size", "1", "--no-progress"]
    kill_after(cmd, part, 2, delay_s=0.5)
    assert 2 <= len(read_store(part)[1]) < N_SCREEN, "the kill should land mid-screening"
    r = _run(*cmd[3:-1], "--resume", "--json", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["refine"]["designs"] == 2
    assert _dump(part) == _dump(out)


def test_planar_on_a_dask_cluster_matches_the_local_run(full, tmp_path):
    distributed = pytest.importorskip("distributed")
    d, out, _ = full
    dk = tmp_path / "dask.sqlite"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        r = _run("sweep", "planar", "--config", str(d / "cfg.yaml"), "--out", str(dk), "--scheduler",
                 cl.scheduler_address, "--no-progress", "--json")
    assert r.returncode == 0, r.stderr
    assert _dump(dk) == _dump(out)
