"""Spatial physics validation (cagekit.sim.spatial_validate): MuJoCo against the 6-D energy model."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("mujoco")


def test_model_b_cube_three_trials(tmp_path, capsys):
    """Model B + cube, frictionless, seed 1: the first motion follows -grad U (median cosine over the three
    trials measured 0.998; > 0.9 asserted) and the object settles where the model's descent ends (median
    0.047 finger lengths; < 0.1 asserted).  The JSON rows carry the planar validate keys."""
    from cagekit.cli.main import main

    out = tmp_path / "v.json"
    assert main(["validate", "spatial:model_b", "--object", "cube:side=0.3", "--friction", "0", "--trials", "3",
                 "--seed", "1", "--out", str(out), "--json", "--quiet"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 1
    r = rows[0]
    for key in ("friction", "trials", "settle_error_median", "settle_error_p90", "direction_cosine_median", "ejected",
                "distinct", "direction_trials", "stuck", "settle_error_median_all", "direction_cosine_median_all",
                "rested", "settle_position_error_median", "settle_orientation_error_median"):
        assert key in r
    assert r["trials"] == 3 and r["rested"] == 3
    assert r["direction_cosine_median_all"] > 0.9
    assert r["settle_error_median_all"] < 0.1
    res = json.loads(out.read_text())
    assert res["kind"] == "spatial" and len(res["trials"]) == 3
    assert np.isfinite(res["trials"][0]["force"]).all()
    fig = tmp_path / "v.png"
    assert main(["plot", "validate", str(out), "--out", str(fig)]) == 0 and fig.stat().st_size > 10_000


def test_spatial_validate_refusals(capsys):
    from cagekit.cli.main import main

    assert main(["validate", "spatial:model_b", "--object", "cube:side=0.3", "--protocol", "free"]) == 2
    assert "held protocol only" in capsys.readouterr().err


def test_tendon_hand_one_trial():
    """The T42 (two tendon fingers) through the validation's API: inputs are the tendon inputs u, the export's tendon servos close the fingers, and
    the object's first motion follows -grad U (seed 1: cosine measured 0.995; > 0.9 asserted), resting 0.014 L
    from the model's descent (a loose cage: U = 0 there, so the trial is not 'distinct'; < 0.1 asserted)."""
    from cagekit.sim.spatial_validate import run_spatial_experiment
    from cagekit.spatial import cube, load_spatial_hand

    hand = load_spatial_hand("spatial:t42")
    res = run_spatial_experiment(hand, cube(0.3), frictions=(0.0,), trials=1, seed=1)
    tr = res["trials"][0]
    assert len(tr["joints"]) == hand.n_actuators == 2 and all(0 <= u <= 1 for u in tr["joints"])
    s = tr["sims"][0]
    assert s["rested"] and s["cosine"] > 0.9 and s["settle_error"] < 0.1


def test_tendon_hand_from_the_cli(tmp_path, capsys):
    """`cagekit validate spatial:t42` runs (the export's tendon servos): one trial, JSON rows as for other hands."""
    from cagekit.cli.main import main

    out = tmp_path / "t42.json"
    assert main(["validate", "spatial:t42", "--object", "cube:side=0.3", "--trials", "1", "--seed", "1",
                 "--friction", "0", "--out", str(out), "--quiet"]) == 0
    res = json.loads(out.read_text())
    assert res["kind"] == "spatial" and len(res["trials"]) == 1
    assert len(res["trials"][0]["joints"]) == 2
