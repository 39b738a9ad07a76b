"""The polish of the fast engine's answers (cagekit.energy.polish) against the engine and the reference solver.

On test_fast's randomised sample (fingers of 1 to 3 joints, R and P, five object kinds; 576 (pose, set point)
pairs), polished per (finger, object) over its 3 poses as the adaptive refinement polishes a stencil.
"""

from __future__ import annotations

import numpy as np
import pytest

from cagekit.energy.polish import polish_energy
from tests.energy.test_fast import _agreement_records


def _group(grp):
    """(finger, shape, poses (3, 3), set points (3, n), engine energies (3, 3), engine alphas (3, 3, n)) of one
    (finger, object) group of test_fast's records: 3 set points x 3 poses, set point major."""
    poses = np.array([r["pose"] for r in grp[:3]])
    thetas = np.array([grp[3 * i]["theta"] for i in range(3)])
    E = np.array([[grp[3 * i + p]["fast"] for p in range(3)] for i in range(3)])
    A = np.array([[grp[3 * i + p]["fast_alpha"] for p in range(3)] for i in range(3)])
    return grp[0]["finger"], grp[0]["shape"], poses, thetas, E, A


@pytest.fixture(scope="module")
def polished():
    recs = _agreement_records(independent=True)
    out = []
    for g in range(0, len(recs), 9):  # 3 set points x 3 poses per (finger, object), set point major
        grp = recs[g:g + 9]
        f, shape, poses, thetas, E, A = _group(grp)
        Ep, Ap = polish_energy(f, shape, poses, thetas, E, A)
        for i in range(3):
            for p in range(3):
                r = grp[3 * i + p]
                out.append(dict(r, polish=float(Ep[i, p]), polish_alpha=Ap[i, p]))
    return out


def test_polish_never_raises_an_energy_and_keeps_invalid_poses(polished):
    for r in polished:
        if np.isnan(r["fast"]):
            assert np.isnan(r["polish"])
        else:
            assert r["polish"] <= r["fast"] + 1e-15
            assert r["polish"] >= 0.0


def test_polish_reaches_the_reference_solver(polished):
    """Measured on this sample (522 valid pairs): the engine is within 0.00286 U_max of the reference (p99 0.00208);
    polished, within 2.9e-9 U_max (the optimisers' precision; 4 pairs a few 1e-9 below the reference)."""
    rows = [r for r in polished if np.isfinite(r["fast"]) and r["ref"].valid]
    dev_fast = np.array([abs(r["fast"] - r["ref"].energy) / r["finger"].u_max for r in rows])
    dev = np.array([abs(r["polish"] - r["ref"].energy) / r["finger"].u_max for r in rows])
    below = np.array([(r["ref"].energy - r["polish"]) / r["finger"].u_max for r in rows])
    print(f"{len(rows)} pairs: engine max {dev_fast.max():.3g}, p99 {np.quantile(dev_fast, 0.99):.3g}; polish max "
          f"{dev.max():.3g}, p99 {np.quantile(dev, 0.99):.3g}, median {np.median(dev):.3g}, "
          f"> 1e-6: {np.count_nonzero(dev > 1e-6)}, below the reference by > 1e-9: {np.count_nonzero(below > 1e-9)}")
    assert len(rows) >= 500
    assert dev_fast.max() > 1e-3  # the sample has engine errors to remove
    assert dev.max() <= 1e-8
    assert below.max() <= 1e-8  # never materially below the reference program's optimum


def test_polish_reaches_a_set_point_the_engine_misses_by_a_third_of_u_max():
    """A case from the adaptive refinement of RRP-p0.250-d0.400-phi1.571 (the study's best 3-joint design, circle
    0.275): the engine stops the right finger's first joint at 0.826 rad (energy 2.3156, 0.38 U_max), while the
    straight motion from the open configuration to the set point clears the object (the reference solver: 0).
    Only the coarse component seed reaches it, and only because the set point is a cell of the coarse grid (on
    uniform axes alone the polish stayed at 2.3156: measured)."""
    from cagekit.design.planar import PlanarConfig
    from cagekit.energy.fast import finger_energy
    from cagekit.energy.reference import solve_finger
    from cagekit.geometry.shapes import parse_object

    cfg = PlanarConfig()
    design = {d.id: d for d in cfg.designs()}["RRP-p0.250-d0.400-phi1.571"]
    finger = design.hand().fingers[0]
    shape = parse_object("circle:radius=0.275")
    pose = np.array([[-0.2727272727272727, 0.33333333333333337, 0.0]])
    theta = np.array([[np.pi, 0.5890486225480862, 0.4]])
    E, D = finger_energy(finger, shape, pose, theta, sizes=tuple(cfg.engine_sizes["3"]), independent=True)
    assert E[0, 0] > 0.3 * finger.u_max  # the engine's miss this test is about
    ref = solve_finger(finger, shape, pose[0], theta[0])
    assert ref.energy == 0.0
    Ep, _ = polish_energy(finger, shape, pose, theta, E, D)
    assert Ep[0, 0] <= 1e-8 * finger.u_max


def test_polish_finds_the_narrow_basin_the_reference_solver_finds_on_two_joints():
    """A deciding input of the honesty check's one failing hand (RP-p0.250-d0.231-phi0.393, 0.55 square, pose (3, 2,
    1), the stencil pose below it): the engine settles with the revolute joint at its set point and the prismatic
    joint yielding; the reference solver's optimum has the prismatic joint at its set point and the revolute joint
    yielding 0.036 rad, 0.002 U_max lower.  The polish's coarse grid of (31, 21) missed it, from every start;
    (61, 41) finds it (measured: the same energies as the reference solver to 4e-11 U_max at all 16 such inputs)."""
    from cagekit.design.planar import PlanarConfig
    from cagekit.energy.fast import finger_energy
    from cagekit.energy.reference import solve_finger
    from cagekit.geometry.shapes import parse_object

    cfg = PlanarConfig()
    finger = {d.id: d for d in cfg.designs()}["RP-p0.250-d0.231-phi0.393"].hand().fingers[0]
    shape = parse_object("square:side=0.55")
    pose = np.array([[-0.45454545454545453, 0.6666666666666667, 0.5235987755982988]])
    theta = np.array([[2.04530772, 0.15251058]])
    E, D = finger_energy(finger, shape, pose, theta, sizes=tuple(cfg.engine_sizes["2"]), independent=True)
    ref = solve_finger(finger, shape, pose[0], theta[0])
    assert abs(D[0, 0, 0] - theta[0, 0]) < 1e-9 and ref.displaced[0] < theta[0, 0] - 0.03  # the two basins
    assert E[0, 0] - ref.energy > 1e-3 * finger.u_max
    Ep, Dp = polish_energy(finger, shape, pose, theta, E, D)
    assert abs(Ep[0, 0] - ref.energy) <= 1e-9 * finger.u_max
    assert np.allclose(Dp[0, 0], ref.displaced, atol=1e-6)


def test_polish_of_a_pose_does_not_depend_on_the_poses_polished_with_it():
    """Each (set point, pose) is polished from the engine's answer there alone: bit for bit the same alone or in a
    stencil (here 3 poses and 3 set points of each (finger, object) group of test_fast's sample, 2- and 3-joint
    fingers)."""
    recs = _agreement_records(independent=True)
    checked = 0
    for g in range(0, len(recs), 9):
        f, shape, poses, thetas, E, A = _group(recs[g:g + 9])
        if f.n_joints < 2:
            continue
        together, _ = polish_energy(f, shape, poses, thetas, E, A)
        for i in range(3):
            for p in range(3):
                alone, _ = polish_energy(f, shape, poses[p:p + 1], thetas[i:i + 1], E[i:i + 1, p:p + 1],
                                         A[i:i + 1, p:p + 1])
                assert np.array_equal(alone[0, 0], together[i, p], equal_nan=True)
                checked += np.isfinite(together[i, p]) and together[i, p] > 0
        if checked >= 60:
            break
    assert checked >= 60


def test_the_compiled_sqp_polishes_as_slsqp_does(polished):
    """The polish's local solver (cagekit.energy.local_sqp, SLSQP only where it does not converge) against scipy's
    SLSQP alone on the same sample: never more than 1e-8 U_max worse; measured: at most 1.7e-9 worse, 2 pairs
    differ by more than 1e-9."""
    import cagekit.energy.polish as polish

    recs = _agreement_records(independent=True)
    by_pair = {}
    for g in range(0, len(recs), 9):
        f, shape, poses, thetas, E, A = _group(recs[g:g + 9])
        if f.n_joints < 2:
            continue
        old = polish.SOLVER
        try:
            polish.SOLVER = "slsqp"
            base, _ = polish_energy(f, shape, poses, thetas, E, A)
        finally:
            polish.SOLVER = old
        by_pair[g] = (base, f.u_max)
    worse = []
    contact = 0
    for g, (base, u) in by_pair.items():
        mine = np.array([[r["polish"] for r in polished[g + 3 * i:g + 3 * i + 3]] for i in range(3)])
        ok = np.isfinite(base)
        assert np.array_equal(ok, np.isfinite(mine))
        worse.append(((mine - base) / u)[ok])
        contact += int(np.count_nonzero(base[ok] > 0))
    worse = np.concatenate(worse)
    assert contact >= 150
    assert worse.max() <= 1e-8
