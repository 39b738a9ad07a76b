"""The engine's ``independent`` mode (issue #17, item 1): U*(theta, q) a function of the set point and the pose
alone, bit for bit the same whether theta is evaluated alone, inside a uniform grid of set points, or among a
random list of other set points; and the mode's accuracy against the reference solver.

Planar fingers (fully actuated: cagekit.energy.fast, 1-3 joints, R and P; tendon-coupled:
cagekit.energy.tendon) here; spatial ones in tests/spatial/test_setpoint_independence.py.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import cagekit as ck
from cagekit.constants import FAST_TOL_MAX, FAST_TOL_P99
from cagekit.energy import finger_energy
from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
from tests.energy.test_fast import _agreement_records, _err
from tests.common import CIRCLE, SQUARE, random_finger, random_pose, random_setpoint


def uniform_setpoints(lo, hi, per_joint: int) -> np.ndarray:
    """The Cartesian product of ``per_joint`` evenly spaced values per joint (hard stops included)."""
    axes = [np.linspace(a, b, per_joint) for a, b in zip(lo, hi)]
    return np.array(list(itertools.product(*axes)), dtype=float)


def batches(rng, targets: np.ndarray, uniform: np.ndarray, others: np.ndarray):
    """The batches in which ``targets`` (T, n) are evaluated, with each target's row in each: the uniform grid
    with the targets not on it appended, and the targets interleaved at random among ``others``, shuffled."""
    grid = np.concatenate([uniform, targets])
    rows_grid = len(uniform) + np.arange(len(targets))
    mixed = np.concatenate([others, targets])
    perm = rng.permutation(len(mixed))
    mixed = mixed[perm]
    rows_mixed = np.argsort(perm)[len(others):]
    return [(grid, rows_grid), (mixed, rows_mixed)]


def contact_poses(energy, candidates: np.ndarray, n_contact: int, n_other: int) -> np.ndarray:
    """``n_contact`` of the candidate poses where some set point touches (``energy`` (S, P) of the candidates,
    largest energy first) and ``n_other`` others (free or invalid)."""
    top = np.nan_to_num(np.nanmax(np.where(np.isnan(energy), -1.0, energy), axis=0), nan=-1.0)
    order = np.argsort(-top, kind="stable")
    touch = [i for i in order if top[i] > 1e-9][:n_contact]
    rest = [i for i in range(len(candidates)) if i not in touch][:n_other]
    return candidates[touch + rest]


def assert_independent(solve, rng, targets, uniform, others, n_poses):
    """``solve(setpoints) -> (energy (S, P), displaced (S, P, n))`` gives each target the same energy and
    displaced configuration, bit for bit, alone and in each batch of :func:`batches`.  Returns the alone
    energies (T, P) (to check that the sample exercises contact)."""
    alone = [solve(t[None]) for t in targets]
    E1 = np.concatenate([e for e, _ in alone])
    D1 = np.concatenate([d for _, d in alone])
    assert E1.shape == (len(targets), n_poses)
    for batch, rows in batches(rng, targets, uniform, others):
        E, D = solve(batch)
        assert np.array_equal(E[rows], E1, equal_nan=True), np.nanmax(np.abs(E[rows] - E1))
        assert np.array_equal(D[rows], D1, equal_nan=True), np.nanmax(np.abs(D[rows] - D1))
    return E1


# --- fully actuated planar fingers ------------------------------------------------------------------------
FINGERS = ["R", "P", "RR", "PR", "RP", "RRR", "RPR", "PRR"]


@pytest.mark.parametrize("shape", [CIRCLE, SQUARE], ids=["circle", "square"])
@pytest.mark.parametrize("types", FINGERS)
def test_planar_setpoint_alone_in_a_grid_and_among_others(types, shape):
    rng = np.random.default_rng([17, len(types), sum(map(ord, types)), int(shape is SQUARE)])
    f = random_finger(rng, types=types)
    n = f.n_joints
    per = {1: 9, 2: 5, 3: 3}[n]
    uniform = uniform_setpoints(f.lo, f.hi, per)
    candidates = np.array([random_pose(rng, f, shape) for _ in range(40)])
    poses = contact_poses(finger_energy(f, shape, candidates, uniform, independent=True)[0], candidates, 6, 2)
    # Targets: set points on the uniform grid, random ones (a joint in five at its upper stop) and one just
    # below a grid value (where insertion would have added a value a hair from a grid one).
    on_grid = uniform[rng.choice(len(uniform), 2, replace=False)]
    off = np.array([random_setpoint(rng, f) for _ in range(4)])
    hair = uniform[-2] - 1e-7 * (f.hi - f.lo)
    targets = np.concatenate([on_grid, off, np.clip(hair, f.lo, f.hi)[None]])
    others = np.array([random_setpoint(rng, f) for _ in range(10)])

    def solve(sp):
        return finger_energy(f, shape, poses, sp, independent=True)

    E = assert_independent(solve, rng, targets, uniform, others, len(poses))
    assert np.sum(E > 1e-9) >= 3, "the sample must exercise contact"


def test_planar_field_independent_of_its_setpoint_list(hand_t42f):
    """compute_field(independent=True): the energies of a set point shared by two fields with different set-point
    lists are identical, and the field records the mode."""
    shape = ck.circle(0.15)
    grid = PoseGrid.default(hand_t42f, shape, 7, 6, 2)
    sps = setpoint_grid(hand_t42f, 4)
    rng = np.random.default_rng(3)
    shared = [5, 10, 15]  # (set point rows of the 4 x 4 grid; the last one fully closed)
    extra = [np.concatenate([s[shared], f.lo + rng.uniform(0, 1, (5, f.n_joints)) * (f.hi - f.lo)])
             for s, f in zip(sps, hand_t42f.fingers)]
    a = compute_field(hand_t42f, shape, grid, finger_setpoints=sps, displaced=True, independent=True)
    b = compute_field(hand_t42f, shape, grid, finger_setpoints=extra, displaced=True, independent=True)
    assert a.meta == {"independent": True}
    assert compute_field(hand_t42f, shape, grid, finger_setpoints=sps).meta == {}
    touched = 0
    for k in range(len(hand_t42f.fingers)):
        assert np.array_equal(a.finger_energy[k][shared], b.finger_energy[k][:3], equal_nan=True)
        assert np.array_equal(a.finger_displaced[k][shared], b.finger_displaced[k][:3], equal_nan=True)
        touched += np.sum(a.finger_energy[k][shared] > 1e-9)
    assert touched > 0


# --- tendon-coupled planar finger ---------------------------------------------------------------------------
@pytest.mark.parametrize("shape", [CIRCLE, SQUARE], ids=["circle", "square"])
def test_planar_tendon_setpoint_alone_in_a_grid_and_among_others(shape):
    f = ck.load_hand("builtin:t42").fingers[0]
    assert f.coupling is not None
    rng = np.random.default_rng([18, int(shape is SQUARE)])
    uniform = np.linspace(0.0, 1.0, 9)[:, None]
    candidates = np.array([random_pose(rng, f, shape) for _ in range(40)])
    poses = contact_poses(finger_energy(f, shape, candidates, uniform)[0], candidates, 6, 2)
    targets = np.concatenate([uniform[[3, 8]], rng.uniform(0.0, 1.0, (4, 1))])
    others = rng.uniform(0.0, 1.0, (10, 1))

    def solve(sp):
        return finger_energy(f, shape, poses, sp, independent=True)

    E = assert_independent(solve, rng, targets, uniform, others, len(poses))
    assert np.sum(E > 1e-9) >= 3
    # This engine never depended on the batch: the default mode gives the same numbers.
    e0, d0 = finger_energy(f, shape, poses, targets)
    e1, d1 = solve(targets)
    assert np.array_equal(e0, e1, equal_nan=True) and np.array_equal(d0, d1, equal_nan=True)


# --- accuracy of the independent mode against the reference solver -----------------------------------------
# The sample of tests/energy/test_fast.py (test_agreement_*): fingers of 1-3 joints, R and P, against random
# shapes, 3 poses x 3 set points per (finger, object), the same seeds; the same stated tolerances
# (FAST_TOL_MAX per pair, FAST_TOL_P99 for the 99th percentile, fractions of U_max).
@pytest.fixture(scope="module")
def agreement():
    return _agreement_records(independent=True)


def test_independent_mode_against_the_reference(agreement):
    valid = [r for r in agreement if r["ref"].valid]
    assert len(agreement) >= 500 and sum(r["ref"].energy > 0 for r in valid) >= 200
    for r in agreement:
        assert np.isnan(r["fast"]) == (not r["ref"].valid)
    errs = np.array([_err(r) for r in valid])
    assert errs.max() <= FAST_TOL_MAX, errs.max()
    assert np.percentile(errs, 99) <= FAST_TOL_P99, np.percentile(errs, 99)
    for r in valid:  # admissible: below the set point, above the open stop, U = w . (theta - alpha)
        f, a, th = r["finger"], r["fast_alpha"], r["theta"]
        assert np.all(a <= th + 1e-12) and np.all(a >= f.lo - 1e-12)
        assert abs(r["fast"] - max(0.0, f.weights @ (th - a))) <= 1e-9
