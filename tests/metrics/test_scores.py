"""Scores on small grids: pinned pose by pose to an independent pipeline, and known properties.

The independent pipeline rebuilds each pose's force set from the field's per-finger gradients and
displaced configurations with the public caging functions (forward kinematics, min_opening,
grasp_polygon, point_in_polygon) and takes qhull's facet distance; the scores' compiled kernels
must agree with it to 1e-9.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cagekit import Finger, Hand, Joint, circle, square
from cagekit.caging import cage_strength, grasp_polygon, min_opening, point_in_polygon
from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
from cagekit.errors import UserError
from cagekit.kinematics import finger_points
from cagekit.metrics import inscribed_ball_radius
from cagekit.metrics.scores import field_scores, gradient_dims, hand_scores, pose_vector_sets
from tests.common import t42f

PER_JOINT = 4  # 16 set points per finger, 256 hand inputs


def small_grid(hand, shape, nx=8, ny=5, nbeta=3):
    return PoseGrid.default(hand, shape, nx, ny, nbeta)


@pytest.fixture(scope="module")
def fields():
    hand = t42f()
    out = {}
    for name, shape in (("circle", circle(0.15)), ("square", square(0.3))):
        out[name] = compute_field(hand, shape, small_grid(hand, shape), finger_setpoints=setpoint_grid(hand, PER_JOINT),
                                  displaced=True)
    return out


def independent_sets(field, pose_index, containment=False):
    """(plain, scaled) force sets at one pose, from the public caging API and plain NumPy."""
    hand, shape = field.hand, field.shape
    ix, iy, ib = pose_index
    d = gradient_dims(shape, field.grid)
    ia, ibb = field.index[:, 0], field.index[:, 1]
    ga = np.nan_to_num(field.finger_gradients[0][ia, ix, iy, ib, :d])
    gb = np.nan_to_num(field.finger_gradients[1][ibb, ix, iy, ib, :d])
    plain = ga + gb
    A = finger_points(hand.fingers[0], field.finger_displaced[0][ia, ix, iy, ib])
    B = finger_points(hand.fingers[1], field.finger_displaced[1][ibb, ix, iy, ib])
    s = cage_strength(min_opening(A, B), shape.min_width)  # the gap rule: the object's smallest width
    if containment:
        pose = field.grid.poses[ix, iy, ib]
        s = s * point_in_polygon(grasp_polygon(A, B), pose[:2])
    return plain, s[:, None] * plain


@pytest.mark.parametrize("name", ["circle", "square"])
@pytest.mark.parametrize("containment", [True, False])
def test_radii_match_the_independent_pipeline_at_every_pose(fields, name, containment):
    field = fields[name]
    sc = field_scores(field, containment=containment)
    valid = np.argwhere(field.valid)
    assert len(valid) == sc.Q_valid > 10
    for p in map(tuple, valid):
        plain, scaled = independent_sets(field, p, containment)
        assert_allclose(sc.radius[p], inscribed_ball_radius(plain), atol=1e-9)
        assert_allclose(sc.cage_radius[p], inscribed_ball_radius(scaled), atol=1e-9)
        # The figure helper gives the same sets.
        if p == tuple(valid[len(valid) // 2]):
            hp, hs, _ = pose_vector_sets(field, p, containment)
            assert_allclose(hp, plain, atol=0)
            assert_allclose(hs, scaled, atol=1e-15)
    assert np.all(np.isnan(sc.radius[~field.valid])) and np.all(np.isnan(sc.cage_radius[~field.valid]))
    assert sc.dims == (2 if name == "circle" else 3)
    assert (sc.radius[field.valid] > 0).any() and (sc.cage_radius[field.valid] > 0).any()


@pytest.mark.parametrize("name", ["circle", "square"])
def test_normalisation_and_means(fields, name):
    field = fields[name]
    sc = field_scores(field, containment=True)
    v = field.valid
    U = field.hand.u_max
    assert_allclose(U, 2 * (math.pi + math.pi / 2), atol=1e-12)  # tau = 1, ranges [0, pi] and [0, pi/2]
    # Q is the workspace: the grid poses whose object stays above the palm (y >= object's lowest point),
    # counted here from the grid alone; unreachable poses count 0 in the sums.
    low = {"circle": 0.15, "square": None}[name]
    if low is not None:
        assert sc.Q == np.count_nonzero(field.grid.poses[..., 1] >= low - 1e-12)
    assert sc.Q == sc.Q_workspace >= sc.Q_valid == np.count_nonzero(v) > 0
    assert_allclose(sc.H_O, np.sum(sc.cage_radius[v]) / (U * sc.Q), rtol=1e-12)
    assert_allclose(sc.mean_radius, np.sum(sc.radius[v]) / sc.Q, rtol=1e-12)
    assert_allclose(sc.mean_cage_radius, np.sum(sc.cage_radius[v]) / sc.Q, rtol=1e-12)
    assert_allclose(sc.H_O_per_valid, np.mean(sc.cage_radius[v]) / U, rtol=1e-12)
    per_valid = field_scores(field, containment=True, normalisation="per_valid_pose")
    assert per_valid.Q == sc.Q_valid
    assert_allclose(per_valid.H_O, sc.H_O_per_valid, rtol=1e-12)
    assert_allclose(per_valid.mean_radius, np.mean(sc.radius[v]), rtol=1e-12)
    # Scaling by cage strengths in [0, 1] can only shrink the hull: r_cage <= r pose by pose.
    assert np.all(sc.cage_radius[v] <= sc.radius[v] + 1e-12)
    # Containment only removes inputs: it cannot raise r_cage.
    loose = field_scores(field)  # the default: the gap rule alone
    assert np.all(sc.cage_radius[v] <= loose.cage_radius[v] + 1e-12)
    assert_allclose(loose.radius[v], sc.radius[v], atol=0)


def test_mirror_symmetric_hand_gives_mirror_symmetric_maps(fields):
    # t42f is symmetric about the y axis and the default grid is symmetric in x: for a circle the
    # radius maps satisfy r(x, y) = r(-x, y) (mirroring flips dx; the ball radius is unchanged).
    sc = field_scores(fields["circle"])
    for R in (sc.radius, sc.cage_radius):
        assert_allclose(R, R[::-1], atol=1e-9, equal_nan=True)


def test_scaling_the_torques_scales_the_radii_but_not_h():
    # Doubling every motor torque doubles every energy, force and radius, and U_max: H is unchanged
    # and M_avg doubles (the displaced configurations do not depend on a common torque factor).
    hand = t42f()

    def scaled(h, k):
        fingers = tuple(Finger(tuple(Joint(j.type, j.length, j.range, k * j.torque, j.transmission, j.angle)
                                     for j in f.joints), f.base, f.side) for f in h.fingers)
        return Hand(h.name, fingers, h.palm_width)

    shape = circle(0.15)
    grid = small_grid(hand, shape)
    r1 = hand_scores(hand, [shape], grids=[grid], per_joint=PER_JOINT)
    r2 = hand_scores(scaled(hand, 2.0), [shape], grids=[grid], per_joint=PER_JOINT)
    assert_allclose(r2.U_max, 2 * r1.U_max, rtol=1e-12)
    assert_allclose(r2.H, r1.H, rtol=1e-9)
    assert_allclose(r2.M_avg, 2 * r1.M_avg, rtol=1e-9)
    assert r1.H > 0


def test_an_object_that_never_gets_inside_the_hand_scores_zero():
    # Short fingers (0.2 + 0.15) under a circle of radius 0.5: its centre (y >= 0.5) never lies in a
    # grasp polygon (which stays below y = 0.35), so with containment every cage strength is 0 and
    # H = 0 exactly.  (The plain radius is 0 too: from below, the fingers cannot push it down.)
    f = Finger((Joint.revolute(0.2, (0, math.pi)), Joint.revolute(0.15, (0, math.pi / 2))), (0.25, 0.0), "right")
    hand = Hand("short", (f, f.mirrored()))
    shape = circle(0.5)
    grid = PoseGrid(np.linspace(-0.4, 0.4, 9), np.linspace(0.5, 1.0, 6), np.zeros(1))
    field = compute_field(hand, shape, grid, finger_setpoints=setpoint_grid(hand, 6), displaced=True)
    sc = field_scores(field, containment=True)
    assert sc.Q > 0
    for p in map(tuple, np.argwhere(field.valid)):
        _, _, s = pose_vector_sets(field, p, containment=True)
        assert np.all(s == 0.0)
    assert sc.H_O == 0.0 and sc.mean_cage_radius == 0.0
    res = hand_scores(hand, [shape], grids=[grid], per_joint=6, containment=True)
    assert res.H == 0.0


def test_inputs_that_are_not_a_product_use_the_explicit_route():
    hand = t42f()
    shape = circle(0.15)
    grid = small_grid(hand, shape)
    rng = np.random.default_rng(0)
    inputs = rng.uniform(hand.lo, hand.hi, size=(60, 4))
    field = compute_field(hand, shape, grid, inputs=inputs, displaced=True)
    sc = field_scores(field)
    for p in map(tuple, np.argwhere(field.valid)):
        plain, scaled = independent_sets(field, p)
        assert_allclose(sc.radius[p], inscribed_ball_radius(plain), atol=1e-9)
        assert_allclose(sc.cage_radius[p], inscribed_ball_radius(scaled), atol=1e-9)


def test_hand_scores_and_the_json_contract(capsys):
    from cagekit.cli.main import main

    specs = ["circle:radius=0.15", "square:side=0.3"]
    argv = ["metric", "builtin:t42f", "--nx", "8", "--ny", "5", "--nbeta", "3", "--per-joint", str(PER_JOINT),
            "--json"]
    for s in specs:
        argv += ["--object", s]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == ["H", "M_avg", "U_max", "normalisation", "containment", "objects", "grid", "engine"]
    assert out["normalisation"] == "workspace" and out["containment"] is False and out["engine"] == "fast"
    assert out["grid"] == {"nx": 8, "ny": 5, "nbeta": 3, "per_joint": PER_JOINT}  # the scores depend on it
    assert [o["object"] for o in out["objects"]] == specs
    for o in out["objects"]:
        assert list(o) == ["object", "H_O", "Q", "mean_radius", "mean_cage_radius", "Q_valid", "Q_workspace",
                           "H_O_per_valid", "H_O_workspace", "normalisation", "grid"]
        assert o["grid"] == {"nx": 8, "ny": 5, "nbeta": 1 if o["object"].startswith("circle") else 3}
        assert o["Q"] == o["Q_workspace"] >= o["Q_valid"] > 0 and o["H_O"] == o["H_O_workspace"]
        assert isinstance(o["Q"], int) and o["Q"] > 0
        assert all(isinstance(o[k], float) for k in ("H_O", "mean_radius", "mean_cage_radius"))
    assert_allclose(out["H"], np.mean([o["H_O"] for o in out["objects"]]), rtol=1e-12)
    assert_allclose(out["M_avg"], np.mean([o["mean_radius"] for o in out["objects"]]), rtol=1e-12)
    assert_allclose(out["U_max"], 3 * math.pi, rtol=1e-12)
    # The same numbers from the library.
    hand = t42f()
    shapes = [circle(0.15), square(0.3)]
    res = hand_scores(hand, shapes, grids=[small_grid(hand, s) for s in shapes], per_joint=PER_JOINT)
    del out["grid"], out["engine"]  # the command's own settings, not the library result's
    for o in out["objects"]:
        del o["grid"]
    assert res.to_dict(specs) == out


def test_user_errors():
    from cagekit.cli.main import main

    three = Hand("three", tuple(t42f().fingers) + (t42f().fingers[0],))
    with pytest.raises(UserError, match="two-finger"):
        hand_scores(three, [circle(0.15)])
    assert main(["metric", "builtin:t42f", "--object", "circle:radius=0.15", "--nx", "1"]) == 2
    assert main(["metric", "builtin:t42f", "--object", "blob:r=1"]) == 2


@pytest.mark.parametrize("name", ["circle", "square"])
def test_mirror_shortcut_equals_the_full_computation(fields, name):
    from cagekit.metrics.scores import mirror_partner

    field = fields[name]
    partner = mirror_partner(field)
    assert partner is not None  # t42f, a symmetric object and the default grid
    fast = field_scores(field)
    full = field_scores(field, symmetry=False)
    assert_allclose(fast.radius, full.radius, atol=1e-12, equal_nan=True)
    assert_allclose(fast.cage_radius, full.cage_radius, atol=1e-12, equal_nan=True)
    assert fast.H_O == pytest.approx(full.H_O, rel=1e-12)


def test_merged_finger_states_give_the_radii_of_every_pair():
    """A distal slider blocked at one contact gives many set points one state: the merged kernel
    (the default for product hands) evaluates far fewer pairs and gives the radii of every pair."""
    from cagekit.design.topologies import PlanarDesign
    from cagekit.metrics import cagesets
    from cagekit.metrics.scores import _cage_radius, _finger_points, _finger_vectors, valid_pose_indices

    hand = PlanarDesign.from_params({"topology": "RRP", "p": 0.25, "d": 0.315625, "phi": [math.pi / 2]}).hand()
    shape = square(0.275)
    field = compute_field(hand, shape, small_grid(hand, shape, 8, 5, 3), finger_setpoints=setpoint_grid(hand, 4),
                          displaced=True)
    idx = valid_pose_indices(field)
    vecs, pts = _finger_vectors(field, idx, 3), _finger_points(field, idx)
    poses = field.grid.flat[idx]
    merged = _cage_radius(field, vecs, pts, poses, True, merge=True)
    every = _cage_radius(field, vecs, pts, poses, True, merge=False)
    assert (every > 0).sum() >= 10  # enough caged poses to compare (10 with the gap rule's side-width size)
    assert_allclose(merged, every, rtol=1e-12, atol=0)
    # the classes are real: fewer distinct states than set points at most poses
    S = vecs[0].shape[0]
    reps, zeros = np.empty(S, dtype=np.int64), np.empty(S, dtype=np.int64)
    merged_poses = 0
    for q in range(len(idx)):
        nr, nz = cagesets.finger_states(vecs[0], pts[0], q, reps, zeros)
        for r in reps[:nr]:  # each class representative is the smallest of its class, and the classes are exact
            same = np.flatnonzero(np.all(vecs[0][:, q] == vecs[0][r, q], axis=1)
                                  & np.all(pts[0][:, q] == pts[0][r, q], axis=(1, 2)))
            assert same[0] == r
        merged_poses += nr + nz < S
    assert merged_poses > len(idx) // 2
    # and the independent pipeline agrees at the poses with a positive radius
    sc = field_scores(field)
    for flat in idx[every > 0][:8]:
        p = np.unravel_index(flat, field.grid.shape)
        _, scaled = independent_sets(field, p)
        assert_allclose(sc.cage_radius[p], inscribed_ball_radius(scaled), atol=1e-9)
