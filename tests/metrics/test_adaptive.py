"""Adaptive per-pose refinement of the planar scores (cagekit.metrics.adaptive, issue 17 items 2-3).

Small cases: fingers of 1, 2 and 3 joints (R-p0.125-d0.062, RR-p0.500-d0.400, RRP-p0.250-d0.400-phi1.571 of
the planar study), a circle and a square, on the study's pose grid at 12 x 6 positions (3 orientations for
the square), coarse engine grids.  The reference at each refined pose is the **union** of the refinement's
own inputs and a fine uniform grid of inputs (``uniform_radii(..., union=...)``): a lower bound of the
continuous radius at least as large as either, so ``reference - refined`` is what a global fine sample
finds beyond the refinement; the estimate must cover it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cagekit.design.planar import PlanarConfig, study_grid
from cagekit.energy.field import PoseGrid, compute_field
from cagekit.energy.grids import finger_setpoint_grid
from cagekit.geometry.shapes import parse_object
from cagekit.metrics.adaptive import refined_scores, start_per_joint
from cagekit.metrics.adaptive_hull import nearest_facets
from cagekit.metrics.adaptive_lattice import FingerSet
from cagekit.metrics.adaptive_reference import uniform_radii
from cagekit.metrics.adaptive_stencil import PoseStencil
from cagekit.metrics.adaptive_verify import minkowski_vertex_sums
from cagekit.metrics.ball import minkowski_ball_radius
from cagekit.metrics.radii import gradient_dims
from cagekit.metrics.scores import field_scores

SIZES = {1: (257,), 2: (49, 25), 3: (25, 13, 13)}  # the planar study's engine grids
TOL = 0.01

#: name: (design, object, orientations, reference set points per joint: plain, caging (0: the caging radius is 0),
#: refinement rounds at most).  Every case but the 3-joint square converges within the default 24 rounds with the
#: deciding inputs verified (``verify="polish"``, the default); the 3-joint square did with the 3-round window
#: before session 16 and keeps some poses at the cap with the 4-round one (it says so: ``converged`` False).
#: Without verification the 3-joint cases do not (their refined radii keep rising on the engine's force errors,
#: docs/design.md, "Adaptive per-pose refinement (issue 17)").
CASES = {
    "1-joint circle": ("R-p0.125-d0.062", "circle:radius=0.15", 1, 2049, 0, 24),
    "1-joint square": ("R-p0.125-d0.062", "square:side=0.3", 3, 2049, 0, 24),
    "2-joint circle": ("RR-p0.500-d0.400", "circle:radius=0.275", 1, 129, 33, 24),
    "3-joint circle": ("RRP-p0.250-d0.400-phi1.571", "circle:radius=0.275", 1, 17, 9, 24),
    "3-joint square": ("RRP-p0.250-d0.400-phi1.571", "square:side=0.55", 3, 13, 7, 24),
}

#: The cases every pose of which converges within 24 rounds.
CONVERGES = {"1-joint circle", "1-joint square", "2-joint circle", "3-joint circle"}


def _hand(design_id):
    return next(d for d in PlanarConfig().designs() if d.id == design_id).hand()


def _setup(name):
    """Hand, object, the study's pose grid at 12 x 6 positions (x window 3..8 for 3-joint fingers), engine sizes."""
    did, obj, nb, *_ = CASES[name]
    hand, shape = _hand(did), parse_object(obj)
    grid = study_grid(shape, 12, 6, nb)
    if hand.fingers[0].n_joints == 3:
        # x window 3..8 (4..6 and y 2..3 for the square, whose 3 orientations cost 3x: the test's time)
        grid = PoseGrid(grid.x[3:9], grid.y[:4], grid.beta) if nb == 1 else PoseGrid(grid.x[4:7], grid.y[2:4], grid.beta)
    return hand, shape, grid, [SIZES[f.n_joints] for f in hand.fingers]


#: Poses per case checked against the reference (the largest refined radii, and the first zero one).
N_CHECK = 3


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    """The case, its refinement at TOL with the per-pose states, and the union references of a few poses."""
    name = request.param
    hand, shape, grid, sizes = _setup(name)
    refiners = []
    _, _, _, n_plain, n_cage, rounds = CASES[name]
    res = refined_scores(hand, shape, grid, tol=TOL, sizes=sizes, keep_refiners=refiners, max_rounds=rounds)
    d = gradient_dims(shape, grid)
    order = sorted(refiners, key=lambda pr: -pr.r[-1])
    check = order[:N_CHECK] + [pr for pr in order[N_CHECK:] if pr.r[-1] == 0.0][:1]
    rows = []
    for pr in check:
        r, rc, _ = uniform_radii(pr.field, pr.pose, n_plain, d=d, sizes=sizes, cage=n_cage == 0, union=pr,
                                 verify=res.verify)
        if n_cage:
            rc = uniform_radii(pr.field, pr.pose, n_cage, d=d, sizes=sizes, union=pr, verify=res.verify)[1]
        rows.append((pr.pose, r, 0.0 if n_cage == 0 else rc))
    return name, res, rows, refiners


# --- the lattice and the stencil ----------------------------------------------------------------------
def test_lattice_starts_from_the_uniform_set_points_and_refines_on_it():
    hand = _hand("RRP-p0.250-d0.400-phi1.571")
    f = hand.fingers[0]
    sp = finger_setpoint_grid(f, 4)
    S = FingerSet(f.input_lo, f.input_hi, 4, sp, np.zeros((len(sp), 2)), np.zeros((len(sp), 4, 2)))
    assert np.array_equal(S.value(S.m), sp)  # bit for bit the uniform grid's values
    nb = S.neighbours(0, 1)  # the corner (lo, lo, lo): 7 of its 26 neighbours lie in the range
    th = S.value(S.missing(nb))
    assert len(th) == 7 and np.all(th >= f.input_lo) and np.all(th <= f.input_hi)
    h = (f.input_hi - f.input_lo) / 3
    assert np.allclose(np.unique(np.round(th - f.input_lo, 12), axis=0).max(axis=0), h / 2)
    top = S.neighbours(len(sp) - 1, 3)
    assert np.array_equal(S.value(top[:1]), f.input_hi[None])  # the closed stop exactly


def test_stencil_forces_equal_the_fields_gradient():
    hand, shape, grid, sizes = _setup("3-joint square")
    pj = start_per_joint(None, hand)
    sps = [finger_setpoint_grid(f, k) for f, k in zip(hand.fingers, pj)]
    fld = compute_field(hand, shape, grid, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False,
                        independent=True)
    d = gradient_dims(shape, grid)
    for pose in np.argwhere(fld.valid)[:4]:
        st = PoseStencil(fld, tuple(pose), d, sizes)
        for k in range(2):
            g, _ = st.evaluate(k, sps[k])
            want = np.nan_to_num(fld.finger_gradients[k][(slice(None),) + tuple(pose)][:, :d])
            # finger 0 is computed by the engine in both; the field mirrors finger 1 from finger 0
            assert np.array_equal(g, want) if k == 0 else np.allclose(g, want, rtol=0, atol=1e-9)


# --- round 0 and monotonicity ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["2-joint circle", "3-joint square"])
def test_round_zero_is_field_scores_of_the_uniform_inputs(name):
    hand, shape, grid, sizes = _setup(name)
    res = refined_scores(hand, shape, grid, sizes=sizes, max_rounds=0)
    pj = start_per_joint(None, hand)
    sps = [finger_setpoint_grid(f, k) for f, k in zip(hand.fingers, pj)]
    fld = compute_field(hand, shape, grid, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False,
                        independent=True)
    want = field_scores(fld)
    assert np.array_equal(res.radius, want.radius, equal_nan=True)
    assert np.array_equal(res.cage_radius, want.cage_radius, equal_nan=True)
    assert (res.H_O, res.mean_radius, res.mean_cage_radius, res.Q) == (want.H_O, want.mean_radius,
                                                                        want.mean_cage_radius, want.Q)
    assert math.isinf(res.H_O_err) and res.to_dict()["H_O_err"] is None  # no estimate without a refinement


def test_refined_radii_are_the_radii_of_verified_inputs(case):
    name, res, rows, refiners = case
    assert res.verify == "polish" and res.verified_evaluations > 0
    assert refiners and any(pr.r[-1] > 0 for pr in refiners)
    for pr in refiners:
        assert np.all(np.asarray(pr.rc) <= np.asarray(pr.r) + 1e-12)
        if len(pr.r) == 1:
            continue
        # the reported radii are those of the pose's own sets, whose nearest facets only verified inputs span
        A, B = pr.sets
        assert pr.r[-1] == minkowski_ball_radius([A.forces, B.forces])
        if pr.r[-1] > 0 and pr.cage_pts is not None and len(pr.cage_pts) > pr.d:
            assert pr.rc[-1] == nearest_facets(pr.cage_pts, 1)[0]
        assert pr.incomplete or pr.verify() == 0  # the loop ended on verified facets, or says it did not
    # converged means every pose met its stopping rule; the 1- and 2-joint cases do within 24 rounds
    floors = [0.1 * np.nanmean(res.uniform.radius[np.isfinite(res.radius)]),
              0.1 * np.nanmean(res.uniform.cage_radius[np.isfinite(res.radius)])]
    v = np.isfinite(res.radius)
    met = ((res.radius_err[v] <= TOL * np.maximum(res.radius[v], floors[0]))
           & (res.cage_radius_err[v] <= TOL * np.maximum(res.cage_radius[v], floors[1])))
    assert res.n_unconverged == np.count_nonzero(~met) and res.converged == bool(met.all())
    assert res.converged == (name in CONVERGES)


# --- accuracy and the estimate --------------------------------------------------------------------------
def test_estimate_covers_what_a_fine_uniform_grid_adds(case):
    name, res, rows, _ = case
    for pose, ref_r, ref_rc in rows:
        for ref, got, err in ((ref_r, res.radius[pose], res.radius_err[pose]),
                              (ref_rc, res.cage_radius[pose], res.cage_radius_err[pose])):
            assert ref >= got - err - 1e-12  # the union contains the refined inputs (verification may lower both)
            assert ref - got <= err + 1e-9, (name, pose, ref, got, err)


def test_score_within_its_estimate_and_one_percent_of_the_reference(case):
    name, res, rows, _ = case
    for k, key in ((1, "radius"), (2, "cage_radius")):
        ref = sum(row[k] for row in rows)
        got = sum(getattr(res, key)[row[0]] for row in rows)
        err = sum(getattr(res, key + "_err")[row[0]] for row in rows)
        assert ref - got <= err + 1e-9, (name, key, ref, got, err)
        assert ref - got <= 0.01 * ref + 1e-12, (name, key, ref, got)
    # the score's estimate is the per-pose estimates over the score's normalisation, below the tolerance
    valid = np.isfinite(res.radius)
    assert res.H_O_err == pytest.approx(np.sum(res.cage_radius_err[valid]) / (res.Q * _u_max(name)), rel=1e-12)
    if not res.converged:
        return
    # converged: every pose within TOL of max(r, 0.1 x the round-0 mean), so the sum within TOL (sum r + 0.1 sum r0)
    assert res.mean_radius_err <= TOL * (res.mean_radius + 0.1 * res.uniform.mean_radius) + 1e-15
    assert res.mean_cage_radius_err <= TOL * (res.mean_cage_radius + 0.1 * res.uniform.mean_cage_radius) + 1e-15


def _u_max(name):
    return float(_hand(CASES[name][0]).u_max)


# --- verification against the reference solver ------------------------------------------------------------
def test_deciding_forces_agree_with_the_reference_solver(case):
    """At the pose of largest refined radius, the set points spanning the facets nearest the origin (of the plain and
    of the caging set) have forces equal to the reference solver's on the same stencil: the refined radius is the
    physical model's, not the fast engine's (whose forces there are up to 0.3 r off, docs/design.md)."""
    name, res, _, refiners = case
    pr = max(refiners, key=lambda p: p.r[-1])
    A, B = pr.sets
    va, vb, sums = minkowski_vertex_sums(A.forces, B.forces)
    act = nearest_facets(sums, 2)[1]
    ids = [set(va[act // len(vb)].tolist()), set(vb[act % len(vb)].tolist())]
    if pr.cage_pts is not None and len(pr.cage_pts) > pr.d and pr.rc[-1] > 0:
        for a, b in pr.cage_pairs[nearest_facets(pr.cage_pts, 2)[1]].tolist():
            ids[0].add(a)
            ids[1].add(b)
    worst = 0.0
    for k, S in enumerate(pr.sets):
        idx = np.array(sorted(ids[k]), dtype=np.int64)
        assert S.exact[idx].all()
        g, _ = pr.stencil.evaluate(k, S.theta[idx], "reference")
        worst = max(worst, float(np.max(np.abs(g - S.forces[idx]))))
    # measured: at most 3.8e-5 r (the two optimisers' precisions over a stencil spacing); 0.1 tol
    assert worst <= 0.1 * TOL * pr.r[-1], (name, worst, pr.r[-1])


def test_reference_stencil_takes_the_reference_starts_at_a_joint_limit(monkeypatch):
    """A set point just below two joints' upper limits (one 2**-16 lattice step) and on the third's lower limit, on
    a finger of three prismatic joints: the reference solver's default 6 SLSQP starts end 0.024 U_max above the
    optimum at one stencil pose (measured: 1.98406 against 1.96027), so its force there is 0.14 off.  With
    ``REFERENCE_STARTS`` = 30, as the honesty check runs it (benchmarks/adaptive_honesty.py), the stencil's
    reference forces equal the polish's."""
    from cagekit.energy.reference import solve_finger
    from cagekit.metrics import adaptive_stencil

    hand, shape = _hand("PPP-p0.375-d0.316-phi1.178_1.571_0.000"), parse_object("circle:radius=0.15")
    f = hand.fingers[1]
    step = (f.hi - f.lo) * 2.0 ** -16
    th = np.array([f.hi[0] - step[0], f.hi[1] - step[1], f.lo[2]])
    x = np.linspace(-1.0, 1.0, 12)[4:7]  # the stencil of the honesty check's pose (5, 1) of its 12 x 6 grid
    grid = PoseGrid(x, np.array([1 / 3, 0.5]), np.zeros(1))
    sizes = [SIZES[3]] * 2
    sps = [finger_setpoint_grid(g, 2) for g in hand.fingers]
    fld = compute_field(hand, shape, grid, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False,
                        independent=True)
    assert fld.defined[1, 0, 0] and fld.defined[1, 1, 0]
    st = PoseStencil(fld, (1, 0, 0), 2, sizes)
    E30 = solve_finger(f, shape, st.poses[3], th, starts=30).energy
    assert E30 == pytest.approx(1.9602749, abs=1e-6)
    monkeypatch.setattr(adaptive_stencil, "REFERENCE_STARTS", 30)
    ref, _ = st.evaluate(1, th[None], "reference")
    pol, _ = st.evaluate(1, th[None], "polish")
    assert np.allclose(ref, pol, rtol=0, atol=1e-6), (ref, pol)


def test_without_verification_the_radii_are_monotone():
    hand, shape, grid, sizes = _setup("2-joint circle")
    refiners = []
    res = refined_scores(hand, shape, grid, sizes=sizes, verify=None, max_rounds=4, keep_refiners=refiners)
    assert res.verify is None and res.verified_evaluations == 0
    for pr in refiners:
        assert np.all(np.diff(pr.r) >= 0) and np.all(np.diff(pr.rc) >= 0)
    assert np.all(np.nan_to_num(res.radius) >= np.nan_to_num(res.uniform.radius))
    assert np.all(np.nan_to_num(res.cage_radius) >= np.nan_to_num(res.uniform.cage_radius))


def test_score_stopping_rule_refines_the_score_to_tol_with_less_work():
    """``stop="score"``: the poses of a chunk stop together once its summed estimates are within tol of its summed
    radii.  It never refines more than the per-pose rule, its scores meet tol by their own estimates, and the two
    rules' scores agree within the sum of their estimates.  Measured on this case: 68,771 engine evaluations and 10
    rounds against 84,154 and 14; H_O 5.4539e-3 +- 0.045e-3 against 5.4592e-3 +- 0.028e-3."""
    from cagekit.errors import UserError

    hand, shape, grid, sizes = _setup("3-joint circle")
    per_pose = refined_scores(hand, shape, grid, tol=TOL, sizes=sizes)
    score = refined_scores(hand, shape, grid, tol=TOL, sizes=sizes, stop="score")
    assert score.converged and score.H_O > 0.0
    assert score.H_O_err <= TOL * score.H_O and score.mean_radius_err <= TOL * score.mean_radius
    assert abs(score.H_O - per_pose.H_O) <= score.H_O_err + per_pose.H_O_err
    assert abs(score.mean_radius - per_pose.mean_radius) <= score.mean_radius_err + per_pose.mean_radius_err
    assert score.engine_evaluations < per_pose.engine_evaluations  # the rule stopped some poses early here
    assert int(np.max(score.rounds)) <= int(np.max(per_pose.rounds))
    with pytest.raises(UserError, match="stop must be"):
        refined_scores(hand, shape, grid, tol=TOL, sizes=sizes, stop="chunk")
