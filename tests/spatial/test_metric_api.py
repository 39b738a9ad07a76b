"""hand_m_avg as a notebook user calls it, and the cagekit.spatial exports."""

import pytest

import cagekit.spatial
from cagekit.errors import UserError
from cagekit.spatial import load_spatial_hand
from cagekit.spatial.metric import hand_m_avg
from cagekit.spatial.objects import cube

TINY = dict(preset="test", n=(2, 2, 1), n_orient=1, per_joint=2, tendon_inputs=2, budget=200)


def test_hand_reference_and_single_object():
    hand = load_spatial_hand("spatial:model_qf")
    base = hand_m_avg(hand, ["cube:side=0.3"], **TINY)
    for h, objs in (("spatial:model_qf", ["cube:side=0.3"]), (hand, "cube:side=0.3"), (hand, cube(0.3))):
        r = hand_m_avg(h, objs, **TINY)
        assert r.name == hand.name and [o.object for o in r.objects] == ["cube:side=0.3"]
        assert r.m_avg == base.m_avg
        assert r.settings["objects"] == ["cube:side=0.3"]


def test_unknown_preset_is_a_user_error_listing_the_presets():
    with pytest.raises(UserError, match="quick") as exc:
        hand_m_avg("spatial:model_qf", preset="quick")
    msg = str(exc.value)
    assert all(p in msg for p in ("test", "fast", "standard", "fine"))


def test_exports():
    from cagekit.spatial.field import compute_spatial_field

    assert {"hand_m_avg", "compute_spatial_field"} <= set(cagekit.spatial.__all__)
    assert cagekit.spatial.hand_m_avg is hand_m_avg
    assert cagekit.spatial.compute_spatial_field is compute_spatial_field
