"""The local process pool's workers end with the sweep process (Linux)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

SCRIPT = """
import os, sys, time
from cagekit.design.executors import run_local

def slow(_):
    time.sleep(60)
    return os.getpid()

def pid(_):
    return os.getpid()

if __name__ == "__main__":
    from concurrent.futures import ProcessPoolExecutor
    # First learn the workers' pids (quick items), then block on slow ones.
    it = run_local(pid, [0] * 8 + [1] * 4, workers=2)
    seen = set()
    for i, r in it:
        seen.add(r)
        if len(seen) == 2 or i >= 7:
            break
    print(" ".join(map(str, sorted(seen))), flush=True)
    for _ in run_local(slow, [0, 1], workers=2):
        pass
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux-only")
def test_workers_end_when_the_sweep_process_is_killed(tmp_path):
    script = tmp_path / "pool.py"
    script.write_text(SCRIPT)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True, env=env)
    try:
        time.sleep(0.5)
        # The workers of the second pool: the children of proc once it blocks on the slow items.
        deadline = time.time() + 60
        kids = []
        while time.time() < deadline:
            out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(proc.pid)], capture_output=True, text=True).stdout
            kids = [int(p) for p in out.split()]
            if len(kids) >= 2:
                break
            time.sleep(0.2)
        assert len(kids) >= 2, "the pool did not start"
        time.sleep(1.0)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        deadline = time.time() + 20
        alive = kids
        while time.time() < deadline and alive:
            alive = [k for k in kids if _alive(k)]
            time.sleep(0.2)
        assert alive == [], f"workers {alive} outlived the killed sweep process"
    finally:
        if proc.poll() is None:
            proc.kill()


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split()[2] != "Z"
    except FileNotFoundError:
        return False
