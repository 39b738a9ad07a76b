"""The engine's ``independent`` mode for spatial fingers (issue #17, item 1): U*(theta, q) the same, bit for bit,
whether theta is evaluated alone, inside a uniform grid of set points or among random others, for a DH finger,
a general-chain finger and a tendon-coupled finger (with and without a spread joint); and the mode's accuracy
against the spatial reference solver.  Planar fingers: tests/energy/test_setpoint_independence.py."""

from __future__ import annotations

import numpy as np
import pytest

from cagekit.spatial import cube, load_spatial_hand
from cagekit.spatial.chain import ChainFinger, dh_as_chain
from cagekit.spatial.engine import finger_energy
from cagekit.spatial.field import Workspace, compute_spatial_field, finger_inputs
from cagekit.spatial.objects import box, sphere
from tests.energy.test_setpoint_independence import assert_independent, contact_poses, uniform_setpoints
from tests.spatial.common import random_dh_finger, random_pose_near
from tests.spatial.test_engine import check_against_the_reference


def _check(f, solid, rng, uniform, targets, others, sizes=None, n_contact=5, n_other=2):
    candidates = np.array([random_pose_near(rng, f, solid) for _ in range(30)])
    e, _ = finger_energy(f, solid, candidates, uniform, sizes=sizes, independent=True)
    poses = contact_poses(e, candidates, n_contact, n_other)

    def solve(sp):
        return finger_energy(f, solid, poses, sp, sizes=sizes, independent=True)

    E = assert_independent(solve, rng, targets, uniform, others, len(poses))
    assert np.sum(E > 1e-9) >= 3, "the sample must exercise contact"


def _random_inputs(rng, lo, hi, k):
    return lo + rng.uniform(0.0, 1.0, (k, len(lo))) * (hi - lo)


@pytest.mark.parametrize("types,solid", [("RR", cube(0.3)), ("RPR", sphere(0.15)), ("PRR", box(0.35, 0.2, 0.15))],
                         ids=["RR-cube", "RPR-sphere", "PRR-box"])
def test_dh_finger_setpoint_alone_in_a_grid_and_among_others(types, solid):
    rng = np.random.default_rng([17, len(types), sum(map(ord, types))])
    f = random_dh_finger(rng, types=types, radius=0.04)
    uniform = uniform_setpoints(f.lo, f.hi, 3 if f.n_joints == 3 else 5)
    targets = np.concatenate([uniform[rng.choice(len(uniform), 2, replace=False)], _random_inputs(rng, f.lo, f.hi, 4)])
    _check(f, solid, rng, uniform, targets, _random_inputs(rng, f.lo, f.hi, 8), sizes=(21, 17, 15)[:f.n_joints])


def test_chain_finger_setpoint_alone_in_a_grid_and_among_others():
    # A Model B finger (slider, two hinges) written as a general chain (frames and axes).
    f = dh_as_chain(load_spatial_hand("spatial:model_b").fingers[0])
    assert isinstance(f, ChainFinger)
    rng = np.random.default_rng(21)
    uniform = uniform_setpoints(f.lo, f.hi, 3)
    targets = np.concatenate([uniform[[13, 26]], _random_inputs(rng, f.lo, f.hi, 4)])
    _check(f, cube(0.3), rng, uniform, targets, _random_inputs(rng, f.lo, f.hi, 8), sizes=(7, 19, 9))


@pytest.mark.parametrize("hand,k,sizes", [("spatial:model_o", 0, (9, 39, 17)), ("spatial:t42", 0, (97, 49))],
                         ids=["spread+tendon", "tendon"])
def test_coupled_finger_setpoint_alone_in_a_grid_and_among_others(hand, k, sizes):
    f = load_spatial_hand(hand).fingers[k]
    assert f.coupling is not None
    rng = np.random.default_rng([22, f.n_lead])
    uniform = finger_inputs(f, per_joint=3, tendon_inputs=5)
    lo, hi = f.input_lo, f.input_hi
    # Random inputs: lead set points between the lead axis's grid values (where insertion used to act).
    targets = np.concatenate([uniform[[len(uniform) // 2, len(uniform) - 1]], _random_inputs(rng, lo, hi, 4)])
    _check(f, cube(0.3), rng, uniform, targets, _random_inputs(rng, lo, hi, 8), sizes=sizes)


def test_spatial_field_independent_of_its_input_list():
    hand = load_spatial_hand("spatial:t42f")
    solid = cube(0.3)
    ws = Workspace.default(solid, (3, 3, 2), n_orient=2)
    rng = np.random.default_rng(4)
    a_in = [finger_inputs(f, per_joint=4) for f in hand.fingers]
    shared = [5, 10, 15]
    b_in = [np.concatenate([u[shared], _random_inputs(rng, f.lo, f.hi, 4)]) for u, f in zip(a_in, hand.fingers)]
    sizes = [(41, 21)] * len(hand.fingers)
    a = compute_spatial_field(hand, solid, ws, inputs=a_in, sizes=sizes, independent=True)
    b = compute_spatial_field(hand, solid, ws, inputs=b_in, sizes=sizes, independent=True)
    assert a.meta == {"independent": True}
    touched = 0
    for ea, eb in zip(a.finger_energy, b.finger_energy):
        assert np.array_equal(ea[shared], eb[:3], equal_nan=True)
        touched += np.sum(ea[shared] > 1e-9)
    assert touched > 0


def test_independent_mode_against_the_reference():
    """The sample and tolerances of tests/spatial/test_engine.py::test_fast_engine_against_the_reference (random
    1-3 joint DH fingers, cubes, boxes, spheres; SPATIAL_TOL_* of U_max), in the independent mode."""
    check_against_the_reference(independent=True)


@pytest.mark.xfail(strict=True, reason="independent mode's cost: a lead set point between lead grid values is not "
                   "inserted, so the open component is cut at the grid value below it (measured U* = 0.15 U_max "
                   "where the reference and the default mode give 0)")
def test_independent_spread_set_point_between_grid_values():
    # The case of tests/spatial/test_tendon.py::test_spread_set_point_between_grid_values, independent mode.
    f = load_spatial_hand("spatial:model_o").fingers[0]
    pose = np.array([-0.8377, -0.6832, 0.4336, -2.7988, 0.1307, -0.9321])
    u = np.array([0.4844, 1.0])
    e, _ = finger_energy(f, cube(0.3), pose[None], u[None], independent=True)
    assert e[0, 0] <= 1e-6 * f.u_max
