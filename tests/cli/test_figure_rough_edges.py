"""The figure rough edges of issue 19 item 6: each test failed before its fix.

* a huge ``--dpi`` is refused up front (one line, exit 2, naming the allowed range) instead of a
  ``MemoryError`` traceback;
* every plot command prints "wrote X".
"""

from __future__ import annotations

import json

import pytest

from cagekit.cli._figures import MAX_PIXELS, MAX_SIDE, check_dpi, max_dpi
from cagekit.errors import UserError
from tests.cli.helpers import CIRCLE, T42F, assert_png, run_cli, run_subprocess


@pytest.fixture(scope="module")
def tiny_field(tmp_path_factory):
    """A small saved field of builtin:t42f (8 x 4 poses, 3 set points per joint: about a second)."""
    from cagekit.cli.main import main

    path = tmp_path_factory.mktemp("field") / "f.npz"
    assert main(["field", T42F, "--object", CIRCLE, "--per-joint", "3", "--nx", "8", "--ny", "4",
                 "--out", str(path), "--quiet"]) == 0
    return path


def test_check_dpi_bounds():
    assert check_dpi(120, (7.6, 5.6)) == 120
    # 7.6 x 5.6 in: sqrt(1e8 / 42.56) = 1532.8 dpi (the side limit, 65535 / 7.6 = 8623, is not the binding one)
    assert max_dpi((7.6, 5.6)) == 1532
    assert check_dpi(1532, (7.6, 5.6)) == 1532
    with pytest.raises(UserError, match=r"allowed: 10 to 1532 dpi"):
        check_dpi(1533, (7.6, 5.6))
    # a long thin figure hits the side limit first
    assert max_dpi((100.0, 1.0)) == MAX_SIDE // 100
    with pytest.raises(UserError, match="must be at least 10"):
        check_dpi(5, (7.6, 5.6))
    assert MAX_PIXELS == 100_000_000


def test_huge_dpi_is_refused_with_one_line(tiny_field, tmp_path):
    """Before: ``MemoryError: std::bad_alloc`` traceback from the Agg renderer."""
    r = run_subprocess("plot", "field", str(tiny_field), "--dpi", "30000", "--out", str(tmp_path / "f.png"))
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and "MemoryError" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0] == ("cagekit: error: --dpi: 30000 dpi would draw this 7.6 x 5.6-inch figure as 228000 x 168000 "
                        "pixels (3.83e+04 megapixels, 153 GB to draw); allowed: 10 to 1532 dpi for it (at most 100 "
                        "megapixels and 65535 pixels a side)")
    assert not (tmp_path / "f.png").exists()


@pytest.mark.parametrize("argv", [
    ["plot", "plan", "LIB.npz"],
    ["plot", "graph", "LIB.npz"],
    ["plot", "validate", "RESULTS.json"],
    ["plot", "validate", "RESULTS.json", "--kind", "frame"],
    ["plot", "spatial", "slices", "model_qf"],
    ["plot", "spatial", "ranking", "RANK.json"],
])
def test_every_plot_bounds_dpi_before_working(capsys, tmp_path, argv):
    """Checked first, before the inputs are read or anything is computed (the files here do not exist)."""
    rc, out, err = run_cli(capsys, *argv, "--dpi", "30000", "--out", str(tmp_path / "x.png"))
    assert rc == 2 and out == ""
    assert err.startswith("cagekit: error: --dpi: 30000 dpi would draw this ") and "allowed: 10 to " in err
    assert len(err.strip().splitlines()) == 1


def test_plot_field_still_draws_at_a_normal_dpi(tiny_field, tmp_path, capsys):
    out = tmp_path / "f.png"
    rc, stdout, err = run_cli(capsys, "plot", "field", str(tiny_field), "--dpi", "60", "--out", str(out))
    assert rc == 0, err
    assert stdout.strip() == f"wrote {out}"
    h, w = assert_png(out)
    assert 250 < w < 7.6 * 60 + 80 and 200 < h < 5.6 * 60 + 80


def test_plot_sweep_says_wrote(tmp_path, capsys):
    """Before: a bare file name."""
    from tests.cli.helpers import TINY_PLANAR_YAML

    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(TINY_PLANAR_YAML)
    db = tmp_path / "s.sqlite"
    rc, _, err = run_cli(capsys, "sweep", "planar", "--config", str(cfg), "--out", str(db), "--workers", "1",
                         "--no-progress")
    assert rc == 0, err
    png = tmp_path / "s.png"
    rc, out, err = run_cli(capsys, "plot", "sweep", str(db), "--out", str(png))
    assert rc == 0, err
    assert out.strip() == f"wrote {png}"
    assert_png(png)

