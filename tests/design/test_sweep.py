"""End to end: the sweep framework's store, resume after a kill, workers and a Dask cluster."""

import json
import os
import subprocess
import sys

import pytest

from cagekit.design.passive import load_passive_config, passive_sweep_designs, score_passive_batch
from cagekit.design.store import SweepStore
from cagekit.design.sweep import run_sweep
from cagekit.errors import UserError
from tests.design.killing import kill_after

TABLE = "r_d: [0.075, 0.1, 0.125]\nk_d: [0.02, 0.05, 0.08]\nl_p: [0.3, 0.5, 0.6, 0.7]\np_w: [0.2, 0.35, 0.5, 0.65]\n"
N_DESIGNS = 3 * 3 * 4 * 4


@pytest.fixture(scope="module")
def config_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("cfg") / "passive.yaml"
    p.write_text(TABLE)
    return p


@pytest.fixture(scope="module")
def reference_dump(config_file, tmp_path_factory):
    """Uninterrupted, in-process run (workers=1): what every other run must reproduce."""
    cfg = load_passive_config(str(config_file))
    out = tmp_path_factory.mktemp("ref") / "ref.sqlite"
    s = run_sweep("passive", passive_sweep_designs(cfg), score_passive_batch, out, cfg, workers=1, batch_size=7,
                  progress=False)
    assert s.designs == N_DESIGNS and s.computed == N_DESIGNS
    st = SweepStore.open(out)
    dump = st.dump()
    st.close()
    return dump


def _dump(path):
    st = SweepStore.open(path)
    try:
        return st.dump()
    finally:
        st.close()


def test_store_contents(reference_dump):
    designs = reference_dump["designs"]
    assert len(designs) == N_DESIGNS
    assert all(d["score"] is not None and d["score"] >= 0 for d in designs)
    # c_T is a sum of per-radius parts divided by the number of radii (SPEC section 5).
    d = designs[0]
    assert d["score"] == pytest.approx(sum(d["extra"]["parts"]) / len(d["extra"]["parts"]), rel=1e-12)
    assert max(x["score"] for x in designs) > 0  # some designs cage


def test_pool_matches_in_process(config_file, reference_dump, tmp_path):
    cfg = load_passive_config(str(config_file))
    out = tmp_path / "pool.sqlite"
    run_sweep("passive", passive_sweep_designs(cfg), score_passive_batch, out, cfg, workers=2, batch_size=5,
              progress=False)
    assert _dump(out) == reference_dump


def test_existing_store_needs_resume(config_file, reference_dump, tmp_path):
    cfg = load_passive_config(str(config_file))
    out = tmp_path / "x.sqlite"
    run_sweep("passive", passive_sweep_designs(cfg), score_passive_batch, out, cfg, workers=1, progress=False,
              limit=3)
    with pytest.raises(UserError, match="--resume"):
        run_sweep("passive", passive_sweep_designs(cfg), score_passive_batch, out, cfg, workers=1, progress=False)
    other = dict(cfg, radii=[0.2])
    with pytest.raises(UserError, match="different sweep"):
        run_sweep("passive", passive_sweep_designs(cfg), score_passive_batch, out, other, workers=1,
                  progress=False, resume=True)
    s = run_sweep("passive", passive_sweep_designs(cfg), score_passive_batch, out, cfg, workers=1, progress=False,
                  resume=True)
    assert s.skipped == 3 and s.computed == N_DESIGNS - 3
    assert _dump(out) == reference_dump


def test_kill_and_resume(config_file, reference_dump, tmp_path):
    """SIGKILL the CLI mid-sweep, then --resume: the result equals the uninterrupted run."""
    out = tmp_path / "killed.sqlite"
    cmd = [sys.executable, "-m", "cagekit", "sweep", "passive", "--config", str(config_file), "--out", str(out),
           "--workers", "1", "--batch-size", "1", "--no-progress"]
    kill_after(cmd, out, 5, delay_s=0.05, timeout_s=120)  # slow each batch so the kill lands mid-sweep
    partial = len(_dump(out)["designs"])
    assert 5 <= partial < N_DESIGNS, "the kill should land mid-sweep"
    r = subprocess.run(cmd[:-1] + ["--resume", "--json", "--no-progress"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["designs"] == N_DESIGNS
    assert set(summary["best"]) >= {"r_p", "r_d", "k_p", "k_d", "l_p", "l_d", "p_w", "c_T"}
    assert _dump(out) == reference_dump


def test_dask_local_cluster_matches(config_file, reference_dump, tmp_path):
    distributed = pytest.importorskip("distributed")
    cfg = load_passive_config(str(config_file))
    out = tmp_path / "dask.sqlite"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        run_sweep("passive", passive_sweep_designs(cfg), score_passive_batch, out, cfg,
                  scheduler=cl.scheduler_address, batch_size=6, progress=False)
    assert _dump(out) == reference_dump


def test_bad_scheduler_is_a_user_error(config_file, tmp_path):
    r = subprocess.run([sys.executable, "-m", "cagekit", "sweep", "passive", "--config", str(config_file), "--out",
                        str(tmp_path / "s.sqlite"), "--scheduler", "tcp://127.0.0.1:9", "--no-progress"],
                       capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, CAGEKIT_DASK_CONNECT_TIMEOUT="2s"))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "--scheduler" in r.stderr


def test_timings_are_stored_beside_the_results_and_added_to_old_stores(config_file, reference_dump, tmp_path):
    """Batch timing (the passive scorer vectorises a batch: each design gets its batch's mean), kept out of the
    dump; a store written before the timings table existed gets it when resumed, and the results stay equal."""
    cfg = load_passive_config(str(config_file))
    designs = passive_sweep_designs(cfg)
    out = tmp_path / "t.sqlite"
    run_sweep("passive", designs, score_passive_batch, out, cfg, workers=1, batch_size=7, progress=False, limit=14)
    st = SweepStore.open(out)
    t = st.timings()
    assert len(t) == 14 and all(v > 0.0 for v in t.values())
    first = [t[i] for i, _ in designs[:7]]
    assert first == [first[0]] * 7  # one batch of 7: its mean for each
    with st.con:
        st.con.execute("DROP TABLE timings")  # as a store of an earlier version
    assert st.timings() == {}
    st.close()
    run_sweep("passive", designs, score_passive_batch, out, cfg, workers=1, batch_size=7, progress=False, resume=True)
    assert _dump(out) == reference_dump
    st = SweepStore.open(out)
    assert len(st.timings()) == N_DESIGNS - 14  # the designs scored since
    st.close()
