"""``cagekit report --spatial RANK.json``: the ranking chart and the top hand's 3-D view and energy slices."""

import json
import subprocess
import sys

import pytest

from tests.browser import INSTALL_HINT, check_page, find_chromium


def _run(*args):
    return subprocess.run([sys.executable, "-m", "cagekit", *args], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def spatial_report(tmp_path_factory):
    """(folder, completed process) of one ``report --spatial`` run (a minute or two: the top hand's energies)."""
    tmp = tmp_path_factory.mktemp("spatial")
    rank = tmp / "rank.json"
    rank.write_text(json.dumps({"elapsed_s": 1.0, "hands": [{"name": "h2", "actuators": 8, "M_avg": 0.01},
                                                             {"name": "t42f", "actuators": 4, "M_avg": 0.02}]}))
    r = _run("report", "--spatial", str(rank), "--out", str(tmp / "rep"), "--json")
    assert r.returncode == 0, r.stderr
    return tmp, r


def test_spatial_section(spatial_report):
    import matplotlib.image as mpimg

    tmp_path, r = spatial_report
    s = json.loads(r.stdout)["spatial"]
    assert s["top"] == "t42f" and [h["name"] for h in s["hands"]] == ["h2", "t42f"]
    text = (tmp_path / "rep" / "report.md").read_text()
    assert text.index("| t42f | 4 |") < text.index("| h2 | 8 |")  # sorted by M_avg
    for name in ("spatial_ranking.png", "spatial_hand.png", "spatial_slices.png"):
        assert f"({name})" in text
        img = mpimg.imread(tmp_path / "rep" / name)
        assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 300


@pytest.mark.skipif(find_chromium() is None, reason=INSTALL_HINT)
def test_spatial_report_html_in_a_real_browser(spatial_report):
    """report.html of the spatial report: its three figures embedded, no console error, every image decoded."""
    tmp_path, _ = spatial_report
    page = (tmp_path / "rep" / "report.html").read_text()
    assert page.count('<img src="data:image/png;base64,') == 3 and "<td>preset</td>" in page
    res = check_page(tmp_path / "rep" / "report.html")
    assert res["loaded"] and res["errors"] == []
    assert [i["alt"] for i in res["images"]] == ["ranking", "hand", "slices"]
    assert all(i["complete"] and i["width"] > 300 and i["height"] > 200 for i in res["images"]), res["images"]


def test_bad_ranking_file_is_a_user_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"hands": [{"name": "h2"}]}')
    r = _run("report", "--spatial", str(bad), "--out", str(tmp_path / "rep"))
    assert r.returncode == 2 and "Traceback" not in r.stderr and str(bad) in r.stderr
