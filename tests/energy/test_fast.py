"""The fast engine against the reference solver (randomised) and against analytic edge cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cagekit.constants import FAST_TOL_MAX, FAST_TOL_P99
from cagekit.energy import finger_energy, solve_finger
from cagekit.geometry import circle
from tests.common import CIRCLE, EGG, PENTAGON, RECT, SQUARE, brute_force_energy, grid_step_energy, one_link_finger, \
    random_finger, random_pose, random_setpoint, random_shape

PI = math.pi

# --- randomised agreement ------------------------------------------------------------------------
# Fingers of 1 to 3 joints, R and P (random lengths, sub-ranges, torques in [0.3, 2], prismatic
# direction phi in [0, pi/2], pinion radius 0.15 so K = 6.67), against circles, squares, rectangles,
# random convex polygons and eggs; 3 poses x 3 set points per (finger, object), fixed seeds.
# 16 + 24 + 24 (finger, object) pairs = 576 (pose, set point) pairs; about 10 s on 2 cores.
N_COMBOS = {1: 16, 2: 24, 3: 24}
SEED = 20261213


def _agreement_records(independent: bool = False):
    """The sample's records; ``independent`` runs the engine's batch-independent mode on the same sample
    (tests/energy/test_setpoint_independence.py)."""
    records = []
    for n, combos in N_COMBOS.items():
        rng = np.random.default_rng([SEED, n])
        for _ in range(combos):
            f = random_finger(rng, n)
            shape = random_shape(rng)
            poses = np.array([random_pose(rng, f, shape) for _ in range(3)])
            thetas = np.array([random_setpoint(rng, f) for _ in range(3)])
            E, A = finger_energy(f, shape, poses, thetas, independent=independent)
            for i, th in enumerate(thetas):
                for p, pose in enumerate(poses):
                    ref = solve_finger(f, shape, pose, th)
                    records.append(dict(n=n, finger=f, shape=shape, pose=pose, theta=th, ref=ref,
                                        fast=float(E[i, p]), fast_alpha=A[i, p]))
    return records


@pytest.fixture(scope="module")
def agreement():
    return _agreement_records()


def _describe(r):
    f = r["finger"]
    joints = ", ".join(f"{j.type}(l={j.length:.4g}, range=[{j.range[0]:.4g}, {j.range[1]:.4g}], tau={j.torque:.4g}"
                       + (f", phi={j.angle:.4g})" if j.type == "P" else ")") for j in f.joints)
    return (f"finger base={f.base[0]:.4g} [{joints}] object={r['shape'].spec} pose={np.round(r['pose'], 6).tolist()} "
            f"theta={np.round(r['theta'], 6).tolist()} reference={r['ref'].energy:.6g} fast={r['fast']:.6g} "
            f"(U_max {f.u_max:.4g})")


def _err(r):
    return abs(r["fast"] - r["ref"].energy) / r["finger"].u_max


def test_agreement_sample_is_meaningful(agreement):
    # The sample must exercise contact (energy > 0) and invalid poses, not only free closing.
    assert len(agreement) >= 500
    valid = [r for r in agreement if r["ref"].valid]
    contact = [r for r in valid if r["ref"].energy > 0]
    assert len(contact) >= 200
    assert len(agreement) - len(valid) >= 10
    for n in N_COMBOS:
        assert sum(r["n"] == n for r in contact) >= 30


def test_agreement_validity(agreement):
    # Invalid pose (the object overlaps the open finger): NaN from the fast engine, valid False from
    # the reference; elsewhere both are finite.
    for r in agreement:
        assert math.isnan(r["fast"]) == (not r["ref"].valid), _describe(r)
        assert np.all(np.isnan(r["fast_alpha"])) == (not r["ref"].valid)


@pytest.mark.parametrize("n", sorted(N_COMBOS))
def test_agreement_every_pair_within_max_tolerance(agreement, n):
    # |U_fast - U_ref| <= FAST_TOL_MAX * U_max for every pair (the stated maximum error).
    bad = [r for r in agreement if r["n"] == n and r["ref"].valid and _err(r) > FAST_TOL_MAX]
    assert not bad, "\n".join(_describe(r) for r in bad)


def test_agreement_p99_within_tolerance(agreement):
    # 99th percentile of |U_fast - U_ref| / U_max <= FAST_TOL_P99 (the stated typical error).
    errs = np.array([_err(r) for r in agreement if r["ref"].valid])
    p99 = float(np.percentile(errs, 99))
    worst = sorted((r for r in agreement if r["ref"].valid), key=_err, reverse=True)[:5]
    assert p99 <= FAST_TOL_P99, f"p99 = {p99:.4g}; worst:\n" + "\n".join(_describe(r) for r in worst)


def test_fast_displaced_is_admissible(agreement):
    # The fast engine's configuration is below the set point, above the open stop, and consistent
    # with its energy: U = w . (theta - alpha).
    for r in agreement:
        if not r["ref"].valid:
            continue
        f, a, th = r["finger"], r["fast_alpha"], r["theta"]
        assert np.all(a <= th + 1e-12) and np.all(a >= f.lo - 1e-12), _describe(r)
        assert_allclose(r["fast"], max(0.0, f.weights @ (th - a)), atol=1e-9)


# --- known failure: the joint grid's flood fill leaks past a square's corner ------------------------
# Found with a benchmark-like sample (builtin:t42f, square of side 0.3, 400 random valid pairs, 2
# failing).  On the default (97, 49) grid of the left finger two adjacent grid configurations,
# alpha = (G[39], pi/2) and (G[40], pi/2), are both free (distal-link gap 6e-4), but the distal link
# passes through the square's corner between them (depth 2.8e-3): the flood fill connects the open
# configuration to the far side of the object and the engine reports the set point reached (U = 0).
# The reference solver (181 x 91 coarse grid) does not leak; a 1441 x 721 brute force gives
# U = 1.1507 and 0.4992 (upper bounds within one grid step).  Other grid sizes, e.g. (96, 48) or
# (193, 97), give the right energy.  Checking edge midpoints in the flood fill halves but does not
# remove the error (and costs ~40% CPU); a robust fix needs per-edge certificates (cell gaps and a
# motion bound per joint step), an engine-interface change left to the engine's owner.
LEAK_CASES = [
    # (pose of the square, left-finger set point, reference U*)
    ((-0.13311346, 0.90307244, 1.12553778), (2.2399227, 1.11427531), 1.1487853277),
    ((-0.1428735, 0.92850803, 0.89945265), (1.70220251, 0.73434498), 0.4975915452),
]


@pytest.mark.parametrize("pose,theta,u_ref", LEAK_CASES)
def test_leak_cases_reference_matches_brute_force(left_finger, pose, theta, u_ref):
    sol = solve_finger(left_finger, SQUARE, pose, theta)
    assert_allclose(sol.energy, u_ref, atol=1e-6)
    e_brute, _ = brute_force_energy(left_finger, SQUARE, pose, np.array(theta), (721, 361))
    assert sol.energy <= e_brute + 1e-6 and e_brute - sol.energy <= grid_step_energy(left_finger, (721, 361))


@pytest.mark.parametrize("pose,theta,u_ref", LEAK_CASES)
def test_leak_cases_fast_engine(left_finger, pose, theta, u_ref):
    # Two neighbouring grid cells are both free while the distal link sweeps through the square's
    # corner between them: the engine must not join them (gap bound or sub-step check).
    E, _ = finger_energy(left_finger, SQUARE, np.array([pose]), np.array([theta]))
    assert abs(E[0, 0] - u_ref) <= FAST_TOL_MAX * left_finger.u_max


# --- vectorisation and symmetry ----------------------------------------------------------------
def test_batch_equals_single_evaluations(right_finger):
    rng = np.random.default_rng(5)
    poses = np.array([random_pose(rng, right_finger, SQUARE) for _ in range(4)])
    thetas = np.array([random_setpoint(rng, right_finger) for _ in range(5)])
    E, A = finger_energy(right_finger, SQUARE, poses, thetas)
    assert E.shape == (5, 4) and A.shape == (5, 4, 2)
    for i in range(5):
        for p in range(4):
            e, a = finger_energy(right_finger, SQUARE, poses[p:p + 1], thetas[i:i + 1])
            assert_allclose(e[0, 0], E[i, p], atol=0, equal_nan=True)  # same code path: identical
            assert_allclose(a[0, 0], A[i, p], atol=0, equal_nan=True)


@pytest.mark.parametrize("shape,mirror_beta", [
    (CIRCLE, lambda b: -b), (SQUARE, lambda b: -b), (RECT, lambda b: -b), (EGG, lambda b: PI - b),
])
def test_mirrored_finger_gives_same_energy(hand_t42f, shape, mirror_beta):
    # Left finger, object mirrored x -> -x (beta -> -beta for shapes symmetric about their body y
    # axis, pi - beta for the egg, symmetric about its body x axis): same energies.
    right, left = hand_t42f.fingers
    rng = np.random.default_rng(11)
    poses = np.array([random_pose(rng, right, shape) for _ in range(12)])
    mposes = np.stack([-poses[:, 0], poses[:, 1], mirror_beta(poses[:, 2])], axis=-1)
    thetas = np.array([random_setpoint(rng, right) for _ in range(6)])
    Er, Ar = finger_energy(right, shape, poses, thetas)
    El, Al = finger_energy(left, shape, mposes, thetas)
    assert np.any(Er > 0)
    # Rounding differences can move a bisected contact by ~1e-7 rad.
    assert_allclose(El, Er, atol=1e-6 * right.u_max, equal_nan=True)


# --- edge cases ----------------------------------------------------------------------------------
BASE, TAU = 0.25, 2.0


def _polar(dist, ang, base=BASE):
    return np.array([base + dist * math.cos(ang), dist * math.sin(ang), 0.0])


def test_no_contact_energy_zero_and_displaced_is_theta(right_finger):
    # Poses never touched (beyond reach) and a pose touched only by large set points; for set
    # points that do not reach it: energy exactly 0, displaced == theta.
    thetas = np.array([[0.0, 0.0], [0.3, 0.2], [PI / 2, 0.0], [PI, PI / 2], [2.0, 1.0]])
    far = np.array([[0.25, 1.3, 0.0], [2.0, 0.5, 0.3], [-1.5, 1.0, 1.0]])
    E, A = finger_energy(right_finger, CIRCLE, far, thetas)
    assert np.all(E == 0.0)
    assert_allclose(A, np.broadcast_to(thetas[:, None, :], A.shape), atol=0)
    # Circle above the palm centre: first touched by the proximal link near alpha_1 ~ 1.9.
    near = np.array([[-0.3, 0.4, 0.0]])
    low = np.array([[0.0, 0.0], [0.5, 1.0], [1.0, 0.5], [1.2, PI / 2]])
    E, A = finger_energy(right_finger, CIRCLE, near, low)
    for th in low:
        assert solve_finger(right_finger, CIRCLE, near[0], th).energy == 0.0  # reference agrees
    assert np.all(E == 0.0)
    assert_allclose(A[:, 0, :], low, atol=1e-12)


# One-link analytic first contact (derivation in tests/energy/test_reference.py): circle radius
# 0.2 at distance 0.6, angle pi/3 from the base; side contact for L = 1, fingertip for L = 0.5.
D, R, PHI_C = 0.6, 0.2, PI / 3
ALPHA_SIDE = PHI_C - math.asin(R / D)
ALPHA_TIP = PHI_C - math.acos((D**2 + 0.5**2 - R**2) / (2 * D * 0.5))


@pytest.mark.parametrize("length,alpha_c", [(1.0, ALPHA_SIDE), (0.5, ALPHA_TIP)], ids=["side", "tip"])
def test_one_link_analytic(length, alpha_c):
    f = one_link_finger(length, BASE, TAU)
    thetas = np.array([[0.2], [alpha_c - 1e-3], [PI / 2], [2.5], [PI]])  # pi is the upper hard stop
    E, A = finger_energy(f, circle(R), _polar(D, PHI_C)[None], thetas)
    expected = TAU * np.maximum(thetas[:, 0] - alpha_c, 0.0)  # energy = tau (theta - alpha_c)^+
    # Contacts are bisected to well below 1e-6 rad.
    assert_allclose(E[:, 0], expected, atol=TAU * 1e-6)
    assert_allclose(A[:, 0, 0], np.minimum(thetas[:, 0], alpha_c), atol=1e-6)


def test_contact_at_lower_hard_stop(right_finger):
    # Circle resting on the open proximal link (gap exactly 0): admissible, but joint 1 cannot close
    # at all and stays at its stop 0; joint 2 closes freely.  Energy = w_1 * theta_1 (w_1 = 1).
    pose = np.array([[0.6, 0.15, 0.0]])
    thetas = np.array([[1.2, 0.9], [PI, PI / 2], [0.4, 0.0]])
    E, A = finger_energy(right_finger, CIRCLE, pose, thetas)
    assert_allclose(E[:, 0], thetas[:, 0], atol=1e-9)
    assert_allclose(A[:, 0], np.stack([np.zeros(3), thetas[:, 1]], axis=-1), atol=1e-9)
    ref = solve_finger(right_finger, CIRCLE, pose[0], thetas[0])
    assert_allclose(ref.energy, E[0, 0], atol=1e-6)


@pytest.mark.parametrize("shape,pose", [
    (CIRCLE, (0.4, 0.45, 0.0)), (SQUARE, (0.0, 0.5, 0.3)), (PENTAGON, (-0.2, 0.6, 1.0)), (EGG, (0.6, 0.5, 2.0)),
])
def test_contact_with_setpoint_at_upper_hard_stop(right_finger, shape, pose):
    # theta = hi on both joints (fully closed command), and hi on one joint only.
    thetas = np.array([[PI, PI / 2], [PI, 0.5], [1.5, PI / 2]])
    E, _ = finger_energy(right_finger, shape, np.array([pose]), thetas)
    for i, th in enumerate(thetas):
        ref = solve_finger(right_finger, shape, pose, th)
        assert ref.valid
        assert abs(E[i, 0] - ref.energy) <= FAST_TOL_MAX * right_finger.u_max, (th, E[i, 0], ref.energy)
    assert E[0, 0] > 0


@pytest.mark.parametrize("gap", [-0.01, 0.01], ids=["just-reached", "just-out-of-reach"])
def test_object_at_edge_of_reach_one_link(gap):
    # Circle radius 0.1 straight above the base at distance L + r + gap: for gap < 0 only the
    # fingertip reaches it, at alpha_c = pi/2 - acos((D^2 + L^2 - r^2) / (2 D L)); for gap > 0 never.
    L, r = 1.0, 0.1
    d = L + r + gap
    f = one_link_finger(L, BASE, TAU)
    thetas = np.array([[1.0], [PI / 2], [2.5], [PI]])
    pose = _polar(d, PI / 2)
    E, A = finger_energy(f, circle(r), pose[None], thetas)
    if gap > 0:
        expected = np.zeros(len(thetas))
    else:
        alpha_c = PI / 2 - math.acos((d**2 + L**2 - r**2) / (2 * d * L))
        expected = TAU * np.maximum(thetas[:, 0] - alpha_c, 0.0)
    assert_allclose(E[:, 0], expected, atol=TAU * 1e-6)
    for i, th in enumerate(thetas):
        assert_allclose(solve_finger(f, circle(r), pose, th).energy, expected[i], atol=TAU * 1e-6)


@pytest.mark.parametrize("gap", [-0.01, 0.01], ids=["just-reached", "just-out-of-reach"])
def test_object_at_edge_of_reach_two_link(right_finger, gap):
    # Circle radius 0.15 straight above the base at distance (0.63 + 0.37) + r + gap.  For gap < 0
    # the straight finger's tip (reach 1) dips 0.01 into it: set points that keep the distal joint
    # nearly straight are blocked just before pi/2; flexing the distal joint to 0.4 shortens the
    # reach to 0.98 and the finger passes under the object.
    pose = np.array([BASE, 1.0 + 0.15 + gap, 0.0])
    thetas = np.array([[PI / 2, 0.0], [PI / 2, 0.02], [1.45, 0.0], [PI / 2, 0.4], [2.0, 0.4], [PI, PI / 2]])
    E, _ = finger_energy(right_finger, CIRCLE, pose[None], thetas)
    refs = np.array([solve_finger(right_finger, CIRCLE, pose, th).energy for th in thetas])
    if gap > 0:
        assert np.all(E == 0.0) and np.all(refs == 0.0)
    else:
        assert np.all(refs[:2] > 0) and np.all(refs[2:] == 0.0)
        assert_allclose(E[:, 0], refs, atol=FAST_TOL_MAX * right_finger.u_max)
        assert np.all(E[2:, 0] == 0.0)


def test_invalid_pose_nan_and_reference_invalid(right_finger):
    poses = np.array([[0.6, 0.05, 0.0], [1.0, 0.0, 0.7]])  # both overlap the open finger (y = 0)
    thetas = np.array([[0.5, 0.5], [PI, PI / 2]])
    E, A = finger_energy(right_finger, SQUARE, poses, thetas)
    assert np.all(np.isnan(E)) and np.all(np.isnan(A))
    for p in poses:
        for th in thetas:
            ref = solve_finger(right_finger, SQUARE, p, th)
            assert not ref.valid and math.isnan(ref.energy)
