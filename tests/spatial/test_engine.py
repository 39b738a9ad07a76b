"""The spatial fast engine: against its reference solver, and a planar hand embedded in 3-D against the
planar engines (fully actuated: cagekit.energy.fast; tendon-coupled: cagekit.underactuated.energy)."""

import math

import numpy as np
import pytest

import cagekit as ck
from cagekit.energy.fast import finger_energy as planar_energy
from cagekit.spatial.engine import SPATIAL_TOL_MAX, SPATIAL_TOL_P99, finger_energy
from cagekit.spatial.objects import box, cube, sphere
from cagekit.spatial.reference import _Problem, solve_finger
from tests.spatial.common import embedded, planar_pose_to_spatial, random_dh_finger, random_pose_near

PI = math.pi


def _planar_sample(rng, n=150, k=20):
    P = np.column_stack([rng.uniform(-0.5, 1.0, n), rng.uniform(0.2, 1.0, n), rng.uniform(0, 2 * PI, n)])
    S = np.column_stack([rng.uniform(0, PI, k), rng.uniform(0, PI / 2, k)])
    return P, S


@pytest.mark.parametrize("planar,spatial", [("square", box(0.3, 5.0, 0.3)), ("circle", sphere(0.15))])
def test_embedded_planar_hand_gives_the_planar_energies(planar, spatial):
    # a planar finger in the x-z plane against a box long in y (a square's prism) or a sphere (whose
    # section is the circle): same links, same distances, so the same energies on the same joint grid
    hand = ck.load_hand("builtin:t42f")
    shape = ck.square(0.3) if planar == "square" else ck.circle(0.15)
    rng = np.random.default_rng(0)
    P, S = _planar_sample(rng)
    for pf in hand.fingers[:1]:
        e1, d1 = planar_energy(pf, shape, P, S, sizes=(97, 49))
        e2, d2 = finger_energy(embedded(pf), spatial, planar_pose_to_spatial(P), S, sizes=(97, 49))
        assert np.array_equal(np.isnan(e1), np.isnan(e2))
        np.testing.assert_allclose(e2, e1, atol=1e-9, equal_nan=True)
        np.testing.assert_allclose(d2, d1, atol=1e-9, equal_nan=True)


def test_embedded_tendon_finger_gives_the_underactuated_energies():
    from cagekit.underactuated.energy import finger_energy as coupled_energy

    pf = ck.load_hand("builtin:t42").fingers[0]
    rng = np.random.default_rng(1)
    P, _ = _planar_sample(rng, 80)
    U = np.linspace(0.0, 1.0, 6)[:, None]
    e1, _ = coupled_energy(pf, ck.square(0.3), P, U, sizes=(97, 49))
    e2, _ = finger_energy(embedded(pf), box(0.3, 5.0, 0.3), planar_pose_to_spatial(P), U, sizes=(97, 49))
    assert np.array_equal(np.isnan(e1), np.isnan(e2))
    np.testing.assert_allclose(e2, e1, atol=1e-6 * pf.u_max, equal_nan=True)


def test_fast_engine_against_the_reference():
    """Random DH fingers (1-3 joints, R and P, random bases, mirrored, capsules) against cubes, boxes and
    spheres at poses near the fingers: the engine's stated accuracy (SPATIAL_TOL_*, fractions of U_max)."""
    check_against_the_reference()


def check_against_the_reference(independent: bool = False):
    """The sample and the assertions of :func:`test_fast_engine_against_the_reference`; ``independent`` runs the
    engine's batch-independent mode (tests/spatial/test_setpoint_independence.py)."""
    rng = np.random.default_rng(5)
    errs, contacts = [], 0
    for trial in range(24):
        f = random_dh_finger(rng)
        solid = [cube(0.3), box(0.35, 0.2, 0.15), sphere(0.15)][trial % 3]
        poses = np.array([random_pose_near(rng, f, solid) for _ in range(3)])
        sp = f.lo + rng.uniform(0, 1, (3, f.n_joints)) * (f.hi - f.lo)
        e, d = finger_energy(f, solid, poses, sp, independent=independent)
        for p in range(3):
            prob = _Problem(f, solid, poses[p])
            for i in range(3):
                ref = solve_finger(f, solid, poses[p], sp[i])
                if not ref.valid:
                    assert np.isnan(e[i, p])
                    continue
                assert prob.gap(d[i, p]) >= -1e-7  # the displaced configuration is collision-free
                assert np.all(d[i, p] <= sp[i] + 1e-12) and np.all(d[i, p] >= f.lo - 1e-12)
                contacts += ref.energy > 0
                errs.append(abs(e[i, p] - ref.energy) / f.u_max)
    errs = np.array(errs)
    assert contacts >= 40  # the sample exercises contacts, not only free motion
    assert errs.max() <= SPATIAL_TOL_MAX, errs.max()
    assert np.percentile(errs, 99) <= SPATIAL_TOL_P99, np.percentile(errs, 99)
    assert np.median(errs) <= 1e-5


def test_open_finger_overlap_is_nan_and_far_object_is_free():
    f = embedded(ck.load_hand("builtin:t42f").fingers[0])
    e, d = finger_energy(f, cube(0.3), np.array([[0.6, 0.0, 0.1, 0, 0, 0], [5.0, 5.0, 5.0, 0, 0, 0]]),
                         np.array([[2.0, 1.0]]))
    assert np.isnan(e[0, 0]) and np.all(np.isnan(d[0, 0]))
    assert e[0, 1] == 0.0 and np.allclose(d[0, 1], [2.0, 1.0])
