"""Input errors found by the audit: each is one line on stderr, exit code 2, raised before long work."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.cli.helpers import CIRCLE, T42F, run_cli, run_json

TINY = ["--nx", "3", "--ny", "3", "--per-joint", "2"]

PLANAR_YAML = """\
name: planar
palm_width: 0.5
finger:
  joints:
    - {type: R, length: 0.63}
    - {type: R, length: 0.37}
"""

SPATIAL_YAML = """\
kind: spatial
name: sp
palm: [0.35, 0.2]
fingers:
  - base: {origin: [0.25, 0, 0], x: [1, 0, 0], z: [0, -1, 0]}
    joints:
      - {type: R, a: 0.63, range: [0, pi]}
      - {type: R, a: 0.37}
"""


def _file(tmp_path, text, name):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _error(capsys, *argv, words=()):
    """Run ``cagekit ARGV``: exit 2, one line ``cagekit: error: ...`` containing every word; the message."""
    rc, out, err = run_cli(capsys, *argv)
    assert rc == 2, (rc, out, err)
    assert err.startswith("cagekit: error: ") and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    return err


@pytest.fixture(scope="module")
def tiny_lib(tmp_path_factory):
    from cagekit.cli.main import main

    p = tmp_path_factory.mktemp("lib") / "lib.npz"
    assert main(["plan", "library", T42F, "--object", "circle:radius=0.2", "--inputs", "2", "--grid", "5,4",
                 "--out", str(p), "--quiet"]) == 0
    return str(p)


@pytest.fixture
def text_npz(tmp_path):
    p = tmp_path / "notes.npz"
    p.write_text("just some text\n")
    return str(p)


# --- 1. seeds and --max-iter -------------------------------------------------------------------------
def test_plan_run_negative_seed_and_zero_max_iter(capsys, tiny_lib):
    _error(capsys, "plan", "run", tiny_lib, "--goals", "3", "--seed", "-1", words=["--seed", ">= 0"])
    _error(capsys, "plan", "run", tiny_lib, "--goals", "3", "--max-iter", "0", words=["--max-iter", ">= 1"])


def test_plan_example_negative_seed(capsys, tmp_path):
    _error(capsys, "plan", "example", "--out-dir", str(tmp_path / "ex"), "--seed", "-3", words=["--seed", ">= 0"])
    assert not (tmp_path / "ex").exists()


def test_validate_negative_seed(capsys):
    _error(capsys, "validate", T42F, "--object", CIRCLE, "--trials", "1", "--seed", "-1", words=["--seed", ">= 0"])


# --- 2. grids too large for the memory -------------------------------------------------------------
def test_metric_grid_too_large(capsys):
    err = _error(capsys, "metric", T42F, "--object", CIRCLE, "--nx", "100000", "--ny", "100000", "--per-joint", "2",
                 words=["--nx", "--per-joint", "GiB", "memory", "available"])
    assert "100000 x 100000" in err


def test_field_and_plot_field_too_large(capsys, tmp_path):
    _error(capsys, "field", T42F, "--object", CIRCLE, "--nx", "3", "--ny", "3", "--per-joint", "100000",
           "--out", str(tmp_path / "f.npz"), words=["--per-joint", "memory"])
    assert not (tmp_path / "f.npz").exists()
    _error(capsys, "plot", "field", T42F, "--object", CIRCLE, "--setpoint=1.4,0.7,1.4,0.7", "--nx", "100000",
           "--ny", "100000", "--per-joint", "2", "--out", str(tmp_path / "f.png"), words=["--nx", "memory"])


def test_memory_estimate_scales_with_the_sizes():
    from cagekit.cli._checks import available_memory_bytes, estimate_field_bytes
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand

    hand, circle, square = load_hand(T42F), parse_object(CIRCLE), parse_object("square:side=0.3")
    small = estimate_field_bytes(hand, circle, 24, 12, 6, 10)
    assert 0 < small < 2 ** 27  # the default grid: a few MB
    assert estimate_field_bytes(hand, circle, 48, 12, 6, 10) > 1.9 * small
    assert estimate_field_bytes(hand, square, 24, 12, 6, 10) > 5 * small  # circles use one orientation
    assert estimate_field_bytes(hand, circle, 24, 12, 6, 10, metric=True) > small
    # 1e10 poses x 4 set points per finger x (1 + 2) values x 8 bytes x 2 fingers
    assert estimate_field_bytes(hand, circle, 100000, 100000, 1, 2) >= 1e10 * 4 * 3 * 8 * 2
    avail = available_memory_bytes()
    assert avail is None or avail > 0


def test_memory_error_during_the_computation_is_a_user_error(capsys, monkeypatch):
    import cagekit.metrics.scores as scores

    def boom(*a, **k):
        raise MemoryError("Unable to allocate 74.5 GiB")

    monkeypatch.setattr(scores, "hand_scores", boom)
    _error(capsys, "metric", T42F, "--object", CIRCLE, *TINY, words=["out of memory", "--nx"])


# --- 3. YAML 1.2 floats in hand files -------------------------------------------------------------
def test_hand_file_exponent_floats(capsys, tmp_path):
    text = """\
name: tiny
palm_width: 0.5
finger:
  joints:
    - {type: R, length: 6.3e-1, range: [0, 3.1e0], torque: 1E0}
    - {type: R, length: 3.7e-1, range: [0, 1e-12]}
"""
    from cagekit.kinematics.handfile import load_hand

    hand = load_hand(_file(tmp_path, text, "exp.yaml"))
    j0, j1 = hand.fingers[0].joints
    assert j0.length == pytest.approx(0.63) and j0.range == (0.0, pytest.approx(3.1)) and j1.range[1] == 1e-12


# --- 4. object specs ------------------------------------------------------------------------------
def test_duplicate_object_keys(capsys, tmp_path):
    _error(capsys, "energy", T42F, "--object", "circle:radius=0.1,radius=0.2", "--pose=0,0.4",
           "--setpoint=1.8,0.6,1.8,0.6", words=["--object", "radius", "twice"])
    _error(capsys, "plot", "spatial", "hand", "t42f", "--object", "cube:side=0.3,side=0.4",
           "--out", str(tmp_path / "c.png"), words=["--object", "side", "twice"])


def test_self_intersecting_polygon(capsys):
    _error(capsys, "energy", T42F, "--object", "polygon:vertices=0 0;0.1 0;0.1 0.1;0 0.1;0.05 0.2", "--pose=0,0.4",
           "--setpoint=1.8,0.6,1.8,0.6", words=["--object", "vertices", "self-intersecting"])


# --- 5. spatial hand view at an invalid pose --------------------------------------------------------
def test_plot_spatial_hand_invalid_pose(capsys, tmp_path):
    png = tmp_path / "b.png"
    _error(capsys, "plot", "spatial", "hand", "t42f", "--pose=0,0,-1", "--out", str(png),
           words=["--pose", "invalid pose", "palm"])
    assert not png.exists()


# --- 6. spatial hand files ------------------------------------------------------------------------
@pytest.mark.parametrize("edit,field,words", [
    (("palm: [0.35, 0.2]", "palm: [-1, 0]"), "palm", [">"]),
    (("palm: [0.35, 0.2]", "palm: [0.35, 0]"), "palm", [">"]),
    (("{type: R, a: 0.63, range: [0, pi]}\n      - {type: R, a: 0.37}",
      "{type: R, a: 0, d: 0}\n      - {type: R, alpha: pi/2}"), "fingers[0].joints", ["zero length", "a", "d"]),
])
def test_spatial_hand_file_checks(capsys, tmp_path, edit, field, words):
    text = SPATIAL_YAML.replace(*edit)
    assert text != SPATIAL_YAML
    path = _file(tmp_path, text, "sp.yaml")
    _error(capsys, "rank", "spatial", "--hands", path, "--preset", "test", words=[path, field, *words])


def test_rank_spatial_given_a_planar_hand(capsys, tmp_path):
    path = _file(tmp_path, PLANAR_YAML, "planar.yaml")
    err = _error(capsys, "rank", "spatial", "--hands", path, "--preset", "test",
                 words=[path, "planar hand", "kind: spatial"])
    assert "unknown key" not in err


# --- 7. spatial hands given to planar commands -------------------------------------------------------
def test_planar_commands_given_a_spatial_hand(capsys, tmp_path):
    path = _file(tmp_path, SPATIAL_YAML, "sp.yaml")
    for ref in ("spatial:t42f", path):
        err = _error(capsys, "energy", ref, "--object", CIRCLE, "--pose=0,0.4", "--setpoint=1.8,0.6,1.8,0.6",
                     words=["spatial hand", "planar hand", "rank spatial", "plot spatial"])
        assert "not found" not in err
        _error(capsys, "field", ref, "--object", CIRCLE, *TINY, "--out", str(tmp_path / "f.npz"),
               words=["spatial hand"])


# --- 8. revolute ranges ---------------------------------------------------------------------------
def test_revolute_range_wider_than_a_turn(capsys, tmp_path):
    path = _file(tmp_path, PLANAR_YAML.replace("length: 0.63}", "length: 0.63, range: [0, 100]}"), "wide.yaml")
    _error(capsys, "energy", path, "--object", CIRCLE, "--pose=0,0.4", "--setpoint=1.8,0.6,1.8,0.6",
           words=[path, "finger.joints[0].range", "2*pi"])


# --- 9. --out checked before the work ---------------------------------------------------------------
def test_out_folders_checked_first(capsys, tmp_path, monkeypatch, tiny_lib):
    import cagekit.energy.field as ef

    def no_work(*a, **k):
        raise AssertionError("the computation started before --out was checked")

    monkeypatch.setattr(ef, "compute_field", no_work)
    bad = tmp_path / "missing" / "dir"
    _error(capsys, "field", T42F, "--object", CIRCLE, *TINY, "--out", str(bad / "f.npz"), words=["--out", "missing"])
    _error(capsys, "plot", "field", T42F, "--object", CIRCLE, "--setpoint=1.4,0.7,1.4,0.7", *TINY,
           "--out", str(bad / "f.png"), words=["--out", "missing"])
    _error(capsys, "plot", "spatial", "hand", "t42f", "--out", str(bad / "h.png"), words=["--out", "missing"])
    _error(capsys, "plot", "graph", tiny_lib, "--out", str(bad / "g.png"), words=["--out", "missing"])
    _error(capsys, "plan", "library", T42F, "--object", "circle:radius=0.2", "--inputs", "2", "--grid", "5,4",
           "--out", str(bad / "l.npz"), words=["--out", "missing"])
    _error(capsys, "validate", T42F, "--object", CIRCLE, "--trials", "1", "--out", str(bad / "v.json"),
           words=["--out", "missing"])
    _error(capsys, "rank", "spatial", "--hands", "t42f", "--preset", "test", "--figure", str(bad / "r.png"),
           words=["--figure", "missing"])


# --- 10. a text file where an .npz is expected --------------------------------------------------------
def test_text_file_given_as_npz(capsys, tmp_path, text_npz):
    for argv, what in ((["plan", "run", text_npz, "--goals", "3"], "library"),
                       (["plan", "graph", text_npz], "library"),
                       (["plot", "graph", text_npz, "--out", str(tmp_path / "g.png")], "library"),
                       (["plot", "field", text_npz, "--out", str(tmp_path / "f.png")], "field")):
        err = _error(capsys, *argv, words=[text_npz, f"not a cagekit {what} file", ".npz"])
        assert "allow_pickle" not in err and "pickle" not in err
    other = tmp_path / "other.npz"
    np.savez(other, a=np.zeros(2))
    _error(capsys, "plot", "field", str(other), "--out", str(tmp_path / "f.png"), words=["not a cagekit field file"])


# --- 11. --help wording -----------------------------------------------------------------------------
@pytest.mark.parametrize("argv", [["energy"], ["metric"], ["validate"], ["rank", "spatial"]])
def test_help_does_not_refer_to_a_missing_contract(capsys, argv):
    rc, out, _ = run_cli(capsys, *argv, "--help")
    assert rc == 0
    assert "contract above" not in out
    assert "JSON" in out


# --- 12. plot field --json: held ----------------------------------------------------------------------
def test_plot_field_held_is_a_boolean_where_defined(capsys, tmp_path):
    base = ["plot", "field", T42F, "--object", CIRCLE, "--setpoint=1.4,1.05,1.4,1.05", *TINY, "--json"]
    r = run_json(capsys, *base, "--out", str(tmp_path / "a.png"))
    assert isinstance(r["held"], bool)
    # an explicit, valid pose: held is defined there too (it was null before)
    r2 = run_json(capsys, *base, "--pose", f"{r['pose'][0]},{r['pose'][1]}", "--out", str(tmp_path / "b.png"))
    assert r2["energy"] is not None and r2["held"] is r["held"]
    rc, out, _ = run_cli(capsys, "plot", "field", "--help")
    assert "held" in out
    assert json.dumps(r2)  # serialisable
