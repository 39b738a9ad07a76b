"""The dissertation's definitions as cagekit's defaults (#16): workspace Q, object radii, the gap rule.

Each test pins one default to a value computed independently of the code under test (grid counts,
the study's stated radii, a hand-computed cage strength).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cagekit import circle, square
from cagekit.caging import cage_strength
from cagekit.design.planar import PlanarConfig, default_objects, score_hand, study_grid
from cagekit.design.topologies import PlanarDesign
from cagekit.energy.field import compute_field, setpoint_grid
from cagekit.metrics.scores import field_scores, workspace_size

TINY = {"nx": 8, "ny": 6, "nbeta": 3}


def _design(topology: str, p: float, d: float = 0.25):
    return PlanarDesign.from_params({"topology": topology, "p": p, "d": d, "phi": [0.0] * topology.count("P")})


def test_q_is_the_workspace_the_same_for_designs_that_reach_differently():
    shape = circle(0.15)
    grid = study_grid(shape, **TINY)
    # Independent count: a circle of radius 0.15 clears the palm (y <= 0) where y >= 0.15.
    expected = int(np.count_nonzero(grid.poses[..., 1] >= 0.15 - 1e-12))
    assert workspace_size(shape, grid) == expected == 8 * 6  # y = 1/6 .. 1: every row clears 0.15
    scores = []
    for hand in (_design("RR", 0.0).hand(), _design("R", 0.4).hand()):
        f = compute_field(hand, shape, grid, finger_setpoints=setpoint_grid(hand, 3), displaced=True)
        scores.append((f, field_scores(f)))
    (f1, s1), (f2, s2) = scores
    assert s1.Q_valid != s2.Q_valid  # the two designs reach different numbers of poses ...
    assert s1.Q == s2.Q == expected  # ... and are divided by the same workspace
    for f, s in scores:
        rc = np.nan_to_num(s.cage_radius)  # unreachable poses contribute 0
        assert_allclose(s.H_O, rc.sum() / (f.hand.u_max * expected), rtol=1e-12)
        assert s.H_O <= s.H_O_per_valid + 1e-15  # Q_valid <= Q: the old normalisation was never smaller


def test_the_study_objects_are_radii_from_015_to_040():
    objs = default_objects()
    circles = [float(o.split("=")[1]) for o in objs if o.startswith("circle")]
    sides = [float(o.split("=")[1]) for o in objs if o.startswith("square")]
    radii = [0.15, 0.2125, 0.275, 0.3375, 0.40]  # "five sizes, from 15% to 40% of the total finger length"
    assert_allclose(circles, radii, atol=1e-12)
    assert_allclose(np.array(sides) / 2, radii, atol=1e-12)  # a square's radius is its half-side
    assert PlanarConfig().objects == tuple(objs)


def test_the_gap_rule_uses_the_square_side_not_its_diagonal():
    sq = square(0.3)
    assert_allclose(sq.min_width, 0.3, atol=1e-12)
    assert_allclose(sq.diameter, 0.3 * np.sqrt(2), rtol=1e-4)
    # A 0.15 gap against a 0.3 side: half the size passes, s = 0.5 (the diagonal would give 0.646).
    assert_allclose(cage_strength(0.15, sq.min_width), 0.5, atol=1e-15)


def test_the_default_cage_rule_is_the_gap_alone_and_containment_is_an_option():
    from cagekit.energy.field import PoseGrid
    from cagekit.metrics.scores import pose_vector_sets
    from tests.common import t42f

    shape = circle(0.15)
    hand = t42f()
    grid = PoseGrid.default(hand, shape, 8, 5, 1)
    f = compute_field(hand, shape, grid, finger_setpoints=setpoint_grid(hand, 4), displaced=True)
    gap, strict = field_scores(f), field_scores(f, containment=True)
    v = f.valid
    assert np.all(strict.cage_radius[v] <= gap.cage_radius[v] + 1e-12)
    differ = 0
    for p in map(tuple, np.argwhere(v)):
        _, _, s_gap = pose_vector_sets(f, p)
        _, _, s_strict = pose_vector_sets(f, p, containment=True)
        # containment only zeroes strengths; where it keeps one, it is the gap rule's value
        kept = s_strict > 0
        assert_allclose(s_strict[kept], s_gap[kept], atol=1e-12)
        differ += int(np.count_nonzero((s_gap > 0) & ~kept))
    assert differ > 0  # inputs whose object lies outside the grasp polygon are caged by the gap rule


def test_the_sweep_stores_both_normalisations():
    cfg = PlanarConfig(objects=("circle:radius=0.2",), nx=8, ny=6, nbeta=1, per_joint=3).to_dict()
    assert cfg["normalisation"] == "workspace" and cfg["containment"] is False and cfg["score_definition"] == 2
    d = _design("RR", 0.25)
    r = score_hand(d.id, d.params(), d.hand(), cfg)
    item = r.items["circle:radius=0.2"]
    assert item["Q"] == workspace_size(circle(0.2), study_grid(circle(0.2), 8, 6, 1)) >= item["Q_valid"] > 0
    assert_allclose(r.score, item["H_O_workspace"], rtol=1e-12)
    assert_allclose(r.extra["H_per_valid"], item["H_O_per_valid"], rtol=1e-12)
    assert_allclose(r.extra["H_per_valid"] * item["Q_valid"], r.score * item["Q"], rtol=1e-12)
    old = score_hand(d.id, d.params(), d.hand(), dict(cfg, normalisation="per_valid_pose"))
    assert_allclose(old.score, r.extra["H_per_valid"], rtol=1e-12)
    assert_allclose(old.extra["H_workspace"], r.score, rtol=1e-12)


def test_the_config_hash_changed_with_the_definitions():
    from cagekit.design.store import config_hash

    new = PlanarConfig().to_dict()
    old = {k: v for k, v in new.items() if k not in ("containment", "normalisation", "score_definition")}
    assert config_hash(new) != config_hash(old)


@pytest.mark.parametrize("bad", [{"normalisation": "per_pose"}, {"containment": "yes"}, {"score_definition": 1}])
def test_config_refuses_bad_definition_fields(tmp_path, bad):
    import yaml

    from cagekit.design.planar import load_planar_config
    from cagekit.errors import UserError

    p = tmp_path / "c.yaml"
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(UserError, match=next(iter(bad))):
        load_planar_config(str(p))


def test_the_design_space_figures_state_the_definition():
    from cagekit.plotting.sweep import passive_definition, planar_definition
    from cagekit.underactuated.passive import passive_config

    new = planar_definition(PlanarConfig().to_dict())
    assert "palm-free" in new and "gap rule" in new and "containment" not in new
    old = planar_definition({})  # a store written before 2026-12 has neither key
    assert "valid poses" in old and "containment" in old
    assert "+-p_w)" in passive_definition(passive_config()) and "+-p_w / 2" in passive_definition({})
