"""The spatial per-pose refinement (cagekit.spatial.refine) against brute-force uniform grids, the field, and its rules."""

from __future__ import annotations

import numpy as np
import pytest

from cagekit.spatial.engine import default_sizes
from cagekit.spatial.field import Workspace, compute_spatial_field
from cagekit.spatial.handfile import load_spatial_hand
from cagekit.spatial.minkowski import field_radii
from cagekit.spatial.objects import parse_solid
from cagekit.spatial.refine import refined_object
from cagekit.spatial.refine_pose import PoseRefiner6, resolved

BUDGET = 1500  # the test preset's engine sizes


@pytest.fixture(scope="module")
def qf():
    """model_qf (2 + 2 + 3 + 3 joints), the 0.3 cube, and one workspace pose of positive radius (pose 14 of the test
    preset's study workspace)."""
    hand = load_spatial_hand("spatial:model_qf")
    solid = parse_solid("cube:side=0.3")
    q = Workspace.study(solid, n=(3, 3, 2), n_orient=2).flat[14]
    ws = Workspace(q[:1], q[1:2], q[2:3], q[None, 3:])
    return hand, solid, ws, [default_sizes(f, BUDGET) for f in hand.fingers]


def _checked_uniform(hand, solid, ws, sizes, per_joint):
    """Radius of the uniform grid of ``per_joint`` inputs per actuator with its deciding inputs step-checked."""
    fld = compute_spatial_field(hand, solid, ws, per_joint=per_joint, tendon_inputs=per_joint, sizes=sizes,
                                independent=True)
    pr = PoseRefiner6(fld, 0, field_radii(fld)[0], {"per_joint": per_joint, "sizes": sizes, "facets": 8, "top": 2,
                                                    "explore": 0, "max_level": 10, "band": 0.02, "forces": "stencil"})
    pr.check_deciding()
    return float(pr.radius())


def _exact_uniform(hand, solid, pose, sizes, per_joint):
    """Radius at ``pose`` of the uniform grid of ``per_joint`` inputs per actuator with exact forces (undefined: 0)."""
    import itertools

    from cagekit.spatial.envelope import envelope_forces
    from cagekit.spatial.minkowski import minkowski_radius

    forces = []
    for f, sz in zip(hand.fingers, sizes):
        th = np.array(list(itertools.product(*[np.linspace(a, b, per_joint) for a, b in zip(f.input_lo, f.input_hi)])))
        _, F, ok = envelope_forces(f, solid, pose, th, sizes=sz)
        F[~ok] = 0.0
        forces.append(F)
    return float(minkowski_radius(forces, batch=8))


def test_exact_force_refinement_restarts_until_the_starts_agree(qf):
    """Exact forces (the default).  Without restarts the refinement from 3 inputs per actuator stops as "converged"
    far below a fine uniform grid (measured 0.163: it misses the branch of finger 2 that pushes along -z); with one
    restart (5 per actuator) the union of the runs rises by more than tol, so the pose is unconverged with an estimate
    that covers the rise; the default (up to two restarts: 3, 5, 9) converges, and no finer lower bound exceeds its
    upper end: the uniform 33-per-actuator grid (1089, 1089, 35937, 35937 inputs; measured 0.2415, the 17-grid
    0.2127) is at most r + err (measured 0.2419 +- 0.0007), and r reaches it to 1%.  With exact forces every radius is that of a subset
    of the continuous force set, so the larger of two is the closer to the continuous radius."""
    hand, solid, ws, sizes = qf
    fine = _exact_uniform(hand, solid, ws.flat[0], sizes, 33)
    assert fine > 0.2
    alone = refined_object(hand, solid, ws, tol=0.02, per_joint=3, sizes=sizes, restarts=0)
    assert alone.converged and float(alone.radius[0]) < 0.8 * fine  # the failure the restarts are for
    once = refined_object(hand, solid, ws, tol=0.02, per_joint=3, sizes=sizes, restarts=1)
    r1, e1 = float(once.radius[0]), float(once.radius_err[0])
    assert not once.converged and r1 - e1 <= float(alone.radius[0]) + 1e-12 and r1 >= 0.95 * fine
    res = refined_object(hand, solid, ws, tol=0.02, per_joint=3, sizes=sizes)
    r, e = float(res.radius[0]), float(res.radius_err[0])
    assert res.converged and e <= 0.02 * r
    assert fine <= r + e and r >= 0.99 * fine, (r, e, fine)


def test_an_unconverged_run_keeps_its_upper_end_after_a_restart(qf, monkeypatch):
    """The restarts' estimate (module docstring, "Restarts"): a first run left unconverged at 1.0 +- 0.2 (still rising
    at the round cap) and restarts that converge lower, at 0.9 +- 0.001, in another basin: the union's radius is
    1.0, and its estimate keeps the first run's upper end 1.2 (err 0.2, unconverged), not the restart's 0.001."""
    import cagekit.spatial.refine as refine

    hand, solid, ws, sizes = qf
    cube = np.array(list(np.ndindex(*(2,) * 6)), dtype=float) * 2.0 - 1.0  # inradius 1 about the origin
    zero = np.zeros((1, 6))
    runs = {3: (1.0, 0.2, True), 5: (0.9, 0.001, False), 9: (0.9, 0.001, False)}

    def fake(r0, opts, *, live, P, **_):
        r, e, bad = runs[opts["per_joint"]]
        arr = np.full(P, np.nan)
        arr[live] = r
        err = np.full(P, np.nan)
        err[live] = e
        final = {p: [r * cube, zero, zero, zero] for p in live}
        counts = {"evaluated": 0, "checked": 0, "jumps": 0, "undefined": 0}
        return (arr, err, np.ones(P, dtype=np.int64), np.ones((P, 4), dtype=np.int64), np.full(P, bad), counts,
                r0.copy(), final)

    monkeypatch.setattr(refine, "_refine_all", fake)
    res = refine.refined_object(hand, solid, ws, tol=0.02, per_joint=3, sizes=sizes)
    assert res.radius[0] == pytest.approx(1.0, rel=1e-9)
    assert res.radius_err[0] == pytest.approx(0.2, rel=1e-9)
    assert not res.converged and res.n_unconverged == 1


def test_the_estimate_is_the_total_rise_of_the_window():
    """A radius climbing in small steps: the estimate is GROWTH x its rise over the last WINDOW rounds (0.03 for
    three steps of 0.01), not the largest single step; inf before the window is full."""
    from cagekit.spatial.refine import WINDOW, _rise

    assert WINDOW == 3
    assert _rise([0.9, 1.0, 1.01, 1.02, 1.03], 3) == pytest.approx(0.03)
    assert _rise([1.0, 1.0, 1.05, 1.05], 3) == pytest.approx(0.05)
    assert _rise([1.0, 1.01, 1.02], 3) == float("inf")


def test_refined_radius_against_brute_force_grid(qf):
    """Stencil forces with the step check (``forces="stencil"``): from 3 inputs per actuator (9, 9, 27, 27 inputs per
    finger at round 0) the refinement finds at least what a uniform grid of 17 per actuator (289, 289, 4913, 4913
    inputs) finds, to 1%, and not more than 5% beyond it (measured: 0.1790 against 0.1749; the 9-grid gives 0.1481,
    the 5-grid 0.088)."""
    hand, solid, ws, sizes = qf
    res = refined_object(hand, solid, ws, tol=0.02, per_joint=3, sizes=sizes, forces="stencil")
    fine = _checked_uniform(hand, solid, ws, sizes, 17)
    r = float(res.radius[0])
    assert res.converged and res.radius_err[0] <= 0.02 * r
    assert fine > 0.15
    assert r >= 0.99 * fine, (r, fine)
    assert r <= 1.05 * fine, (r, fine)
    # fewer inputs than the 17-grid at every finger
    assert np.all(res.inputs[0] < np.array([289, 289, 4913, 4913]))


def test_stencil_forces_are_the_fields(qf):
    """A refiner's forces of the uniform inputs are the field's own, bit for bit (independent mode)."""
    hand, solid, ws, sizes = qf
    fld = compute_spatial_field(hand, solid, ws, per_joint=3, tendon_inputs=3, sizes=sizes, independent=True)
    pr = PoseRefiner6(fld, 0, 0.0, {"per_joint": 3, "sizes": sizes, "facets": 8, "top": 2, "explore": 0,
                                    "max_level": 10, "forces": "stencil"})
    for k in range(len(hand.fingers)):
        np.testing.assert_array_equal(pr.forces(k, fld.finger_inputs[k]), fld.finger_gradients[k][:, 0])


def test_kept_hulls_give_the_radius_of_the_whole_sets(qf):
    """The refiner keeps each summand's hull between rounds and updates it with the new rows only: after rounds of
    refinement its radius and nearest normals are those of the whole force sets (to 1e-9; qhull's joggle moves
    vertices by ~1e-11 of the scale), and a step check (forces changed in place) drops the kept hulls."""
    from cagekit.spatial.minkowski import minkowski_radius

    hand, solid, ws, sizes = qf
    fld = compute_spatial_field(hand, solid, ws, per_joint=3, tendon_inputs=3, sizes=sizes, independent=True)
    pr = PoseRefiner6(fld, 0, 0.0, {"per_joint": 3, "sizes": sizes, "facets": 8, "top": 2, "explore": 8,
                                    "max_level": 10, "forces": "envelope"})
    for _ in range(4):
        pr.refine()
    r, n = pr.radius(normals=True)
    r_whole, n_whole = minkowski_radius([S.forces for S in pr.sets], batch=8, return_normals=True)
    assert r > 0.1 and abs(r - r_whole) <= 1e-9 * max(1.0, r_whole)
    assert n.shape == n_whole.shape
    pr.step_check(0, np.arange(min(3, len(pr.sets[0].forces))))
    assert pr._hulls[0] is None and pr._memo is None


def test_step_rule():
    """A smooth force or a kink within h / 8 passes; a jump within h / 2 (twice the difference) or beyond it (none
    at h / 2) fails; NaN fails."""
    c1 = np.array([[1.0, -2.0, 0.0, 0.5, 0.0, 3.0]])
    assert resolved(c1, c1)[0]
    s = 0.1  # contact onset at s h ahead of q: c2 / c1 = (1 - 2 s) / (1 - s)
    assert resolved(c1, c1 * (1 - 2 * s) / (1 - s))[0]
    assert not resolved(c1, 2.0 * c1)[0]
    assert not resolved(c1, 0.0 * c1)[0]
    assert not resolved(c1, np.full_like(c1, np.nan))[0]
    # one component off is enough
    c2 = c1.copy()
    c2[0, 5] = 6.0
    assert not resolved(c1, c2)[0]


def test_shared_inputs_round0_is_coupled_sets():
    """The Model B's shared spread input is one summand (inputs (v, the two fingers' other joints)): at round 0 its
    radius is field_radii's (coupled_sets: the union over v of the sums), at the test workspace's two positive
    poses of the 0.3 cube."""
    hand = load_spatial_hand("spatial:model_b")
    solid = parse_solid("cube:side=0.3")
    ws = Workspace.study(solid, n=(3, 3, 2), n_orient=2)
    sizes = [default_sizes(f, BUDGET) for f in hand.fingers]
    fld = compute_spatial_field(hand, solid, ws, per_joint=3, tendon_inputs=3, sizes=sizes, independent=True)
    r = field_radii(fld)
    pos = np.flatnonzero(r > 0)
    assert len(pos) == 2
    for p in pos:
        pr = PoseRefiner6(fld, int(p), r[p], {"per_joint": 3, "sizes": sizes, "facets": 8, "top": 2, "explore": 0,
                                              "max_level": 10, "forces": "stencil"})
        assert [len(s) for s in pr.sets] == [3 ** 5, 27, 27]
        assert abs(float(pr.radius()) - r[p]) <= 1e-9 * r[p]


def test_metric_cli_tol(capsys):
    """``cagekit metric spatial:... --tol`` reports M_avg_err and per-object errors; bad --tol exits 2."""
    import json

    from cagekit.cli.main import main

    assert main(["metric", "spatial:model_qf", "--object", "cube:side=0.3", "--preset", "test", "--tol", "0.05",
                 "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tol"] == 0.05 and out["M_avg_err"] >= 0 and isinstance(out["converged"], bool)
    o = out["objects"][0]
    assert o["mean_radius"] == out["M_avg"] and o["mean_radius_err"] == out["M_avg_err"]
    assert 0 < out["M_avg"] < 0.1
    assert main(["metric", "spatial:model_qf", "--object", "cube:side=0.3", "--preset", "test", "--tol", "2",
                 "--json", "--quiet"]) == 2


def test_rank_cli_tol_ties(capsys):
    """``cagekit rank spatial --tol``: each hand's M_avg_err, and ties only where the intervals overlap."""
    import json

    from cagekit.cli.main import main

    assert main(["rank", "spatial", "--hands", "t42f", "model_qf", "t42", "--object", "cube:side=0.3", "--preset",
                 "test", "--tol", "0.05", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    rows = {r["name"]: r for r in out["hands"]}
    assert out["tol"] == 0.05 and out["hands"][0]["name"] == "model_qf"
    assert rows["model_qf"]["M_avg"] > rows["model_qf"]["M_avg_err"] > 0 or rows["model_qf"]["M_avg_err"] == 0
    # the two T42-like hands have no pose of positive radius: 0 +- 0, tied with each other, not with model_qf
    assert rows["t42"]["M_avg"] == rows["t42f"]["M_avg"] == 0.0
    assert rows["t42"]["tied_with"] == ["t42f"] and rows["model_qf"]["tied_with"] == []


def test_ranking_figure_error_bars_and_ties():
    """With M_avg_err the ranked chart draws error bars and hatches a hand tied with the one before it."""
    import matplotlib

    matplotlib.use("Agg")
    from cagekit.plotting.spatial import ranking_figure

    rows = [{"name": "a", "actuators": 4, "M_avg": 0.10, "M_avg_err": 0.01},
            {"name": "b", "actuators": 5, "M_avg": 0.095, "M_avg_err": 0.01},  # overlaps a: tied
            {"name": "c", "actuators": 6, "M_avg": 0.02, "M_avg_err": 0.001}]
    fig = ranking_figure(rows, preset="test")
    ranked = fig.axes[1]
    bars = [p for p in ranked.patches if p.get_height() > 0]
    assert [bool(b.get_hatch()) for b in bars[:3]] == [False, True, False]
    from matplotlib.container import BarContainer

    bar = next(c for c in ranked.containers if isinstance(c, BarContainer))
    assert bar.errorbar is not None and len(bar.errorbar.lines[2][0].get_segments()) == 3
