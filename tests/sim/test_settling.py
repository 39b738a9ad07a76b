"""Settling experiments: at low friction the object rests where the energy model says and first
moves along -grad U (SPEC section 9, issue targets), and the pieces behind that comparison."""

from __future__ import annotations

import json

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from cagekit import circle, load_hand, square  # noqa: E402
from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid  # noqa: E402
from cagekit.energy.reference import solve_finger  # noqa: E402
from cagekit.sim.experiment import run_experiment  # noqa: E402
from cagekit.sim.mjcf import contact_shape  # noqa: E402
from cagekit.sim.plant import MujocoPlant  # noqa: E402
from cagekit.sim.predict import EnergyProbe, descend, is_distinct  # noqa: E402
from tests.cli.helpers import assert_png, run_cli, run_json  # noqa: E402

#: Stated CI bounds at friction <= 0.1 over the trials with a distinct minimum (the issue's
#: targets: median settle error 0.05 finger lengths, median direction cosine 0.8).
SETTLE_MEDIAN_MAX = 0.05
COSINE_MEDIAN_MIN = 0.8


@pytest.fixture(scope="module")
def t42f():
    return load_hand("builtin:t42f")


@pytest.fixture(scope="module")
def experiment(t42f):
    """A small experiment: circle, 10 trials, frictions 0 and 0.1, 4 s after release."""
    return run_experiment(t42f, circle(0.15), frictions=(0.0, 0.1), trials=10, seed=3, max_time=4.0)


def test_low_friction_agreement(experiment):
    summary = experiment.summary()
    assert [s["friction"] for s in summary] == [0.0, 0.1]
    for s in summary:
        assert s["trials"] == 10
        assert s["distinct"] >= 3  # (random starts: about half have a distinct minimum)
        assert s["direction_cosine_median"] >= COSINE_MEDIAN_MIN, s
        assert s["max_penetration"] < 1e-3  # contacts stiff enough for the comparison
    # Frictionless, the rests agree far better than the bound.
    assert summary[0]["settle_error_median"] <= SETTLE_MEDIAN_MAX
    assert summary[0]["settle_error_median"] < 0.01
    # At friction 0.1 some objects jam before the minimum (from 0.2 most do; README): over this small
    # sample the median is noisy (cagekit validate's 160 trials give 0.001), so CI asserts that at
    # least half of the distinct trials settle within the bound.
    errs = [t.sims[1].settle_error for t in experiment.trials if t.distinct]
    assert sum(e <= SETTLE_MEDIAN_MAX for e in errs) >= len(errs) / 2, errs


def test_same_trials_for_every_friction(experiment):
    for t in experiment.trials:
        assert [s.friction for s in t.sims] == [0.0, 0.1]
        assert np.all(np.isfinite(t.start)) and t.start_energy > 0  # the fingers touch the object
    d = experiment.to_dict()
    json.dumps(d)  # plain data
    assert d["summary"] == experiment.summary()


def test_probe_energy_equals_the_reference_solver(t42f):
    """The probes' polished fast-engine energies are the reference solver's, so finite differences
    at fine steps are meaningful."""
    rng = np.random.default_rng(5)
    shape = contact_shape(square(0.3), 0.01)
    f = t42f.fingers[0]
    checked = 0
    while checked < 6:
        sp = f.lo + rng.uniform(size=2) * (f.hi - f.lo)
        pose = np.array([rng.uniform(-0.4, 0.7), rng.uniform(0.2, 0.9), rng.uniform(0, 6.3)])
        probe = EnergyProbe(t42f, shape, np.concatenate([sp, t42f.fingers[1].lo]))
        e = probe.finger_energies(pose)[0][0, 0]
        if not e > 0:
            continue
        assert e == pytest.approx(solve_finger(f, shape, pose, sp).energy, abs=1e-6)
        checked += 1


def test_descent_reaches_a_distinct_minimum_against_the_palm(t42f):
    """Both fingers curled over a circle push it onto the palm, between the proximal links."""
    shape = contact_shape(circle(0.15), 0.01)
    probe = EnergyProbe(t42f, shape, [2.6, 1.0, 2.6, 1.0])
    d = descend(probe, np.array([0.05, 0.45, 0.0]))
    assert d.pose[0] == pytest.approx(0.0, abs=0.005)
    assert d.pose[1] == pytest.approx(0.16, abs=0.005)  # resting on the palm face (radius 0.15 + 0.01)
    assert is_distinct(probe, d.pose, d.energy)
    assert np.all(np.diff([probe.energy(p[None])[0] for p in d.path]) < 0)  # strictly downhill


def test_validate_cli_json_contract(capsys):
    out = run_json(capsys, "validate", "builtin:t42f", "--object", "circle:radius=0.15", "--friction", "0,0.5",
                   "--trials", "1", "--seed", "2", "--max-time", "2", "--json", "--quiet")
    assert isinstance(out, list) and [e["friction"] for e in out] == [0.0, 0.5]
    for e in out:
        for key in ("friction", "trials", "settle_error_median", "settle_error_p90", "direction_cosine_median",
                    "ejected"):
            assert key in e
        assert e["trials"] == 1


def test_validate_cli_user_errors(capsys):
    rc, _, err = run_cli(capsys, "validate", "builtin:t42f", "--object", "circle:radius=0.15", "--friction", "0,x")
    assert rc == 2 and "--friction" in err
    rc, _, err = run_cli(capsys, "validate", "builtin:t42f", "--object", "circle:radius=0.15", "--trials", "0")
    assert rc == 2 and "--trials" in err


def test_export_cli_writes_a_compiling_model(capsys, tmp_path):
    out = tmp_path / "hand.xml"
    info = run_json(capsys, "export", "mjcf", "builtin:t42f", "--object", "square:side=0.3", "--friction", "0.4",
                    "--out", str(out), "--json")
    assert info["compiled"] and info["actuators"] == 4
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 4
    rc, _, err = run_cli(capsys, "export", "mjcf", "builtin:t42f", "--object", "circle:radius=0.1", "--out",
                         str(out), "--friction", "-1")
    assert rc == 2 and "--friction" in err


def test_plots_from_results(experiment, tmp_path, capsys):
    res = tmp_path / "res.json"
    res.write_text(json.dumps(experiment.to_dict()))
    for kind in ("agreement", "trajectories"):
        fig = tmp_path / f"{kind}.png"
        rc, out, err = run_cli(capsys, "plot", "validate", str(res), "--kind", kind, "--trial", "0", "--out",
                               str(fig))
        assert rc == 0, err
        assert out.strip() == f"wrote {fig}"  # as every plot command (was a bare file name)
        assert_png(fig)


def test_plant_step_and_planner_interface(t42f):
    """The mujoco plant: a stateless step from open fingers, and the planner's reset/observe/apply."""
    plant = MujocoPlant(t42f, circle(0.15), friction=0.0)
    pose = plant.step((0.05, 0.45, 0.0), [2.6, 1.0, 2.6, 1.0])
    # The plant simulates the circle 0.01 smaller, so that with the links' radius its contacts are
    # the library's circle of radius 0.15: it rests on the palm (y = 0.15), between the fingers.
    np.testing.assert_allclose(pose[:2], [0.0, 0.15], atol=0.005)
    grid = PoseGrid.default(t42f, circle(0.15), 8, 5, 1)
    field = compute_field(t42f, circle(0.15), grid, finger_setpoints=setpoint_grid(t42f, 2))
    plant = MujocoPlant(field, friction=0.2, observation_noise=0.0, seed=1)
    plant.reset((0.05, 0.45))
    assert plant.observe().tolist() == pytest.approx([0.05, 0.45])
    last = field.n_inputs - 1  # both fingers fully closed
    info = plant.apply(last)
    assert info["status"] in ("rest", "time_limit") and info["input"] == last
    assert plant.position[1] < 0.45
    info2 = plant.apply(0)  # open the hand again: the servos ramp from the current command
    assert info2["executed"] == pytest.approx(field.inputs[0].tolist())
    from cagekit.errors import UserError

    with pytest.raises(UserError, match="position noise"):
        MujocoPlant(field, position_noise=0.01)


def test_planning_registry_builds_the_mujoco_plant(t42f):
    planning = pytest.importorskip("cagekit.planning.plant")
    grid = PoseGrid.default(t42f, circle(0.15), 6, 4, 1)
    field = compute_field(t42f, circle(0.15), grid, finger_setpoints=setpoint_grid(t42f, 2))
    plant = planning.make_plant("mujoco", field, seed=np.random.default_rng(0))
    assert isinstance(plant, MujocoPlant) and plant.name == "mujoco"


def test_rendered_frame(experiment, tmp_path):
    from cagekit.plotting.sim import frame_figure

    res = experiment.to_dict()
    try:
        fig = frame_figure(res, res["trials"][0], 0.0, times=(0.0, None))
    except Exception as exc:  # noqa: BLE001 - no OpenGL backend on this machine
        pytest.skip(f"MuJoCo cannot render here: {exc}")
    out = tmp_path / "frame.png"
    fig.savefig(out)
    assert_png(out)
