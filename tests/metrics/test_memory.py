"""The memory estimate of a metric run, the up-front refusal, and the chunked scoring (bit-identical).

Estimate against measurement (the peak resident memory of the run above the process's own, after a warm-up
run; Linux, 2 cores, numba 0.68, 2026-12): estimated / measured = 1.33 (t42f, a circle and a square, 24 x 12
x 6 poses, 10 set points per joint: 92.6 MB / 69.8 MB), 1.11 (RR, 16 set points per joint, 124.7 / 112.0),
1.65 (RRR, 7 per joint, 12 x 6 x 6 poses: 97.9 / 59.2), 1.58 (RRR, 9 per joint, a circle: 92.5 / 58.6) and
1.09 (a sweep design, PRR at 7 per joint over three objects, the sweep's scorer: 152.7 / 140.1).  The
estimate counts allocated bytes; the resident peak is lower where the compiled kernels' buffers are not all
written.  Spatial (``hand_m_avg``, one cube): 1.06 (allegro, 3 x 3 x 2 positions x 2 orientations, 5 per
joint: 31.9 / 30.1 MB), 1.18 (model_b: 15.5 / 13.1).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from cagekit.metrics import memory

T42F = "builtin:t42f"

MEASURE = r"""
import json
from cagekit.design.topologies import planar_designs
from cagekit.energy.field import PoseGrid
from cagekit.geometry.shapes import parse_object
from cagekit.metrics.memory import planar_hand_bytes
from cagekit.metrics.scores import hand_scores

hand = planar_designs(("RR",), (0.25,), (0.4,), ())[0].hand()
shapes = [parse_object("square:side=0.55")]
grids = [PoseGrid.default(hand, s, 24, 12, 6) for s in shapes]
est = planar_hand_bytes(hand, shapes, grids, 16)
# Warm-up with the same inputs on a small grid: every compiled kernel the run uses (a cold Numba cache
# compiles them, and compilation's own peak, ~900 MB, is not the run's), and the lazy imports.
hand_scores(hand, shapes, grids=[PoseGrid.default(hand, s, 4, 3, 3) for s in shapes], per_joint=16)
with open("/proc/self/clear_refs", "w") as fh:  # reset the peak resident size (VmHWM; Linux >= 4.0)
    fh.write("5")
with open("/proc/self/statm") as fh:
    base = int(fh.read().split()[1]) * 4096
hand_scores(hand, shapes, grids=grids, per_joint=16)
with open("/proc/self/status") as fh:
    peak = next(int(line.split()[1]) for line in fh if line.startswith("VmHWM")) * 1024
print(json.dumps({"estimate": est, "measured": peak - base}))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc and ru_maxrss in kB (Linux)")
def test_estimate_bounds_the_measured_peak():
    """RR at 16 set points per joint (N = 65,536 input pairs), a square on 24 x 12 x 6 poses: the estimate is
    at least the measured peak and at most twice it (measured 1.11 when the docstring's numbers were taken)."""
    r = subprocess.run([sys.executable, "-c", MEASURE], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    ratio = got["estimate"] / got["measured"]
    assert got["measured"] > 30e6, got  # well above the noise of a warm process
    assert 1.0 <= ratio <= 2.0, got


def test_estimate_grows_with_the_sizes():
    f = [memory.FingerSize(343, 3, 5000, 3)] * 2
    base = memory.planar_run_bytes(f, [(1728, 3)])
    assert memory.planar_run_bytes(f, [(3456, 3)]) > 1.3 * base  # twice the poses (the chunks stay bounded)
    assert memory.planar_run_bytes([memory.FingerSize(2197, 3, 5000, 3)] * 2, [(1728, 3)]) > 4 * base
    assert memory.planar_run_bytes(f, [(1728, 3)], hold_previous=True) == base  # one object: nothing held
    assert memory.planar_run_bytes(f, [(1728, 3)] * 2, hold_previous=True) >= base
    # The run of docs/design.md killed at 22 GB: three-joint fingers at 25 set points per joint.  Its input
    # index is an array now (32 bytes per pair at its peak, 113 as the list of tuples it was then); the
    # caging radius's per-pose pair points still make it about 21 GB.
    big = [memory.FingerSize(25 ** 3, 3, 5000, 3)] * 2
    assert 15e9 < memory.planar_run_bytes(big, [(1728, 3)]) < 25e9


def test_available_bytes():
    avail = memory.available_bytes()
    assert avail is None or 0 < avail
    import os

    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert avail is None or avail <= total


def test_check_memory_message():
    with pytest.raises(memory.UserError) as err:
        memory.check_memory(3 * 2 ** 30, what="scoring h", lower="--per-joint", source="--per-joint",
                            available=2 ** 30)
    msg = str(err.value)
    assert msg == ("--per-joint: scoring h needs about 3 GiB of memory, more than the 1 GiB available: lower "
                   "--per-joint")
    assert memory.check_memory(10, what="x", lower="y", available=2 ** 30) == 10


# --- the CLI refuses before computing ---------------------------------------------------------------------
@pytest.fixture
def little_memory(monkeypatch):
    """16 MiB available; computing anything fails the test."""
    monkeypatch.setattr(memory, "available_bytes", lambda: 16 * 2 ** 20)

    def never(*a, **k):
        raise AssertionError("computed although the run does not fit")

    import cagekit.energy.field as field
    import cagekit.spatial.field as sfield

    monkeypatch.setattr(field, "compute_field", never)
    monkeypatch.setattr(sfield, "compute_spatial_field", never)


def _refused(capsys, *argv) -> str:
    from cagekit.cli.main import main

    rc = main(list(argv))
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cagekit: error: "), err
    assert "Traceback" not in err and "needs about" in err and "available" in err
    return lines[0]


def test_metric_refuses_up_front(capsys, little_memory):
    line = _refused(capsys, "metric", T42F, "--object", "circle:radius=0.15", "--object", "square:side=0.3",
                    "--per-joint", "10", "--json")
    assert "--per-joint" in line and "16 MiB available" in line and "100 x 100 set points per finger" in line


def test_sweep_refuses_up_front(capsys, little_memory, tmp_path, monkeypatch):
    import cagekit.design.planar as planar

    monkeypatch.setattr(planar, "score_hand", lambda *a, **k: pytest.fail("scored"))
    out = tmp_path / "s.sqlite"
    line = _refused(capsys, "sweep", "planar", "--topologies", "RRR", "--out", str(out), "--workers", "1",
                    "--refine-top", "0", "--json", "--no-progress")
    assert "--per-joint" in line and "per design" in line
    assert not out.exists()  # no empty store left behind
    line = _refused(capsys, "sweep", "planar", "--topologies", "RRR", "--out", str(out), "--workers", "2",
                    "--json", "--no-progress")
    assert "refine" in line and "2 workers" in line
    assert not out.exists()


def test_rank_spatial_refuses_up_front(capsys, little_memory):
    line = _refused(capsys, "rank", "spatial", "--hands", "t42f", "allegro", "--preset", "standard", "--json")
    assert "--preset" in line and "allegro" in line
    line = _refused(capsys, "metric", "spatial:allegro", "--object", "cube:side=0.3", "--json", "--quiet")
    assert "--preset" in line


# --- chunked scoring changes no value ---------------------------------------------------------------------
@pytest.mark.parametrize("hand, obj, n", [(T42F, "square:side=0.3", (8, 6, 4)),
                                          ("design", "circle:radius=0.2125", (12, 6, 1))])
def test_chunked_scores_are_bit_identical(monkeypatch, hand, obj, n):
    import cagekit.metrics.scores as scores
    from cagekit.design.topologies import planar_designs
    from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand

    h = planar_designs(("PRR",), (0.25,), (0.4,), (1.5707963267948966,))[0].hand() if hand == "design" \
        else load_hand(hand)
    s = parse_object(obj)
    f = compute_field(h, s, PoseGrid.default(h, s, *n), finger_setpoints=setpoint_grid(h, 4), displaced=True)
    whole = scores.field_scores(f)
    assert scores.pose_chunk([memory.FingerSize(16, 2)] * 2, 3, 200) == 200  # small fields: one chunk
    for step in (1, 3):
        monkeypatch.setattr(scores, "pose_chunk", lambda *a, step=step: step)
        part = scores.field_scores(f)
        assert np.array_equal(part.radius, whole.radius, equal_nan=True)
        assert np.array_equal(part.cage_radius, whole.cage_radius, equal_nan=True)
        assert part.H_O == whole.H_O and part.mean_radius == whole.mean_radius
    assert np.nansum(whole.cage_radius > 0) > 0
