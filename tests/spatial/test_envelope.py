"""Exact spatial contact forces (cagekit.spatial.envelope) against the reference solver's energies, and their rules."""

from __future__ import annotations

import numpy as np
import pytest

from cagekit.spatial.chain import dh_as_chain
from cagekit.spatial.engine import default_sizes, finger_energy
from cagekit.spatial.envelope import envelope_forces
from cagekit.spatial.field import Workspace, stencil_poses
from cagekit.spatial.handfile import load_spatial_hand
from cagekit.spatial.objects import parse_solid
from cagekit.spatial.reference import solve_finger


@pytest.fixture(scope="module")
def qf():
    """model_qf's two 3-joint fingers, the 0.3 cube, pose 14 of the test preset's workspace (both fingers touch)."""
    hand = load_spatial_hand("spatial:model_qf")
    solid = parse_solid("cube:side=0.3")
    pose = Workspace.study(solid, n=(3, 3, 2), n_orient=2).flat[14]
    return hand, solid, pose


def _inputs(f, seed, n=40):
    rng = np.random.default_rng([20261221, seed])
    return f.lo + rng.random((n, f.n_joints)) * (f.hi - f.lo)


@pytest.mark.parametrize("k", [2, 3])
def test_forces_are_the_reference_solvers_central_differences(qf, k):
    """At inputs in contact, the force from the contact multipliers equals -grad U* of the reference solver (its
    own global program, sharing no solver code), by central differences at h = 1e-4 over the 13-pose stencil, within
    1e-4 per component (measured: 1e-5 or better); the polished energy is the reference's to 1e-7."""
    hand, solid, pose = qf
    f = hand.fingers[k]
    th = _inputs(f, k)
    E, F, ok = envelope_forces(f, solid, pose, th, sizes=default_sizes(f, 1500))
    picked = np.flatnonzero(ok & (E > 0.005))[:2]
    assert len(picked) == 2
    h = 1e-4
    st = stencil_poses(pose[None], h, solid.radius)[0]
    for i in picked:
        Er = np.array([solve_finger(f, solid, p, th[i]).energy for p in st])
        Fr = np.array([-(Er[1 + 2 * c] - Er[2 + 2 * c]) / (2 * h) for c in range(6)])
        assert abs(E[i] - Er[0]) <= 1e-7
        assert np.max(np.abs(F[i] - Fr)) <= 1e-4, (F[i], Fr)
        assert np.max(np.abs(F[i])) > 0.1  # a real contact force


def test_forces_match_the_polished_energies_differences_on_most_inputs(qf):
    """On 200 random inputs of each 3-joint finger: energies at most the engine's; where in contact and defined, the
    force is the central difference (h = 1e-4) of the polished energies themselves within 1e-4 of the largest force
    at >= 85% of the inputs (the rest: a contact change within h); >= 95% of the contact inputs defined."""
    hand, solid, pose = qf
    h = 1e-4
    st = stencil_poses(pose[None], h, solid.radius)[0]
    for k in (2, 3):
        f = hand.fingers[k]
        sz = default_sizes(f, 1500)
        th = _inputs(f, 10 + k, 200)
        E, F, ok = envelope_forces(f, solid, pose, th, sizes=sz)
        E0, _ = finger_energy(f, solid, pose[None], th, sizes=sz, independent=True)
        contact = E0[:, 0] > 0
        assert np.all(E <= E0[:, 0] + 1e-12)
        assert ok[contact].mean() >= 0.95
        Es = np.stack([envelope_forces(f, solid, p, th, sizes=sz)[0] for p in st], axis=1)
        Fd = np.stack([-(Es[:, 1 + 2 * c] - Es[:, 2 + 2 * c]) / (2 * h) for c in range(6)], axis=1)
        sel = contact & ok
        scale = np.abs(F[sel]).max()
        close = np.max(np.abs(Fd[sel] - F[sel]), axis=1) <= 1e-4 * scale
        assert sel.sum() >= 50 and close.mean() >= 0.85, close.mean()
        assert np.all(F[~contact] == 0.0)


def test_a_dh_finger_and_its_general_chain_give_identical_forces(qf):
    """The DH model's and the general chain's link_gaps hooks: the same finger written both ways, the same answers."""
    hand, solid, pose = qf
    f = hand.fingers[2]
    th = _inputs(f, 99)
    a = envelope_forces(f, solid, pose, th, sizes=default_sizes(f, 1500))
    b = envelope_forces(dh_as_chain(f), solid, pose, th, sizes=default_sizes(f, 1500))
    assert np.array_equal(a[2], b[2])
    np.testing.assert_allclose(a[0], b[0], atol=1e-12)
    np.testing.assert_allclose(a[1], b[1], atol=1e-9)
