"""``cagekit report`` also writes ``report.html``: one self-contained page (figures embedded as base64 PNG,
tables, the run's configuration), checked in a real headless browser (tests/browser.py): it loads with
no console error and every image decodes to a non-zero natural size.

The browser tests skip, saying why, where no chromium is installed (``apt-get install -y chromium``;
``.ci/run`` installs it where apt is available).  The spatial report's page is checked in
tests/cli/test_report_spatial.py (the same run that tests its Markdown).
"""

from __future__ import annotations

import base64
import re

import pytest

from cagekit.report_html import markdown_to_html, write_report_html
from tests.browser import INSTALL_HINT, check_page, find_chromium
from tests.cli.helpers import TINY_PLANAR_YAML, run_cli

needs_chromium = pytest.mark.skipif(find_chromium() is None, reason=INSTALL_HINT)

#: A 16-design passive table over two radii: about a second.
PASSIVE_YAML = "r_d: [0.075, 0.1]\nk_d: [0.02, 0.05]\nl_p: [0.5, 0.6]\np_w: [0.35, 0.5]\nradii: [0.1, 0.2]\n"

# A 1 x 1 PNG (a red pixel).
PIXEL = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8DwHwAFBQIAX8jx0gAAAABJRU5ErkJggg==")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """``cagekit report --planar --passive`` of two tiny sweeps: (folder, html text, captured stdout)."""
    import contextlib
    import io

    from cagekit.cli.main import main

    tmp = tmp_path_factory.mktemp("report")
    (tmp / "planar.yaml").write_text(TINY_PLANAR_YAML)
    (tmp / "passive.yaml").write_text(PASSIVE_YAML)
    for kind in ("planar", "passive"):
        assert main(["sweep", kind, "--config", str(tmp / f"{kind}.yaml"), "--out", str(tmp / f"{kind}.sqlite"),
                     "--workers", "1", "--no-progress"]) == 0
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["report", "--planar", str(tmp / "planar.sqlite"), "--passive", str(tmp / "passive.sqlite"),
                     "--out", str(tmp / "rep")]) == 0
    return tmp / "rep", (tmp / "rep" / "report.html").read_text(encoding="utf-8"), buf.getvalue()


def test_report_html_is_self_contained(report):
    folder, page, stdout = report
    assert stdout.strip() == f"wrote {folder / 'report.md'} and {folder / 'report.html'}"
    assert page.startswith("<!DOCTYPE html>") and "<title>cagekit report</title>" in page
    # every figure of the Markdown is embedded, as the PNG file itself
    md = (folder / "report.md").read_text()
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert figures == ["planar_design_space.png", "passive_design_space.png"]
    uris = re.findall(r'<img src="data:image/png;base64,([^"]+)"', page)
    assert len(uris) == 2
    assert [base64.b64decode(u) for u in uris] == [(folder / f).read_bytes() for f in figures]
    # nothing outside the file: no script, no external link or resource
    assert "<script" not in page and "http://" not in page and "https://" not in page
    assert not re.search(r'(src|href)="(?!data:|#)', page)
    # the tables: the planar topology table and the run's configuration
    assert "<th>topology</th>" in page and re.search(r"<tr><td>RR</td><td class=\"num\">1</td>", page)
    assert '<h2 id="configuration">Configuration</h2>' in page
    for key in ("planar sweep", "passive sweep", "p_values", "config_hash", "--planar", "table"):
        assert key in page, key
    assert "<td>p_values</td><td><code>[0.25]</code></td>" in page
    assert "<td>radii</td><td><code>[0.1, 0.2]</code></td>" in page


@needs_chromium
def test_report_html_in_a_real_browser(report):
    folder, _, _ = report
    res = check_page(folder / "report.html")
    assert res["loaded"] and res["title"] == "cagekit report"
    assert res["errors"] == []
    assert len(res["images"]) == 2
    for img in res["images"]:
        assert img["complete"] and img["width"] > 0 and img["height"] > 0, img
    # the browser decodes the embedded PNGs at their real size
    import matplotlib.image as mpimg

    h, w = mpimg.imread(folder / "planar_design_space.png").shape[:2]
    assert (res["images"][0]["width"], res["images"][0]["height"]) == (w, h)


@needs_chromium
def test_the_browser_check_sees_errors(tmp_path):
    """The check itself: a missing image, a console.error and an uncaught exception are all reported."""
    (tmp_path / "ok.png").write_bytes(PIXEL)
    (tmp_path / "bad.html").write_text(
        '<!DOCTYPE html><html><head><title>bad</title></head><body><img src="ok.png" alt="ok">'
        '<img src="missing.png" alt="gone"><script>console.error("boom"); throw new Error("oops");</script>'
        "</body></html>")
    res = check_page(tmp_path / "bad.html")
    assert res["loaded"]
    errs = res["errors"]
    assert len(errs) == 3, errs
    assert any("ERR_FILE_NOT_FOUND" in e and "missing.png" in e for e in errs)
    assert "console.error: boom" in errs
    assert any(e.startswith("exception: Error: oops") for e in errs)
    assert [(i["alt"], i["width"], i["height"]) for i in res["images"]] == [("ok", 1, 1), ("gone", 0, 0)]


def test_markdown_subset(tmp_path):
    (tmp_path / "a.png").write_bytes(PIXEL)
    body, toc = markdown_to_html(["# Title", "", "## Part <one>", "", "Some `x < 1` text", "on two lines.", "",
                                  "![a figure](a.png)", "", "| name | H |", "| --- | --- |", "| RR | 0.5 |",
                                  "", "## Part <one>"], tmp_path)
    assert toc == [("part-one", "Part <one>"), ("part-one-2", "Part <one>")]
    assert '<h2 id="part-one">Part &lt;one&gt;</h2>' in body
    assert "<p>Some <code>x &lt; 1</code> text on two lines.</p>" in body
    assert '<img src="data:image/png;base64,' + base64.b64encode(PIXEL).decode() + '" alt="a figure">' in body
    assert "<tr><td>RR</td><td class=\"num\">0.5</td></tr>" in body and "---" not in body
    with pytest.raises(FileNotFoundError):
        markdown_to_html(["![x](nope.png)"], tmp_path)
    page = write_report_html(tmp_path / "r.html", ["# T"], tmp_path, configuration={"k": 1, "g": {"a": [1, 2]}})
    text = page.read_text()
    assert "<td>k</td><td><code>1</code></td>" in text and "<td>a</td><td><code>[1, 2]</code></td>" in text


def test_report_without_inputs_writes_nothing(tmp_path, capsys):
    rc, _, err = run_cli(capsys, "report", "--out", str(tmp_path / "rep"))
    assert rc == 2 and "give at least one of" in err
    assert not (tmp_path / "rep").exists()
