"""``cagekit report --spatial RANK.json``: the ranking chart and the top hand's 3-D view and energy slices."""

import json
import subprocess
import sys


def _run(*args):
    return subprocess.run([sys.executable, "-m", "cagekit", *args], capture_output=True, text=True, timeout=600)


def test_spatial_section(tmp_path):
    import matplotlib.image as mpimg

    rank = tmp_path / "rank.json"
    rank.write_text(json.dumps({"elapsed_s": 1.0, "hands": [{"name": "h2", "actuators": 8, "M_avg": 0.01},
                                                             {"name": "t42f", "actuators": 4, "M_avg": 0.02}]}))
    r = _run("report", "--spatial", str(rank), "--out", str(tmp_path / "rep"), "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)["spatial"]
    assert s["top"] == "t42f" and [h["name"] for h in s["hands"]] == ["h2", "t42f"]
    text = (tmp_path / "rep" / "report.md").read_text()
    assert text.index("| t42f | 4 |") < text.index("| h2 | 8 |")  # sorted by M_avg
    for name in ("spatial_ranking.png", "spatial_hand.png", "spatial_slices.png"):
        assert f"({name})" in text
        img = mpimg.imread(tmp_path / "rep" / name)
        assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 300


def test_bad_ranking_file_is_a_user_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"hands": [{"name": "h2"}]}')
    r = _run("report", "--spatial", str(bad), "--out", str(tmp_path / "rep"))
    assert r.returncode == 2 and "Traceback" not in r.stderr and str(bad) in r.stderr
