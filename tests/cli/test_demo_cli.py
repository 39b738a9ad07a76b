"""``cagekit demo``: figures, field and summary.json in the output folder."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest

from cagekit.energy.field import load_field

from tests.cli.helpers import assert_png, run_cli


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    import io
    from contextlib import redirect_stdout

    from cagekit.cli.main import main

    out = tmp_path_factory.mktemp("demo") / "out"
    buf = io.StringIO()
    t0 = time.perf_counter()
    with redirect_stdout(buf):
        rc = main(["demo", "--out", str(out), "--json", "--quiet"])
    return rc, out, buf.getvalue(), time.perf_counter() - t0


def test_demo_writes_figures_and_summary(demo_run):
    rc, out, stdout, elapsed = demo_run
    assert rc == 0
    # No wall-time assertion: the first run compiles the kernels (minutes on a loaded 2-core machine,
    # 313 s in one clean-clone CI run); speed is measured by benchmarks, not by unit tests.
    summary = json.loads((out / "summary.json").read_text())
    assert json.loads(stdout) == summary  # --json prints the same summary
    assert summary["hand"] == "builtin:t42f" and summary["object"] == "circle:radius=0.15"
    assert len(summary["inputs"]) == 4
    for e in summary["inputs"]:
        assert {"name", "setpoint", "min_energy_pose", "min_energy", "held", "valid_poses", "held_poses",
                "contact_poses", "figure"} <= set(e)
        assert len(e["setpoint"]) == 4 and all(math.isfinite(v) for v in e["setpoint"])
        assert len(e["min_energy_pose"]) == 3 and e["min_energy"] >= 0
        assert 0 <= e["held_poses"] <= e["valid_poses"] == summary["valid_poses"] <= summary["poses"]
        assert_png(out / e["figure"])
    assert_png(out / summary["overview"])
    assert (out / summary["field"]).is_file()


def test_demo_inputs_tell_the_story(demo_run):
    _, out, _, _ = demo_run
    s = {e["name"]: e for e in json.loads((out / "summary.json").read_text())["inputs"]}
    assert set(s) == {"open", "symmetric_cage", "symmetric_squeeze", "asymmetric"}
    assert not s["open"]["held"] and s["open"]["held_poses"] == 0
    cage = s["symmetric_cage"]
    assert cage["held"] and cage["min_energy"] == pytest.approx(0.0, abs=1e-9)
    assert cage["min_energy_pose"][0] == pytest.approx(0.0, abs=1e-9)
    squeeze = s["symmetric_squeeze"]
    assert squeeze["held"] and squeeze["min_energy"] > 0.1  # pressed onto the palm
    assert squeeze["min_energy_pose"][1] < cage["min_energy_pose"][1]
    asym = s["asymmetric"]
    assert asym["held"] and asym["min_energy_pose"][0] < -0.03  # the right finger pushes it to the left


def test_demo_summary_matches_the_saved_field(demo_run):
    _, out, _, _ = demo_run
    summary = json.loads((out / "summary.json").read_text())
    f = load_field(out / "field.npz")
    assert f.n_inputs == summary["library"]["inputs"] == 10_000
    assert int(f.valid.sum()) == summary["valid_poses"]
    for e in summary["inputs"]:
        np.testing.assert_allclose(f.inputs[e["input"]], e["setpoint"], atol=1e-6)
        x, y, b = e["min_energy_pose"]
        ix = int(np.argmin(np.abs(f.grid.x - x)))
        iy = int(np.argmin(np.abs(f.grid.y - y)))
        assert f.energy(e["input"])[0][ix, iy, 0] == pytest.approx(e["min_energy"], abs=1e-6)


def test_demo_text_output(capsys, tmp_path):
    rc, out, err = run_cli(capsys, "demo", "--out", str(tmp_path / "d"), "--quiet")
    assert rc == 0
    assert str((tmp_path / "d").resolve()) in out
    assert "summary.json" in out and "overview.png" in out


def test_demo_default_folder_in_a_fresh_process(tmp_path):
    import os
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "cagekit", "demo"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120, env=dict(os.environ, MPLBACKEND="Agg"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "cagekit-out" / "summary.json").is_file()
    assert "Traceback" not in p.stderr
    assert "cagekit-out" in p.stdout


