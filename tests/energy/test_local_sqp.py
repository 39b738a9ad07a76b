"""The compiled local SQP of the polish (cagekit.energy.local_sqp) on random fingers, objects and starts."""

from __future__ import annotations

import numpy as np

from cagekit.energy.local_sqp import active_sets, max_linear
from cagekit.energy.polish import _sqp_args
from cagekit.energy.reference import _Problem
from tests.common import random_finger, random_pose, random_setpoint, random_shape


def test_converged_answers_are_admissible_and_no_worse_than_a_free_start():
    """From free starts in the box: a converged answer lies in the box, is free to 1e-12, and has w . alpha at
    least the start's; most runs converge (the polish falls back to SLSQP for the others)."""
    converged = runs = moved = 0
    for n in (2, 3):
        rng = np.random.default_rng([20261221, 7, n])
        for _ in range(20):
            f = random_finger(rng, n)
            shape = random_shape(rng)
            pose = random_pose(rng, f, shape)
            prob = _Problem(f, shape, pose)
            for _ in range(5):
                th = random_setpoint(rng, f)
                x0 = f.lo + rng.random(n) * (th - f.lo)
                if not prob.gap(x0) > 0.0:
                    continue
                x, status = max_linear(x0, f.weights, f.lo, th, *_sqp_args(prob), 200, 1e-12, active_sets(n))
                runs += 1
                if status != 0:
                    continue
                converged += 1
                assert np.all(x >= f.lo - 1e-15) and np.all(x <= th + 1e-15)
                assert prob.gap(x) >= -1e-12
                assert x @ f.weights >= x0 @ f.weights - 1e-12
                moved += x @ f.weights > x0 @ f.weights + 1e-6
    print(f"{runs} runs, {converged} converged, {moved} improved")
    assert runs >= 100 and converged >= 0.9 * runs and moved >= 0.5 * runs


def test_active_sets_are_the_small_consistent_ones_fewest_first():
    m = active_sets(2)  # 6 constraints: gaps 0-1, lower bounds 2-3, upper bounds 4-5
    counts = [bin(int(x)).count("1") for x in m]
    assert counts == sorted(counts) and max(counts) == 2 and m[0] == 0
    assert 0b010100 not in m and 0b101000 not in m  # joint 0's or joint 1's two bounds together
    assert len(m) == 1 + 6 + 15 - 2
