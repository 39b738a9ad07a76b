"""A Dask worker killed in the middle of a planar sweep (``--scheduler``) changes no result.

The sweep runs against a ``LocalCluster(n_workers=2, processes=True)`` in a background thread; once its store
holds at least one design but not all, the worker process that is running a task gets SIGKILL.  The cluster
re-runs that worker's tasks (its nanny starts a new worker), the sweep finishes, and its store equals, value
for value, the store of an uninterrupted in-process run.  A task that keeps killing its workers ends the run
with a UserError, and a worker whose memory limit cannot hold a task is refused before anything is submitted.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import threading
import time

import pytest

from cagekit.design.planar import PlanarConfig, score_planar_batch
from cagekit.design.sweep import run_sweep
from tests.design.test_sweep import _dump

distributed = pytest.importorskip("distributed")

#: Eight cheap designs (two topologies, a coarse grid, one object, 3 set points per joint).
CONFIG = PlanarConfig(topologies=("RR", "RP"), p_values=(0.125, 0.375), d_values=(0.2, 0.3), phi_values=(0.0,),
                      objects=("circle:radius=0.1",), nx=6, ny=4, nbeta=1, per_joint=3, refine_top=0)
#: Seconds each task waits before scoring: long enough that a kill lands while a task runs.
TASK_DELAY_S = 1.0


def slow_planar_batch(batch, config):
    """:func:`score_planar_batch` after a pause (the same results; the kill lands mid-task)."""
    time.sleep(TASK_DELAY_S)
    return score_planar_batch(batch, config)


def _designs():
    return [(d.id, d.params()) for d in CONFIG.designs()]


def _stored(path) -> int:
    if not path.exists():
        return 0
    try:
        with sqlite3.connect(path) as con:
            return con.execute("SELECT COUNT(*) FROM designs").fetchone()[0]
    except sqlite3.Error:
        return 0


def _busy_worker_pid(client) -> int | None:
    """The pid of a worker that is running a task now, if any."""
    pids = client.run(os.getpid)  # {worker address: pid}
    for addr, keys in client.processing().items():
        if keys and addr in pids:
            return int(pids[addr])
    return None


def test_killed_worker_changes_no_result(tmp_path):
    designs = _designs()
    n = len(designs)
    assert n == 8
    ref = tmp_path / "ref.sqlite"
    run_sweep("planar", designs, score_planar_batch, ref, CONFIG.to_dict(), workers=1, progress=False)
    out = tmp_path / "dask.sqlite"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        errors: list[BaseException] = []

        def sweep():
            try:
                run_sweep("planar", designs, slow_planar_batch, out, CONFIG.to_dict(), scheduler=cl.scheduler_address,
                          batch_size=1, progress=False)
            except BaseException as exc:  # noqa: BLE001  (re-raised in the test's thread)
                errors.append(exc)

        th = threading.Thread(target=sweep, daemon=True)
        th.start()
        killed, at = None, None
        with distributed.Client(cl.scheduler_address, timeout="30s") as client:
            deadline = time.time() + 120
            while time.time() < deadline and th.is_alive():
                done = _stored(out)
                if 1 <= done < n - 1:
                    pid = _busy_worker_pid(client)
                    if pid is not None:
                        os.kill(pid, signal.SIGKILL)
                        killed, at = pid, done
                        break
                time.sleep(0.05)
            th.join(timeout=150)
            pids = set(client.run(os.getpid).values())
        assert not th.is_alive(), "the sweep did not finish after the kill"
        assert not errors, f"the sweep failed after the kill: {errors[0]!r}"
    assert killed is not None, "no worker was killed mid-sweep"
    assert 1 <= at < n, "the kill should land mid-sweep"
    assert killed not in pids  # the killed worker is gone (its nanny started another)
    assert _dump(out) == _dump(ref)


def crash(item):
    """A task that kills the worker running it."""
    os._exit(1)


def test_a_task_that_keeps_killing_workers_is_a_user_error():
    """Past Dask's allowed failures (0 here) the lost task ends the run with a UserError, not a traceback."""
    import dask

    from cagekit.design.executors import run_dask
    from cagekit.errors import UserError

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as cl:
            with pytest.raises(UserError, match="--resume") as err:
                list(run_dask(crash, [0], cl.scheduler_address))
    assert "\n" not in str(err.value) and str(err.value).startswith("--scheduler: Dask gave up a task")


class _FakeClient:
    def __init__(self, workers):
        self.workers = workers

    def scheduler_info(self, n_workers=-1):
        return {"workers": self.workers}


def test_worker_memory_limit_is_checked_up_front():
    from cagekit.design.executors import _check_worker_memory
    from cagekit.errors import UserError

    ok = _FakeClient({"tcp://a:1": {"memory_limit": 4 * 2 ** 30, "nthreads": 2}, "tcp://b:1": {"memory_limit": 0}})
    _check_worker_memory(ok, 2 ** 30, 10, "--per-joint")  # 2 threads x 1 GiB fit in 4 GiB; no limit on b
    with pytest.raises(UserError, match=r"tcp://a:1.*needs about 6 GiB.*4 GiB available: lower --per-joint"):
        _check_worker_memory(ok, 3 * 2 ** 29 * 2, 10, "--per-joint")
    _check_worker_memory(ok, 3 * 2 ** 30, 1, "--per-joint")  # one task: one thread busy
