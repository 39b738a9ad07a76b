"""Fixes of the CLI audit: options, wording, config checks and figure contents."""

import json

import pytest

from cagekit.errors import UserError
from tests.cli.helpers import T42F, TINY_PLANAR_YAML, run_cli


def test_plot_plan_has_no_goals_option(capsys):
    rc, out, _ = run_cli(capsys, "plot", "plan", "--help")
    assert rc == 0 and "--goals" not in out
    rc, out, _ = run_cli(capsys, "plan", "run", "--help")
    assert rc == 0 and "--goals" in out and "path_lost" in out and "no_path_at_start" in out


def test_plan_outcomes_split_no_path():
    from types import SimpleNamespace as NS

    from cagekit.cli.cmd_plan import outcomes

    exp = NS(trials=[NS(reason="no_path", had_path=False), NS(reason="no_path", had_path=True),
                     NS(reason="reached", had_path=True)])
    assert outcomes(exp) == {"no_path_at_start": 1, "path_lost": 1, "reached": 1}


def test_sweep_planar_help_lists_every_config_key(capsys):
    from cagekit.design.planar import PlanarConfig

    rc, out, _ = run_cli(capsys, "sweep", "planar", "--help")
    text = " ".join(out.split())
    assert rc == 0
    for k in PlanarConfig.__dataclass_fields__:
        assert k in text, k


def _config(tmp_path, **changes):
    lines = [ln for ln in TINY_PLANAR_YAML.splitlines() if ln.split(":")[0] not in changes]
    lines += [f"{k}: {v}" for k, v in changes.items()]
    path = tmp_path / "cfg.yaml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_planar_config_phi_rounding_is_clipped(tmp_path):
    import math

    from cagekit.design.planar import load_planar_config

    cfg = load_planar_config(_config(tmp_path, phi_values="[1.571, -0.0004, 0.5]"))
    assert cfg.phi_values == (math.pi / 2, 0.0, 0.5)
    with pytest.raises(UserError, match="phi"):
        load_planar_config(_config(tmp_path, phi_values="[1.573]"))


def test_planar_config_rejects_nbeta_2(tmp_path):
    from cagekit.design.planar import load_planar_config

    with pytest.raises(UserError, match="nbeta must be 1 or at least 3"):
        load_planar_config(_config(tmp_path, nbeta=2))
    assert load_planar_config(_config(tmp_path, nbeta=3)).nbeta == 3


@pytest.mark.parametrize("argv", [
    ["field", T42F, "--object", "square:side=0.3", "--out", "f.npz"],
    ["metric", T42F, "--object", "square:side=0.3"],
    ["plot", "field", T42F, "--object", "square:side=0.3", "--setpoint", "1,0.5,1,0.5", "--out", "f.png"],
    ["plot", "metric", T42F, "--object", "square:side=0.3", "--out", "m.png"],
])
def test_nbeta_2_is_rejected(capsys, tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    rc, out, err = run_cli(capsys, *argv, "--nbeta", "2")
    assert rc == 2 and "--nbeta" in err and "1 or at least 3" in err and len(err.strip().splitlines()) == 1


def test_metric_spatial_preset_and_help(capsys):
    rc, out, _ = run_cli(capsys, "metric", "--help")
    assert rc == 0 and "spatial:NAME" in out and "--preset" in out
    d = json.loads(run_cli(capsys, "metric", "spatial:t42f", "--object", "cube:side=0.3", "--preset", "test",
                           "--json", "--quiet")[1])
    assert d["H"] is None and d["objects"][0]["Q"] > 0
    rc, _, err = run_cli(capsys, "metric", T42F, "--object", "circle:radius=0.15", "--preset", "test")
    assert rc == 2 and "--preset" in err


def test_plot_spatial_help_documents_out_and_dpi(capsys):
    rc, out, _ = run_cli(capsys, "plot", "spatial", "--help")
    text = " ".join(out.split())
    assert rc == 0 and "default 110" in text and "where to write the figure" in text


def test_spatial_ranking_preset(tmp_path):
    from cagekit.cli.plot_spatial import ranking_from_json

    rank = tmp_path / "rank.json"
    hands = [{"name": "a", "actuators": 4, "M_avg": 0.1}]
    rank.write_text(json.dumps({"elapsed_s": 1.0, "hands": hands, "preset": "fast"}))
    fig, _, preset = ranking_from_json(rank)
    assert preset == "fast" and "preset fast" in fig.get_suptitle()
    rank.write_text(json.dumps({"elapsed_s": 1.0, "hands": hands}))
    fig, _, preset = ranking_from_json(rank)
    assert preset is None and "preset not recorded" in fig.get_suptitle()


def test_all_zero_field_has_fixed_scale_and_says_so(tmp_path):
    from cagekit.energy.field import PoseGrid, compute_field
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand
    from cagekit.plotting.field import field_figure

    hand = load_hand(T42F)
    shape = parse_object("circle:radius=0.15")
    grid = PoseGrid.default(hand, shape, 6, 4, 1)
    fld = compute_field(hand, shape, grid, finger_setpoints=[[[0.0, 0.0]], [[0.0, 0.0]]])
    fig, _ = field_figure(fld, 0)
    ax = fig.axes[0]
    assert "U* = 0 at every pose" in ax.get_title()
    cbar = ax.child_axes[0]
    assert cbar.get_ylim()[0] == 0 and 1.0 <= cbar.get_ylim()[1] <= 1.1


def test_graph_figure_without_fully_connected_node(tmp_path, capsys):
    """No node reaches all the others: the right panel shows the reach counts from 0; the left title
    names the edge model."""
    import numpy as np
    from scipy import sparse

    from cagekit.plotting.planning import graph_figure

    rc, _, err = run_cli(capsys, "plan", "library", T42F, "--object", "circle:radius=0.2", "--inputs", "2",
                         "--grid", "6,4", "--out", str(tmp_path / "lib.npz"), "--quiet")
    assert rc == 0, err
    from cagekit.cli.cmd_plan import load_library_arg
    from cagekit.planning.graph import build_graph

    lib = load_library_arg(tmp_path / "lib.npz")
    g = build_graph(lib)
    n = g.n_nodes
    from cagekit.planning.analysis import strong_components

    fig, _ = graph_figure(lib, g, components=strong_components(g),
                          distances=(np.zeros(n), np.arange(n) % max(n - 1, 1)))
    ax1, ax2 = fig.axes[:2]
    assert ax1.get_title().startswith("settle-edge graph")
    assert "can reach" in ax2.get_title()
    cb = fig.axes[-1]
    assert cb.get_ylim()[0] == 0
    assert sparse.issparse(g.adjacency)
