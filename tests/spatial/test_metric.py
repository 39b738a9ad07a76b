"""The 6-D Minkowski-sum radius against qhull on the full sum and analytic cases; gradients; M_avg."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cagekit.metrics import inscribed_ball_radius
from cagekit.metrics.ball import full_sum
from cagekit.spatial.field import Workspace, gradient6, stencil_poses
from cagekit.spatial.metric import minkowski_radius, pose_sets
from cagekit.spatial.objects import compose_rotvec, cube, rotation_matrix, rotation_vector


def test_cross_polytope_sum_is_analytic():
    # conv{+-e_i} in 6-D has inradius 1/sqrt(6); a P + b P = (a + b) P
    P = np.vstack([np.eye(6), -np.eye(6)])
    assert_allclose(minkowski_radius([P]), 1 / math.sqrt(6), atol=1e-9)
    assert_allclose(minkowski_radius([0.5 * P, 2.0 * P, P]), 3.5 / math.sqrt(6), atol=1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_against_qhull_on_the_full_sum(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(2, 4))
    sets = [rng.normal(size=(int(rng.integers(4, 9)), 6)) + 0.4 * rng.normal(size=6) for _ in range(m)]
    assert_allclose(minkowski_radius(sets), inscribed_ball_radius(full_sum(sets)), atol=1e-8)


def test_flat_and_outside_sets_give_zero():
    rng = np.random.default_rng(0)
    flat = [np.column_stack([rng.normal(size=(10, 5)), np.zeros(10)]) for _ in range(3)]  # no 6th component
    assert minkowski_radius(flat) == 0.0
    shifted = [np.abs(rng.normal(size=(10, 6))) + 0.1 for _ in range(2)]  # all in the positive orthant
    assert minkowski_radius(shifted) == 0.0
    assert minkowski_radius([np.zeros((0, 6)), np.eye(6)]) == 0.0


def test_rotation_vector_round_trip_and_composition():
    rng = np.random.default_rng(1)
    v = rng.normal(size=(50, 3))
    v *= (rng.uniform(0, math.pi, 50) / np.linalg.norm(v, axis=1))[:, None]
    assert_allclose(rotation_matrix(rotation_vector(rotation_matrix(v))), rotation_matrix(v), atol=1e-9)
    d = np.array([0.0, 0.0, 0.1])
    assert_allclose(rotation_matrix(compose_rotvec(d, v)), rotation_matrix(d) @ rotation_matrix(v), atol=1e-9)


def test_gradient_of_a_linear_energy_is_exact():
    # U = g . (x, y, z, rho phi_x, rho phi_y, rho phi_z) locally: the stencil returns -g
    h = 0.025
    g = np.array([0.3, -1.2, 0.5, 0.7, -0.1, 0.25])
    offsets = np.zeros((13, 6))
    for k in range(6):
        offsets[1 + 2 * k, k] = h
        offsets[2 + 2 * k, k] = -h
    E = (offsets @ g)[None, None, :] + 2.0  # (S=1, P=1, 13)
    w = gradient6(E, np.ones((1, 13), dtype=bool), h)
    assert_allclose(w[0, 0], -g, atol=1e-12)
    # one-sided where a side is undefined, NaN where both are
    defined = np.ones((1, 13), dtype=bool)
    defined[0, 2] = False
    assert_allclose(gradient6(E, defined, h)[0, 0, 0], -g[0], atol=1e-12)
    defined[0, 1] = False
    assert np.isnan(gradient6(E, defined, h)[0, 0, 0])


def test_stencil_rotations_are_about_the_hand_axes():
    pose = np.array([[0.1, 0.0, 0.3, 0.2, -0.4, 0.9]])
    st = stencil_poses(pose, 0.05, 0.5)
    R0 = rotation_matrix(pose[0, 3:])
    for k in range(3):
        d = np.zeros(3)
        d[k] = 0.1  # h / rho
        assert_allclose(rotation_matrix(st[0, 7 + 2 * k, 3:]), rotation_matrix(d) @ R0, atol=1e-9)
        assert_allclose(st[0, 1 + 2 * k, :3] - pose[0, :3], 0.05 * np.eye(3)[k], atol=1e-15)


def test_pose_sets_drop_undefined_rows_and_duplicates():
    g = np.zeros((4, 2, 6))
    g[1, 0] = 1.0
    g[2, 0] = np.nan
    sets = pose_sets([g], 0)
    assert len(sets[0]) == 2  # zero (twice) and the ones row; the NaN row dropped


def test_workspace_is_centred_on_the_palm_and_raised_half_a_side():
    ws = Workspace.default(cube(0.3), n=(3, 3, 2))
    assert_allclose(ws.x, [-0.3, 0.0, 0.3])
    assert_allclose(ws.z[0], 0.15)
    assert ws.flat.shape == (3 * 3 * 2 * len(ws.orientations), 6)


def test_normals_bound_the_radius():
    """The returned normals are unit facet normals of the final hull; the nearest one supports the sum at r."""
    P = np.vstack([np.eye(6), -np.eye(6)])
    r, N = minkowski_radius([P, 0.5 * P], return_normals=True)
    assert_allclose(r, 1.5 / math.sqrt(6), atol=1e-9)
    assert_allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-12)
    h = np.max(P @ N[0]) + np.max(0.5 * P @ N[0])  # support of the Minkowski sum in the nearest normal
    assert_allclose(h, r, atol=1e-9)
    flat = np.hstack([np.random.default_rng(1).normal(size=(20, 5)), np.zeros((20, 1))])
    r0, N0 = minkowski_radius([flat], return_normals=True)
    assert r0 == 0.0 and np.allclose(np.abs(N0), np.eye(6)[5])  # the flat's normal is the missing axis
