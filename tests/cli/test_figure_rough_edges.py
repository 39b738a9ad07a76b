"""The figure rough edges of issue 19 item 6: each test failed before its fix.

* a huge ``--dpi`` is refused up front (one line, exit 2, naming the allowed range) instead of a
  ``MemoryError`` traceback;
* every plot command prints "wrote X";
* ``plot field`` of a hand in metres says metres (the hand file's ``units``), its palm body scales with
  the hand, and gradient arrows on the grid's outer rows stay inside the axes.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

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
    ["plot", "metric", T42F, "--object", CIRCLE],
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



# --- plot field: units, the palm's body, arrows at the edge ------------------------------------------------------
RRR_YAML = """\
name: rrr
palm_width: 0.5
finger:
  joints:
    - {type: R, length: 0.4, range: [0.0, 3.141592653589793]}
    - {type: R, length: 0.35, range: [0.0, 1.5707963267948966]}
    - {type: R, length: 0.25, range: [0.0, 1.5707963267948966]}
"""


def _small_field(hand, spec, nx=10, ny=6, per_joint=3):
    from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
    from cagekit.geometry.shapes import parse_object

    shape = parse_object(spec)
    return compute_field(hand, shape, PoseGrid.default(hand, shape, nx, ny, 1),
                         finger_setpoints=setpoint_grid(hand, per_joint), displaced=True)


def _panel(field, i):
    from cagekit.plotting.field import field_figure

    fig, info = field_figure(field, i)
    return fig, fig.axes[0]


@pytest.fixture(scope="module")
def t42f_mm_field():
    from cagekit.kinematics.handfile import load_hand

    return _small_field(load_hand("builtin:t42f_mm"), "circle:radius=0.0135", nx=8, ny=4)


def test_field_of_a_hand_in_metres_says_metres(t42f_mm_field):
    """Before: 'normalised length' on both axes and 'normalised' on the colour bar of a hand in metres, N m."""
    from cagekit.plotting.field import input_index_for

    i, _ = input_index_for(t42f_mm_field, [1.6, 0.8, 1.6, 0.8])
    fig, ax = _panel(t42f_mm_field, i)
    assert ax.get_xlabel() == "x, along the palm (m)"
    assert ax.get_ylabel() == "y, out of the palm (m)"
    cbar_labels = [a.get_ylabel() for a in ax.child_axes]  # the colour bar is an inset
    assert cbar_labels == ["energy U* (N m x rad)"]


def test_palm_hatch_scales_with_the_hand(t42f_mm_field):
    """Before: the hatched palm body was 0.05 deep in any units, a quarter of the t42f_mm figure's height."""
    from matplotlib.patches import Rectangle

    fig, ax = _panel(t42f_mm_field, 0)
    body = [p for p in ax.patches if isinstance(p, Rectangle) and p.get_hatch() == "///"]
    assert len(body) == 1
    y0, y1 = ax.get_ylim()
    assert body[0].get_height() == pytest.approx(0.005)  # 5% of the 0.1 m finger
    assert body[0].get_height() / (y1 - y0) < 0.06
    assert y0 == pytest.approx(-0.005)


def test_normalised_hands_keep_their_labels():
    from cagekit.kinematics.handfile import hand_from_dict, load_hand
    from cagekit.plotting.field import energy_label, length_unit

    assert length_unit(load_hand("builtin:t42f")) == "normalised length"
    assert energy_label(load_hand("builtin:t42f")) == "energy U* (torque x rad, normalised)"
    mm = hand_from_dict({"name": "mm", "palm_width": 60.0, "finger": {"joints": [
        {"type": "R", "length": 62.5}, {"type": "R", "length": 37.5}]}})
    assert length_unit(mm) == "hand-file length units"  # no units declared, but clearly not normalised
    # the declared units survive a field file (the hand's dict)
    assert hand_from_dict(load_hand("builtin:t42f_mm").to_dict()).units == ("m", "N m")


def test_bad_units_are_a_user_error():
    from cagekit.kinematics.handfile import hand_from_dict

    with pytest.raises(UserError, match="units: must be a mapping with the unit names of 'length' and 'torque'"):
        hand_from_dict({"name": "x", "units": "metres", "palm_width": 0.5,
                        "finger": {"joints": [{"type": "R", "length": 1.0}]}})


def test_gradient_arrows_stay_inside_the_axes(tmp_path):
    """Before: on a 3-link hand's top row (y = 1.0) the arrows pointing out ran past the axes and were cut into
    boxes.  Every arrow's tip now lies inside the limits."""
    from matplotlib.quiver import Quiver

    from cagekit.kinematics.handfile import hand_from_dict
    from cagekit.plotting.field import input_index_for

    field = _small_field(hand_from_dict(yaml.safe_load(RRR_YAML)),
                         "circle:radius=0.15", nx=12, ny=8, per_joint=3)
    i, d = input_index_for(field, [np.pi / 2, np.pi / 4, np.pi / 4] * 2)  # the fingers half closed
    assert d < 1e-9
    fig, ax = _panel(field, i)
    (q,) = [c for c in ax.collections if isinstance(c, Quiver)]
    tips = q.XY + np.column_stack([q.U, q.V]) / q.scale
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert len(tips) > 20
    assert np.all((tips[:, 0] >= x0) & (tips[:, 0] <= x1) & (tips[:, 1] >= y0) & (tips[:, 1] <= y1))
    top = q.XY[:, 1] == q.XY[:, 1].max()
    assert top.any() and float(q.XY[:, 1].max()) == pytest.approx(float(field.grid.y[-1]))


# --- progress of the spatial energy slices ----------------------------------------------------------------------
@pytest.fixture
def fast_spatial(monkeypatch):
    """The spatial energies replaced by zeros (the real ones take a minute): what is left is the command's own
    work, its progress bar and its figures.  Returns the list of the stage descriptions shown."""
    import cagekit.cli.plot_spatial as cps
    import cagekit.spatial.engine as engine
    import cagekit.spatial.field as sfield

    def field(hand, solid, ws, inputs=None, progress=None, **kw):
        for k in range(len(hand.fingers)):
            if progress is not None:
                progress(k + 1, len(hand.fingers))
        return sfield.SpatialField(hand, solid, ws, tuple(np.asarray(i, dtype=float) for i in inputs),
                                   tuple(np.zeros((1, ws.size, 13)) for _ in hand.fingers), 0.025)

    def energy(finger, solid, poses, setpoints, **kw):
        poses = np.asarray(poses).reshape(-1, 6)
        return np.zeros((len(setpoints), len(poses))), np.zeros((len(setpoints), len(poses), finger.n_joints))

    monkeypatch.setattr(sfield, "compute_spatial_field", field)
    monkeypatch.setattr(engine, "finger_energy", energy)
    shown = []
    real = cps.Stages.doing
    monkeypatch.setattr(cps.Stages, "doing", lambda self, what: (shown.append(what), real(self, what))[1])
    return shown


def test_plot_spatial_slices_shows_progress(fast_spatial, tmp_path, capsys):
    """Before: nothing on stderr for the 1.5-2 minutes of the field."""
    out = tmp_path / "sl.png"
    rc, stdout, err = run_cli(capsys, "plot", "spatial", "slices", "t42f", "--out", str(out))
    assert rc == 0, err
    assert stdout.strip() == f"wrote {out}"
    assert fast_spatial == ["energy field, finger 1/2", "energy field, finger 2/2", "energies along the rotations"]
    assert "plot spatial slices: drawing" in err and "3/3" in err  # the bar's last state: every stage counted


def test_report_spatial_shows_progress(fast_spatial, tmp_path, capsys):
    rank = tmp_path / "rank.json"
    rank.write_text(json.dumps({"hands": [{"name": "t42f", "actuators": 4, "M_avg": 0.02}]}))
    rc, stdout, err = run_cli(capsys, "report", "--spatial", str(rank), "--out", str(tmp_path / "rep"))
    assert rc == 0, err
    assert fast_spatial[0] == "the pose where the hand stores the most energy"
    assert fast_spatial[1:] == ["energy field, finger 1/2", "energy field, finger 2/2",
                                "energies along the rotations"]
    assert "report --spatial (t42f): drawing" in err and "5/5" in err


# --- plot plan: a finger at set point 0 ------------------------------------------------------------------------
def test_plan_figure_shows_a_finger_lying_on_the_palm(tmp_path, capsys, monkeypatch):
    """Before: the fingers at the end were drawn in the palm's grey without markers, so a finger at set point 0
    (lying flat along y = 0) vanished into the palm line.  Now they have their own colour, joint markers and a
    white halo, above the palm."""
    import cagekit.cli._figures as figures
    from cagekit.plotting.planning import END_FINGER_STYLE

    lib = tmp_path / "lib.npz"
    rc, _, err = run_cli(capsys, "plan", "library", T42F, "--object", "circle:radius=0.2", "--inputs", "5",
                         "--grid", "16,10", "--out", str(lib), "--quiet")
    assert rc == 0, err
    figs = []
    real = figures.save_figure
    monkeypatch.setattr(figures, "save_figure", lambda fig, path, **kw: (figs.append(fig), real(fig, path, **kw))[1])
    rc, out, err = run_cli(capsys, "plot", "plan", str(lib), "--seed", "0", "--out", str(tmp_path / "p.png"),
                           "--json")
    assert rc == 0, err
    trial = json.loads(out)
    from cagekit.planning.library import load_library

    field = load_library(lib)
    last = field.inputs[trial["inputs"][-1]]
    assert np.any(np.abs(field.hand.split(last)[0]) < 1e-12), "seed 0 should end with finger 1 at set point 0"
    ax = figs[0].axes[0]
    fingers = [ln for ln in ax.lines if ln.get_gid() == "end finger"]
    assert len(fingers) == 2
    palm = [ln for ln in ax.lines if ln.get_label() == "palm"]
    assert len(palm) == 1
    for ln in fingers:
        assert ln.get_marker() == "o" and ln.get_color() == END_FINGER_STYLE["color"] != palm[0].get_color()
        assert ln.get_zorder() > palm[0].get_zorder() and ln.get_path_effects()
    flat = [ln for ln in fingers if np.allclose(ln.get_ydata(), 0.0)]
    assert len(flat) == 1  # the open finger, on the palm line, drawn
    assert figs[0].axes[1].get_xticks().tolist() == list(range(1, trial["steps"] + 1))


# --- design-space figures ----------------------------------------------------------------------------------------
P_VALUES = [0.1, 0.2, 0.3, 0.4]
D_VALUES = [0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55]


def _planar_rows():
    return [{"id": f"RR-{p}-{d}", "params": {"topology": "RR", "p": p, "d": d, "phi": []}, "score": p * d,
             "extra": {"H_free": p * d / 2}} for p in P_VALUES for d in D_VALUES]


def _texts(fig):
    from matplotlib.text import Text

    fig.canvas.draw()
    return [t for t in fig.findobj(Text) if t.get_text().strip() and t.get_visible()]


def _overlaps(labels, renderer) -> list:
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in labels if t.get_text().strip()]
    return [(a, b) for i, (a, ba) in enumerate(boxes) for b, bb in boxes[i + 1:] if ba.overlaps(bb)]


def test_one_topology_design_space_fills_its_width():
    """Before: three columns reserved for one topology (15.6 in wide, two thirds empty), 10 d labels of 6 pt
    running together."""
    from cagekit.plotting.sweep import planar_design_space

    cfg = {"topologies": ["RR"], "p_values": P_VALUES, "d_values": D_VALUES, "phi_values": [0.0]}
    fig = planar_design_space(_planar_rows(), cfg, subtitle="H normalised by the workspace (test)")
    assert fig.get_size_inches()[0] == pytest.approx(6.6)
    texts = _texts(fig)
    assert min(t.get_fontsize() for t in texts) >= 8.5
    renderer = fig.canvas.get_renderer()
    h_axes = [ax for ax in fig.axes if ax.get_title() == "H (caging)"][0]
    shown = [t for t in h_axes.get_xticklabels() if t.get_text()]
    assert [t.get_text() for t in shown] == ["0.1", "0.2", "0.3", "0.4", "0.5"]  # every other of 10
    assert _overlaps(shown, renderer) == []
    # the art (axes) spans the figure: no empty two thirds
    x1 = max(ax.get_position().x1 for ax in fig.axes)
    assert x1 > 0.9
    assert "H normalised by the workspace (test)" in fig._suptitle.get_text()


def test_passive_design_space_text_is_readable():
    """Before: 5-6 pt tick and axis labels on 1.25 x 1.2-inch panels."""
    from cagekit.plotting.sweep import passive_design_space

    table = {"r_p": [0.1], "k_p": [0.025], "r_d": [0.075, 0.1, 0.125], "k_d": [0.02, 0.05, 0.08],
             "l_p": [0.3, 0.5, 0.6, 0.7], "p_w": [0.2, 0.35, 0.5, 0.65]}
    rows = [{"params": {"r_p": 0.1, "k_p": 0.025, "r_d": rd, "k_d": kd, "l_p": lp, "l_d": 1 - lp, "p_w": pw},
             "score": 10 * pw + lp + kd} for rd in table["r_d"] for kd in table["k_d"] for lp in table["l_p"]
            for pw in table["p_w"]]
    fig = passive_design_space(rows, {"table": table})
    w, h = fig.get_size_inches()
    assert (w, h) == (pytest.approx(1.9 * 3 + 2.4), pytest.approx(1.6 * 4 + 1.6))
    texts = _texts(fig)
    assert min(t.get_fontsize() for t in texts) >= 8.5
    assert {t.get_text() for t in texts} >= {"r_d/r_p = 0.75", "p_w = 0.65", "proximal link length l_p",
                                            "total cage score c_T"}


def test_demo_help_lists_every_file_it_writes(capsys):
    """Before: metric.png, which the demo writes, was not in its --help."""
    rc, out, _ = run_cli(capsys, "demo", "--help")
    assert rc == 0
    text = " ".join(out.split())
    for name in ("energy_K_NAME.png", "overview.png", "metric.png", "field.npz", "summary.json"):
        assert name in text, name


# --- plot metric reuses a field file -----------------------------------------------------------------------------
def test_plot_metric_reuses_a_field_file(tmp_path, capsys):
    """Before: plot metric took only a HAND (and --object was required), so a saved field was computed again."""
    grid = ["--nx", "8", "--ny", "4", "--per-joint", "3"]
    npz = tmp_path / "f.npz"
    rc, _, err = run_cli(capsys, "field", T42F, "--object", CIRCLE, *grid, "--out", str(npz), "--quiet")
    assert rc == 0, err
    from_file = json.loads(run_cli(capsys, "plot", "metric", str(npz), "--out", str(tmp_path / "a.png"),
                                   "--json")[1])
    computed = json.loads(run_cli(capsys, "plot", "metric", T42F, "--object", CIRCLE, *grid, "--out",
                                  str(tmp_path / "b.png"), "--json")[1])
    assert from_file["object"] == computed["object"] == CIRCLE
    for key in ("H_O", "Q", "pose", "radius", "cage_radius"):
        assert from_file[key] == computed[key], key
    assert from_file["Q"] > 0 and from_file["H_O"] > 0
    assert_png(tmp_path / "a.png")


def test_plot_metric_field_file_errors(tmp_path, capsys, tiny_field):
    rc, _, err = run_cli(capsys, "plot", "metric", str(tiny_field), "--nx", "10", "--out", str(tmp_path / "a.png"))
    assert rc == 2 and err.strip() == ("cagekit: error: --nx: applies when the field is computed (a HAND with "
                                       "--object); a field file has its own grid and set points")
    rc, _, err = run_cli(capsys, "plot", "metric", T42F, "--out", str(tmp_path / "a.png"))
    assert rc == 2 and err.startswith("cagekit: error: --object: is required with a HAND")


def test_metric_figure_of_a_hand_in_metres_says_metres(t42f_mm_field):
    from cagekit.metrics.scores import field_scores
    from cagekit.plotting.metric import metric_figure

    fig, _ = metric_figure(t42f_mm_field, field_scores(t42f_mm_field))
    labels = {ax.get_xlabel() for ax in fig.axes[:2]}
    assert labels == {"x, along the palm (m)"}
