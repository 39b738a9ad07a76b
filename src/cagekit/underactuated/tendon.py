"""Tendon-driven under-actuated fingers: constructors of coupled fingers and passive hands.

The tendon mechanics (free swing, excursion, unobstructed rest; docs: The model, Under-actuated fingers and
passive caging) live in :mod:`cagekit.kinematics.tendon`, below the models that use them, and are
re-exported here.
"""

from __future__ import annotations

import math

from cagekit.kinematics.model import Coupling, Finger, Hand, Joint
from cagekit.kinematics.tendon import (TENSION_MARGIN, default_tension, free_swing, free_swing_config,  # noqa: F401
                                       max_free_swing_tension, motor_weight, spring_energy, tendon_excursion,
                                       tendon_range, unobstructed)

__all__ = ["free_swing", "free_swing_config", "tendon_excursion", "tendon_range", "max_free_swing_tension",
           "default_tension", "motor_weight", "unobstructed", "spring_energy", "tendon_finger", "tendon_hand",
           "TENSION_MARGIN"]


def tendon_finger(l_p: float, l_d: float, r_p: float, r_d: float, k_p: float, k_d: float, *, base=(0.0, 0.0),
                  side: str = "right", tension: float | None = None,
                  ranges=((0.0, math.pi), (0.0, math.pi / 2))) -> Finger:
    """A coupled two-link finger: links ``l_p``, ``l_d``, pulleys, springs and default stops."""
    spans = (ranges[0][1] - ranges[0][0], ranges[1][1] - ranges[1][0])
    T = default_tension((r_p, r_d), (k_p, k_d), spans) if tension is None else float(tension)
    joints = (Joint.revolute(l_p, ranges[0]), Joint.revolute(l_d, ranges[1]))
    return Finger(joints, (float(base[0]), float(base[1])), side,
                  Coupling((float(r_p), float(r_d)), (float(k_p), float(k_d)), T))


def tendon_hand(l_p: float, l_d: float, r_p: float, r_d: float, k_p: float, k_d: float, p_w: float, *,
                name: str = "tendon", tension: float | None = None) -> Hand:
    """Two identical coupled fingers, mirrored, with bases at x = +-p_w / 2 (the passive study's hand)."""
    right = tendon_finger(l_p, l_d, r_p, r_d, k_p, k_d, base=(p_w / 2, 0.0), tension=tension)
    return Hand(name, (right, right.mirrored()), float(p_w))
