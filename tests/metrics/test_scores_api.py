"""hand_scores as a notebook user calls it: hand references, a single object, nbeta = 2 refused."""

import pytest

from cagekit.errors import UserError
from cagekit.geometry import circle
from cagekit.kinematics import load_hand
from cagekit.metrics.scores import hand_scores

KW = dict(nx=4, ny=3, nbeta=1, per_joint=2)


def test_hand_reference_and_single_object():
    hand = load_hand("builtin:t42f")
    base = hand_scores(hand, ["circle:radius=0.15"], **KW)
    for h, objs in (("builtin:t42f", ["circle:radius=0.15"]), (hand, "circle:radius=0.15"), (hand, circle(0.15))):
        r = hand_scores(h, objs, **KW)
        assert len(r.objects) == 1 and r.objects[0].object == "circle:radius=0.15"
        assert (r.H, r.M_avg) == (base.H, base.M_avg)


def test_two_orientations_of_a_square_are_refused():
    hand = load_hand("builtin:t42f")
    with pytest.raises(UserError, match="nbeta must be 1 or at least 3") as exc:
        hand_scores(hand, ["square:side=0.3"], nx=8, ny=6, nbeta=2, per_joint=4)
    assert exc.value.source == "nbeta"
