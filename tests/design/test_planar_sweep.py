"""A small planar sweep through the CLI: summary contract, determinism across workers, figure."""

import json
import subprocess
import sys

import pytest

CONFIG = """topologies: [R, RR, RP]
p_values: [0.125, 0.375]
d_values: [0.2]
phi_values: [0.0, 1.5707963267948966]
objects: ["circle:radius=0.1", "square:side=0.25"]
nx: 8
ny: 4
nbeta: 1
per_joint: 3
refine_top: 2
refine_levels: {"1": 5, "2": 5, "3": 4}
"""


def _run(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "cagekit", *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    d = tmp_path_factory.mktemp("planar")
    cfg = d / "cfg.yaml"
    cfg.write_text(CONFIG)
    outs = {}
    for w in (1, 2):
        out = d / f"w{w}.sqlite"
        r = _run("sweep", "planar", "--config", str(cfg), "--out", str(out), "--workers", str(w), "--json",
                 "--no-progress")
        assert r.returncode == 0, r.stderr
        outs[w] = (out, json.loads(r.stdout))
    return d, outs


def test_summary_contract(sweeps):
    _, outs = sweeps
    s = outs[1][1]
    # R: 2 p; RR: 2 p x 1 d; RP: 2 p x 1 d x 2 phi
    assert s["designs"] == 2 + 2 + 4
    assert set(s) == {"designs", "elapsed_s", "best", "by_topology", "refine"}
    assert set(s["best"]) == {"id", "topology", "p", "d", "phi", "H"}
    assert set(s["by_topology"]) == {"R", "RR", "RP"}
    assert s["by_topology"]["RP"]["designs"] == 4
    # The refinement stage: the 2 best screened designs of each topology (R and RR have only 2).
    secs = s["refine"].pop("seconds_by_joints")
    assert s["refine"] == {"designs": 6, "top": 2, "per_joint": {"1": 5, "2": 5, "3": 4}}
    # each refined design timed: R 2 (one joint), RR 2 and RP 2 (two joints)
    assert {k: v["designs"] for k, v in secs.items()} == {"1": 2, "2": 4}
    assert all(0.0 < v["median_s"] <= v["max_s"] for v in secs.values())
    assert s["best"]["H"] == max(v["best_H"] for v in s["by_topology"].values())
    # A single-link finger cannot cage anything: H is 0 for every R design (SPEC section 3).
    assert s["by_topology"]["R"]["best_H"] == 0.0


def test_same_results_for_any_worker_count(sweeps):
    from cagekit.design.store import SweepStore

    _, outs = sweeps
    dumps = []
    for w in (1, 2):
        st = SweepStore.open(outs[w][0])
        dumps.append(st.dump())
        st.close()
    assert dumps[0] == dumps[1]


def test_plot_sweep(sweeps, tmp_path):
    import matplotlib.image as mpimg

    _, outs = sweeps
    png = tmp_path / "space.png"
    r = _run("plot", "sweep", str(outs[1][0]), "--out", str(png))
    assert r.returncode == 0, r.stderr
    img = mpimg.imread(png)
    assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 600


def test_report_includes_figures(sweeps, tmp_path):
    _, outs = sweeps
    r = _run("report", "--planar", str(outs[1][0]), "--out", str(tmp_path / "rep"), "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["planar"]["designs"] == 8
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "planar_design_space.png" in text and (tmp_path / "rep" / "planar_design_space.png").stat().st_size > 0
