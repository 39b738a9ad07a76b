"""The compiled box component (cagekit.energy.coarse_component) against the NumPy/csgraph search of the reference
solver (cagekit.energy.reference.open_component) on the same coarse grids."""

from __future__ import annotations

import numpy as np

from cagekit.energy.coarse_component import box_component
from cagekit.energy.polish import COARSE
from cagekit.energy.reference import _Problem, open_component
from cagekit.energy.refprogram import coarse_axes_through
from tests.common import random_finger, random_pose, random_setpoint, random_shape


def _numpy_component(finger, shape, pose, axes, theta):
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    below = np.all(mesh <= theta + 1e-12, axis=-1)
    return open_component(finger, shape, pose, axes, mesh, below)


def test_box_component_is_the_reference_component_on_random_fingers_objects_and_set_points():
    """2- and 3-joint random fingers (R and P), five object kinds, 3 poses x 4 set points each, on the polish's
    coarse grids (set point inserted): the same cells, and nothing outside the sub-box below the set point.
    Measured: identical in all 480 cases, 368 with a component of more than one cell and 102 where the
    component is not the whole free sub-box (so the joining test decides)."""
    cases = nontrivial = split = 0
    for n in (2, 3):
        rng = np.random.default_rng([20261221, n])
        for _ in range(20):
            f = random_finger(rng, n)
            shape = random_shape(rng)
            for _ in range(3):
                pose = random_pose(rng, f, shape)
                for _ in range(4):
                    th = random_setpoint(rng, f)
                    axes = coarse_axes_through(f.lo, f.hi, th, COARSE[n])
                    want = _numpy_component(f, shape, pose, axes, th)
                    got, sub = box_component(f, shape, pose, axes, th)
                    sl = tuple(slice(0, len(a)) for a in sub)
                    assert [len(a) for a in sub] == [int(np.count_nonzero(a <= t + 1e-12)) for a, t in zip(axes, th)]
                    outside = want.copy()
                    outside[sl] = False
                    assert not outside.any()
                    assert np.array_equal(got, want[sl])
                    cases += 1
                    nontrivial += got.sum() > 1
                    mesh = np.stack(np.meshgrid(*sub, indexing="ij"), axis=-1)
                    prob = _Problem(f, shape, pose)
                    free = np.array([prob.free(q) for q in mesh.reshape(-1, n)]).reshape(got.shape)
                    split += bool(got.any() and (free & ~got).any())
    print(f"{cases} cases, {nontrivial} with more than one cell, {split} where free cells lie outside the component")
    assert cases == 480
    assert nontrivial >= 100
    assert split >= 20  # the joining test is exercised, not only the free test


def test_box_component_is_empty_when_the_open_configuration_is_not_free():
    rng = np.random.default_rng(5)
    f = random_finger(rng, 2)
    shape = random_shape(rng)
    from cagekit.energy.reference import _Problem
    from cagekit.kinematics.fk import finger_segments

    seg = finger_segments(f, f.lo[None, :])[0, 0]  # the object centred on the open configuration's first link
    pose2 = np.array([(seg[0] + seg[2]) / 2, (seg[1] + seg[3]) / 2, 0.0])
    assert not _Problem(f, shape, pose2).free(f.lo)
    axes = coarse_axes_through(f.lo, f.hi, f.hi, COARSE[2])
    got, _ = box_component(f, shape, pose2, axes, f.hi)
    assert not got.any()
    assert not _numpy_component(f, shape, pose2, axes, f.hi).any()
