"""The command-line and input rough edges of issue 19, item 6 (each test failed before its fix)."""

from __future__ import annotations

import pytest

from cagekit.errors import UserError
from tests.cli.helpers import CIRCLE, T42F, run_cli


# --- messages -------------------------------------------------------------------------------------
@pytest.mark.parametrize("spec,field,words", [
    ("circle:radius=inf", "radius", "must be a finite number"),
    ("circle:radius=x", "radius", "must be a number"),
    ("egg:r1=0.1,r2=0.1,offset=-1", "offset", "must be a finite number >= 0"),
])
def test_object_parameter_messages_name_the_parameter_once(spec, field, words):
    from cagekit.geometry.shapes import parse_object

    with pytest.raises(UserError) as exc:
        parse_object(spec)
    msg = str(exc.value)
    assert exc.value.field == field and words in msg
    assert msg.count(field) == 1, msg  # was "radius: radius must be finite"


@pytest.mark.parametrize("spec,field", [("cube:side=x", "side"), ("cube:side=-1", "side")])
def test_solid_parameter_messages_name_the_parameter_once(spec, field):
    from cagekit.spatial.objects import parse_solid

    with pytest.raises(UserError) as exc:
        parse_solid(spec, source="--object")
    assert str(exc.value).count(field) == 1, str(exc.value)


def test_a_directory_given_as_the_hand_says_so(capsys, tmp_path):
    rc, _, err = run_cli(capsys, "energy", str(tmp_path), "--object", CIRCLE, "--pose=0,0.5",
                         "--setpoint=1,0.5,1,0.5")
    assert rc == 2
    assert "is a directory" in err and "not found" not in err
    assert len(err.strip().splitlines()) == 1


def test_rank_spatial_with_a_planar_builtin_names_the_spatial_hands(capsys):
    rc, _, err = run_cli(capsys, "rank", "spatial", "--hands", T42F, "--preset", "test")
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "builtin:t42f: is a planar hand" in err and "spatial:builtin" not in err and "this command takes" in err
    from cagekit.spatial.handfile import builtin_spatial_hands

    assert all(n in err for n in builtin_spatial_hands()) and "spatial:t42f is the spatial model" in err


# --- hand files -----------------------------------------------------------------------------------
_TWO_FINGERS = """\
name: two
fingers:
  - side: right
    base: [0.2, 0.0]
    joints: [{{type: R, length: {l1}}}, {{type: R, length: 0.4}}]
  - side: {side}
    base: [{x2}, 0.0]
    joints: [{{type: R, length: {l1}}}, {{type: R, length: 0.4}}]
"""


def _hand_file(tmp_path, l1=0.6, side="left", x2=-0.2):
    p = tmp_path / "hand.yaml"
    p.write_text(_TWO_FINGERS.format(l1=l1, side=side, x2=x2))
    return str(p)


ENERGY = ["--object", CIRCLE, "--pose=0,0.5", "--setpoint=1,0.5,1,0.5", "--json"]


@pytest.mark.parametrize("side,words", [("left", "base is in the hand frame for both sides"),
                                        ("right", "the two fingers coincide")])
def test_fingers_on_one_base_are_warned_about(capsys, tmp_path, side, words):
    import json

    rc, out, err = run_cli(capsys, "energy", _hand_file(tmp_path, side=side, x2=0.2), *ENERGY)
    assert rc == 0 and json.loads(out)  # a warning, not an error
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cagekit: warning: ") and words in lines[0]
    assert "fingers[0] and fingers[1]" in lines[0]
    if side == "left":
        assert "base [-0.2, 0]" in lines[0]  # what was probably meant


def test_mirrored_fingers_are_not_warned_about(capsys, tmp_path):
    rc, _, err = run_cli(capsys, "energy", _hand_file(tmp_path), *ENERGY)
    assert rc == 0 and "warning" not in err


def test_the_library_warns_with_a_cagekit_warning(tmp_path):
    from cagekit.errors import CagekitWarning
    from cagekit.kinematics.handfile import load_hand

    with pytest.warns(CagekitWarning, match="same base"):
        load_hand(_hand_file(tmp_path, x2=0.2))


@pytest.mark.parametrize("length", ["1e300", "1e7", "1e-9"])
def test_absurd_link_lengths_are_refused_with_the_range(capsys, tmp_path, length):
    rc, _, err = run_cli(capsys, "energy", _hand_file(tmp_path, l1=length), *ENERGY)
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "fingers[0].joints[0].length" in err and "between 0.0001 and 1e+06" in err


def test_link_lengths_at_the_ends_of_the_range_are_accepted(tmp_path):
    from cagekit.kinematics.handfile import LENGTH_RANGE, load_hand

    for length in LENGTH_RANGE:
        assert load_hand(_hand_file(tmp_path, l1=length)).fingers[0].joints[0].length == length


def test_a_huge_base_is_refused(capsys, tmp_path):
    rc, _, err = run_cli(capsys, "energy", _hand_file(tmp_path, x2="1e300"), *ENERGY)
    assert rc == 2 and "fingers[1].base[0]" in err


# --- plan library: memory estimated up front --------------------------------------------------------
def test_plan_library_refuses_a_library_larger_than_memory(capsys, tmp_path):
    out = tmp_path / "lib.npz"
    rc, _, err = run_cli(capsys, "plan", "library", T42F, "--object", CIRCLE, "--inputs", "100000", "--out",
                         str(out), "--quiet")
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "--inputs and --grid" in err and "of memory" in err and "100000 x 100000 = 1e+10 hand inputs" in err
    assert not out.exists()


@pytest.mark.parametrize("family,n", [("fingers", 3), ("joints", 2)])
def test_library_memory_estimate_bounds_the_arrays_it_allocates(family, n):
    from cagekit.cli._checks import estimate_library_bytes, library_finger_sizes
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand
    from cagekit.planning.library import build_library, library_grid

    hand, shape = load_hand(T42F), parse_object(CIRCLE)
    lib = build_library(hand, shape, library_grid(hand, shape, 6, 4), n=n, family=family)
    assert library_finger_sizes(hand, n, family) == [len(s) for s in lib.finger_setpoints]
    arrays = [*lib.finger_energy, *lib.finger_displaced, *lib.finger_gradients, lib.index, lib.gradient()]
    actual = sum(a.nbytes for a in arrays)
    est = estimate_library_bytes(hand, 6, 4, n, family)
    assert actual <= est <= 4 * actual


# --- sweeps that fail at start --------------------------------------------------------------------
def test_a_sweep_that_fails_at_start_leaves_no_store_and_reruns(capsys, tmp_path, monkeypatch):
    from tests.cli.helpers import TINY_PLANAR_YAML

    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(TINY_PLANAR_YAML)
    out = tmp_path / "s.sqlite"
    monkeypatch.setenv("CAGEKIT_DASK_CONNECT_TIMEOUT", "1s")
    rc, _, err = run_cli(capsys, "sweep", "planar", "--config", str(cfg), "--scheduler", "tcp://127.0.0.1:1",
                         "--out", str(out), "--no-progress")
    assert rc == 2 and "--scheduler" in err
    assert not out.exists() and list(tmp_path.iterdir()) == [cfg]
    rc, stdout, err = run_cli(capsys, "sweep", "planar", "--config", str(cfg), "--out", str(out), "--no-progress")
    assert rc == 0, err
    assert stdout.startswith("1 designs in")


def test_a_store_with_no_designs_counts_as_new(tmp_path):
    from cagekit.design.store import SweepStore, read_store

    out = tmp_path / "s.sqlite"
    SweepStore.create(out, "planar", {"a": 1}).close()  # e.g. killed before the first batch was stored
    store = SweepStore.create(out, "planar", {"a": 2})  # no --resume, another configuration: accepted
    store.close()
    assert read_store(out)[0]["config"] == {"a": 2}


# --- rank spatial records its preset -----------------------------------------------------------------
def test_rank_spatial_json_records_the_preset_for_the_report(capsys, tmp_path):
    import json

    from cagekit.cli.plot_spatial import ranking_preset

    rc, out, err = run_cli(capsys, "rank", "spatial", "--hands", "t42f", "--preset", "test", "--json", "--quiet")
    assert rc == 0, err
    d = json.loads(out)
    assert d["preset"] == "test" and "settings" not in d["hands"][0]  # plain --json, no --detail
    assert ranking_preset(d) == "test"  # what report --spatial and plot spatial ranking read


# --- the default field grid has an x = 0 column ---------------------------------------------------------
SQUEEZE = "--setpoint=2.4435,0.6981,2.4435,0.6981"  # symmetric: both fingers press the circle onto the palm


def test_a_symmetric_set_point_settles_on_the_axis_of_the_default_grid(capsys, tmp_path):
    import json

    rc, out, err = run_cli(capsys, "plot", "field", T42F, "--object", CIRCLE, SQUEEZE, "--per-joint", "2",
                           "--out", str(tmp_path / "f.png"), "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert abs(d["pose"][0]) < 1e-12 and d["held"] is True  # was x = -0.0326 on 24 columns
    assert d["pose"][1] == pytest.approx(1 / 6)


def test_field_default_grid_is_25_by_12_and_the_scores_keep_24_by_12(capsys, tmp_path):
    import json

    import numpy as np

    from cagekit.design.planar import study_grid
    from cagekit.energy.field import PoseGrid, load_field
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand

    hand, disc = load_hand(T42F), parse_object(CIRCLE)
    g = PoseGrid.default(hand, disc)
    assert g.shape == (25, 12, 1) and np.min(np.abs(g.x)) < 1e-12
    d = json.loads(run_cli(capsys, "field", T42F, "--object", CIRCLE, "--per-joint", "2", "--quiet", "--json",
                           "--out", str(tmp_path / "f.npz"))[1])
    assert d["poses"] == 25 * 12 and load_field(tmp_path / "f.npz").grid.shape == (25, 12, 1)
    assert study_grid(disc).shape == (24, 12, 1)  # the design study's grid is the dissertation's
    import inspect

    from cagekit.metrics.scores import hand_scores

    assert inspect.signature(hand_scores).parameters["nx"].default == 24


# --- the README's Python API snippet pushes the object ------------------------------------------------
def test_readme_python_api_snippet_gives_energies_and_forces():
    import re
    from pathlib import Path

    import numpy as np

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    section = text.split("## Python API", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    ns: dict = {}
    exec(compile(code, "README.md (Python API)", "exec"), ns)
    field, U, w = ns["field"], ns["U"], ns["w"]
    valid = field.valid
    assert U.shape == (3,) + field.grid.shape
    for k in range(3):  # each input stores energy at many valid poses (inputs 0, 1, 2 stored none)
        assert np.count_nonzero(np.nan_to_num(U[k][valid]) > 0.1) > valid.sum() // 2
        assert np.nanmax(np.abs(w[k][valid])) > 0.1
    assert np.allclose(field.inputs[ns["closing"]], [[2.0944, 0.6981, 2.0944, 0.6981], [1.7453, 0.8727, 1.7453, 0.8727],
                                                      [2.0944, 0.6981, 1.3963, 1.0472]], atol=1e-4)


# --- objects: non-convex polygons and unions from the command line ---------------------------------------
L_POLY = "polygon:vertices=-0.15 -0.15;0.15 -0.15;0.15 -0.05;-0.05 -0.05;-0.05 0.15;-0.15 0.15"
L_UNION = ("union:polygon:vertices=-0.15 -0.15;0.15 -0.15;0.15 -0.05;-0.15 -0.05|"
           "rect:width=0.1,height=0.3|polygon:vertices=-0.15 -0.15;-0.05 -0.15;-0.05 0.15;-0.15 0.15")


def test_energy_of_a_non_convex_polygon_and_of_the_same_union(capsys):
    import json

    argv = ["--pose=0.05,0.45,0.3", "--setpoint=2.2,0.8,2.2,0.8", "--json"]
    fast = json.loads(run_cli(capsys, "energy", T42F, "--object", L_POLY, *argv)[1])
    ref = json.loads(run_cli(capsys, "energy", T42F, "--object", L_POLY, *argv, "--engine", "reference")[1])
    assert fast["valid"] and fast["energy"] == pytest.approx(1.02127, abs=1e-4)
    assert fast["energy"] == pytest.approx(ref["energy"], abs=1e-4)  # the reference solver agrees
    # the union of the L's two arms (and a rectangle inside them) is the same object
    union_rect = L_UNION.replace("rect:width=0.1,height=0.3|", "")
    uni = json.loads(run_cli(capsys, "energy", T42F, "--object", union_rect, *argv)[1])
    assert uni["energy"] == pytest.approx(fast["energy"], abs=1e-9)


def test_a_field_of_a_non_convex_polygon_round_trips(capsys, tmp_path):
    import numpy as np

    from cagekit.energy.field import load_field

    out = tmp_path / "L.npz"
    rc, _, err = run_cli(capsys, "field", T42F, "--object", L_POLY, "--nx", "5", "--ny", "4", "--nbeta", "3",
                         "--per-joint", "2", "--quiet", "--out", str(out))
    assert rc == 0, err
    f = load_field(out)
    assert f.shape.spec == L_POLY and len(f.shape.polys) == 2 and np.allclose(f.shape.outline()[:, 0].min(), -0.15)
    rc, _, err = run_cli(capsys, "plot", "field", str(out), "--out", str(tmp_path / "L.png"))
    assert rc == 0, err


def test_object_help_documents_polygons_and_unions(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "1000")  # no line breaks inside words
    rc, out, _ = run_cli(capsys, "field", "--help")
    flat = " ".join(out.split())
    assert rc == 0 and "union:PART|PART|..." in flat and "non-convex polygon is split into convex parts" in flat
    assert "disc:x=X,y=Y,radius=R" in flat


# --- metric: the grid with every score, and a warning for an object that never fits ---------------------
METRIC_SMALL = ["--nx", "6", "--ny", "4", "--nbeta", "3", "--per-joint", "2"]


def test_metric_reports_the_grid_with_every_score(capsys, monkeypatch):
    import json

    monkeypatch.setenv("COLUMNS", "1000")
    d = json.loads(run_cli(capsys, "metric", T42F, "--object", CIRCLE, "--object", "square:side=0.3",
                           *METRIC_SMALL, "--json")[1])
    assert d["grid"] == {"nx": 6, "ny": 4, "nbeta": 3, "per_joint": 2}
    assert [o["grid"] for o in d["objects"]] == [{"nx": 6, "ny": 4, "nbeta": 1}, {"nx": 6, "ny": 4, "nbeta": 3}]
    rc, out, err = run_cli(capsys, "metric", T42F, "--object", CIRCLE, *METRIC_SMALL)
    assert rc == 0 and "(6 x 4 positions, 3 orientations of rotating objects, 2 set points per joint" in out
    assert "6x4x1" in out and "depend on the pose grid" in out and not err
    # the H of one hand differs between grids, which is why it is reported
    h = [json.loads(run_cli(capsys, "metric", T42F, "--object", CIRCLE, "--nx", nx, "--ny", ny, "--nbeta", "1",
                            "--per-joint", "2", "--json")[1])["H"] for nx, ny in (("6", "4"), ("9", "6"))]
    assert h[0] > 0 and h[1] > 0 and abs(h[0] - h[1]) > 1e-3 * h[0]
    rc, helptext, _ = run_cli(capsys, "metric", "--help")
    assert "The scores depend on the pose grid" in " ".join(helptext.split())


def test_metric_warns_about_an_object_that_never_fits(capsys):
    import json

    rc, out, err = run_cli(capsys, "metric", T42F, "--object", "circle:radius=2", "--object", CIRCLE,
                           *METRIC_SMALL, "--json")
    assert rc == 0
    d = json.loads(out)
    assert d["objects"][0]["Q_valid"] == 0 and d["objects"][0]["H_O"] == 0.0 and d["objects"][1]["Q_valid"] > 0
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cagekit: warning: circle:radius=2 has no valid pose on the "
                                                   "6 x 4 grid")


def test_spatial_metric_reports_its_preset(capsys):
    import json

    d = json.loads(run_cli(capsys, "metric", "spatial:t42f", "--object", "cube:side=0.3", "--preset", "test",
                           "--quiet", "--json")[1])
    assert d["grid"] == {"preset": "test"}


def test_demo_json_reports_the_metric_grid(capsys, monkeypatch, tmp_path):
    import json

    import cagekit.cli.cmd_demo as demo

    monkeypatch.setattr(demo, "GRID", (9, 6))  # the demo's 49 x 24 takes a minute
    rc, out, err = run_cli(capsys, "demo", "--out", str(tmp_path / "d"), "--json", "--quiet")
    assert rc == 0, err
    m = json.loads(out)["metric"]
    assert m["grid"] == {"nx": 9, "ny": 6, "nbeta": 1, "per_joint": 10} and m["H_O"] > 0
