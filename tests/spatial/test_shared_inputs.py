"""Joints driven by one actuator (#16 item 5): the Model B's two spread joints on one servo."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cagekit.errors import UserError
from cagekit.metrics import inscribed_ball_radius
from cagekit.spatial.handfile import load_spatial_hand, spatial_hand_from_dict
from cagekit.spatial.metric import coupled_sets, minkowski_radius


def test_model_b_has_11_actuators_with_its_spreads_on_one_servo():
    hand = load_spatial_hand("spatial:model_b")
    assert sum(f.n_actuators for f in hand.fingers) == 12  # 3 + 3 + 3 + 3 joints
    assert hand.n_actuators == 11
    assert hand.shared_inputs == (((2, 0), (3, 0)),)
    assert hand.fingers[3].mirror and not hand.fingers[2].mirror  # mirrored: one value spreads both


def test_coupled_sets_are_the_hand_inputs_with_equal_shared_set_points():
    rng = np.random.default_rng(3)
    vals = np.array([-0.2, 0.0, 0.2])
    # finger 0 couples its joint 0 with joint 1 of finger 1; finger 2 is independent
    inputs = [np.array(list(itertools.product(vals, [0.5, 1.0]))),
              np.array(list(itertools.product([0.1, 0.7], vals))),
              np.array([[0.0], [1.0], [2.0]])]
    sets = [rng.normal(size=(len(x), 3)) for x in inputs]
    got = coupled_sets(sets, inputs, (((0, 0), (1, 1)),))
    # Brute force: every hand input (one row per finger) whose shared joints agree, summed.
    brute = np.array([sets[0][a] + sets[1][b] + sets[2][c]
                      for a, b, c in itertools.product(*(range(len(x)) for x in inputs))
                      if inputs[0][a, 0] == inputs[1][b, 1]])
    assert len(got) == 2 and len(got[0]) == 3 * 2 * 2  # values x rows of finger 0 x rows of finger 1 per value
    summed = np.array([p + q for p in got[0] for q in got[1]])
    assert_allclose(np.sort(summed, axis=0), np.sort(brute, axis=0), atol=1e-12)
    assert_allclose(minkowski_radius(got), inscribed_ball_radius(brute), atol=1e-9)


def test_shared_inputs_refuse_bad_groups():
    from importlib import resources

    import yaml

    base = yaml.safe_load(resources.files("cagekit.spatial").joinpath("hands/model_b.yaml").read_text())
    for group, match in (([[2, 0]], "at least two"), ([[2, 0], [9, 0]], "finger index"),
                         ([[2, 0], [3, 7]], "no independently actuated joint 7"),
                         ([[0, 1], [2, 1]], "same range")):
        d = dict(base, shared_inputs=[group])
        with pytest.raises(UserError, match=match):
            spatial_hand_from_dict(d, "model_b.yaml")
