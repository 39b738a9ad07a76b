"""``cagekit demo`` shows every step under a progress bar on stderr, the metric step included."""

from __future__ import annotations

import json

from cagekit.cli import cmd_demo
from cagekit.cli.main import main


def test_demo_metric_step_has_a_progress_bar(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(cmd_demo, "GRID", (9, 5))  # a coarse grid: the same steps in a few seconds
    assert main(["demo", "--out", str(tmp_path / "out"), "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["metric"]["figure"] == "metric.png"  # stdout is the JSON alone
    assert "energy field" in err and "figures" in err
    assert "metric (H_O, radii)" in err and "2/2" in err


def test_demo_quiet_has_no_bars(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(cmd_demo, "GRID", (9, 5))
    assert main(["demo", "--out", str(tmp_path / "out"), "--json", "--quiet"]) == 0
    assert "metric" not in capsys.readouterr().err
