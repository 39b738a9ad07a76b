"""User errors of the sweep, export, plot and report commands: one line, exit code 2, before any work."""

from __future__ import annotations

import pytest

from tests.cli.helpers import CIRCLE, RAISED_YAML, T42F, TINY_PLANAR_YAML, run_cli

PLANAR_YAML = TINY_PLANAR_YAML
PASSIVE_YAML = """\
r_d: [0.1]
k_d: [0.05]
l_p: [0.5]
p_w: [0.3]
radii: [0.2]
"""


def _expect_error(capsys, argv, *words):
    rc, out, err = run_cli(capsys, *argv)
    assert rc == 2, (out, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    for w in words:
        assert w in err, (w, err)
    return err


@pytest.fixture(scope="module")
def configs(tmp_path_factory):
    d = tmp_path_factory.mktemp("cfg")
    (d / "base.yaml").write_text(PLANAR_YAML)
    (d / "pas.yaml").write_text(PASSIVE_YAML)
    return {"planar": str(d / "base.yaml"), "passive": str(d / "pas.yaml")}


@pytest.fixture(scope="module")
def stores(tmp_path_factory, configs):
    """A one-design planar store (no refinement stage) and a one-design passive store."""
    from cagekit.cli.main import main

    d = tmp_path_factory.mktemp("stores")
    out = {}
    for kind in ("planar", "passive"):
        out[kind] = str(d / f"{kind}.sqlite")
        assert main(["sweep", kind, "--config", configs[kind], "--out", out[kind], "--workers", "1",
                     "--no-progress", "--json"]) == 0
    return out


def _sweep(kind, configs, *more):
    return ["sweep", kind, "--config", configs[kind], "--workers", "1", "--no-progress", *more]


# 1. --out in a missing folder, or a folder
@pytest.mark.parametrize("kind", ["planar", "passive"])
def test_out_missing_folder_or_folder(capsys, tmp_path, configs, kind):
    _expect_error(capsys, _sweep(kind, configs, "--out", str(tmp_path / "no_such_dir" / "x.sqlite")),
                  "--out", "does not exist")
    _expect_error(capsys, _sweep(kind, configs, "--out", str(tmp_path)), "--out", "is a folder")
    assert list(tmp_path.iterdir()) == []


# 2. a file that is not SQLite as the store
@pytest.mark.parametrize("kind", ["planar", "passive"])
@pytest.mark.parametrize("resume", [True, False])
def test_store_not_a_database(capsys, tmp_path, configs, kind, resume):
    bad = tmp_path / "notdb.sqlite"
    bad.write_text("hello\n")
    _expect_error(capsys, _sweep(kind, configs, "--out", str(bad), *(["--resume"] if resume else [])),
                  "notdb.sqlite", "not a cagekit sweep database")
    assert bad.read_text() == "hello\n"


# 3. --batch-size and --limit
@pytest.mark.parametrize("kind", ["planar", "passive"])
@pytest.mark.parametrize("opt, value, words", [("--batch-size", "0", [">= 1"]), ("--batch-size", "-5", [">= 1"]),
                                               ("--limit", "-1", [">= 0"])])
def test_batch_size_and_limit(capsys, tmp_path, configs, kind, opt, value, words):
    out = tmp_path / "x.sqlite"
    _expect_error(capsys, _sweep(kind, configs, "--out", str(out), opt, value), opt, *words)
    assert not out.exists()


def test_workers_zero(capsys, tmp_path, configs):
    _expect_error(capsys, _sweep("passive", configs, "--out", str(tmp_path / "x.sqlite"), "--workers", "0"),
                  "--workers")


# 4. sweep export --out in a missing folder
def test_export_out_missing_folder(capsys, tmp_path, stores):
    _expect_error(capsys, ["sweep", "export", stores["planar"], "--out", str(tmp_path / "no_such_dir" / "x.csv")],
                  "--out", "does not exist")


# 5. plot sweep --out in a missing folder
def test_plot_sweep_out_missing_folder(capsys, tmp_path, stores):
    _expect_error(capsys, ["plot", "sweep", stores["passive"], "--out", str(tmp_path / "no_such_dir" / "x.png")],
                  "--out", "does not exist")


# 6. report with a store of the other kind
@pytest.mark.parametrize("option, given, words", [("--planar", "passive", ["is not a planar sweep", "--passive"]),
                                                  ("--passive", "planar", ["is not a passive sweep", "--planar"])])
def test_report_wrong_kind(capsys, tmp_path, stores, option, given, words):
    rep = tmp_path / "rep"
    _expect_error(capsys, ["report", option, stores[given], "--out", str(rep)], stores[given], *words)
    assert not rep.exists()


# 10. errors in command-line values name the option, not the config file
@pytest.mark.parametrize("more, words", [(["--topologies", "rr,XX"], ["--topologies", "unknown topology 'XX'"]),
                                         (["--per-joint", "0"], ["--per-joint", ">= 2"]),
                                         (["--per-joint", "1"], ["--per-joint", ">= 2"])])
def test_option_errors_name_the_option(capsys, tmp_path, configs, more, words):
    err = _expect_error(capsys, _sweep("planar", configs, "--out", str(tmp_path / "x.sqlite"), *more), *words)
    assert "base.yaml" not in err


# 11. sweep export --refine without a refinement stage
@pytest.mark.parametrize("kind, words", [("passive", ["passive sweep has none"]), ("planar", ["was not run"])])
def test_export_refine_without_stage(capsys, tmp_path, stores, kind, words):
    csv = tmp_path / "r.csv"
    _expect_error(capsys, ["sweep", "export", stores[kind], "--refine", "--out", str(csv)],
                  "no refinement stage", *words)
    assert not csv.exists()
    rc, _, err = run_cli(capsys, "sweep", "export", stores[kind], "--out", str(csv))
    assert rc == 0 and csv.is_file(), err


# 12. export mjcf refuses an object pose inside the palm or an open finger
def test_mjcf_pose_overlapping_palm(capsys, tmp_path):
    out = tmp_path / "h.xml"
    _expect_error(capsys, ["export", "mjcf", T42F, "--object", CIRCLE, "--pose=0,0.05", "--out", str(out)],
                  "--pose", "overlaps the palm")
    assert not out.exists()


def test_mjcf_pose_overlapping_open_finger(capsys, tmp_path):
    hand = tmp_path / "raised.yaml"
    hand.write_text(RAISED_YAML)
    out = tmp_path / "h.xml"
    # the open finger lies along y = 0.2 from x = 0.25 to 1.25; this circle crosses it, clear of the palm
    _expect_error(capsys, ["export", "mjcf", str(hand), "--object", "circle:radius=0.1", "--pose=0.6,0.25",
                           "--out", str(out)], "--pose", "open finger")
    assert not out.exists()


def test_mjcf_clear_pose_is_written(capsys, tmp_path):
    out = tmp_path / "h.xml"
    rc, _, err = run_cli(capsys, "export", "mjcf", T42F, "--object", CIRCLE, "--pose=0,0.5", "--out", str(out))
    assert rc == 0 and out.is_file(), err


# 13. plot underactuated swing needs a tendon-driven finger
def test_swing_needs_coupled_finger(capsys, tmp_path):
    out = tmp_path / "s.png"
    _expect_error(capsys, ["plot", "underactuated", "swing", T42F, "--out", str(out)],
                  "no tendon-driven (coupled) finger", "builtin:t42")
    assert not out.exists()
