"""Start a sweep CLI and SIGKILL it once its store holds a number of designs (the kill-and-resume tests)."""

import os
import signal
import sqlite3
import subprocess
import time


def kill_after(cmd: list[str], store, designs: int, *, delay_s: float, timeout_s: float = 300.0) -> None:
    """Run ``cmd`` with each batch slowed by ``delay_s`` and SIGKILL it once ``store`` holds ``designs`` designs."""
    proc = subprocess.Popen(cmd, env=dict(os.environ, CAGEKIT_SWEEP_DELAY_S=str(delay_s)), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    deadline = time.time() + timeout_s
    done = 0
    while time.time() < deadline and proc.poll() is None and done < designs:
        if store.exists():
            try:
                with sqlite3.connect(store) as con:
                    done = con.execute("SELECT COUNT(*) FROM designs").fetchone()[0]
            except sqlite3.Error:
                done = 0
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
