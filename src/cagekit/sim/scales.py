"""A hand's scales in the physics experiments and its servo commands.

L (:func:`finger_length`) and F0 (:func:`force_scale`) normalise the exported models and the
experiments' errors, so physical hand files work unchanged.  Tendon-driven fingers (a
:class:`~cagekit.kinematics.model.Coupling`) are commanded through their tendon's length
(:func:`servo_commands`, :func:`tendon_offset`).
"""

from __future__ import annotations

import numpy as np

from cagekit.kinematics.model import Finger, Hand

__all__ = ["finger_length", "force_scale", "tendon_offset", "servo_commands"]


def finger_length(hand: Hand) -> float:
    """L, the unit of the experiments' errors: the longest finger's summed link lengths (the nominal
    length l for prismatic joints).  1 for the built-in normalised hands."""
    return float(max(sum(j.length for j in f.joints) for f in hand.fingers))


def force_scale(hand: Hand) -> float:
    """F0, the hand's force scale: max over joints of tau K / L (revolute) or tau K (prismatic); for a
    tendon-driven finger, its tendon's largest torque T r / L."""
    L = finger_length(hand)
    out = []
    for f in hand.fingers:
        if f.coupling is not None:
            out.append(f.coupling.tension * max(f.coupling.pulley_radii) / L)
        else:
            out += [j.weight / L if j.type == "R" else j.weight for j in f.joints]
    return float(max(out))


def tendon_offset(finger: Finger) -> float:
    """MuJoCo's length of a coupled finger's fixed tendon at the open stops, r_p lo_p + r_d lo_d."""
    (rp, rd) = finger.coupling.pulley_radii
    return float(rp * finger.lo[0] + rd * finger.lo[1])


def servo_commands(hand: Hand, inputs) -> np.ndarray:
    """MuJoCo ``ctrl`` (n_actuators,) of hand inputs: joint set points as they are; a coupled
    finger's normalised input u becomes its tendon length r_p lo_p + r_d lo_d + u e_max."""
    from cagekit.underactuated.tendon import tendon_range

    out = []
    for f, p in zip(hand.fingers, hand.split_inputs(np.asarray(inputs, dtype=float))):
        if f.coupling is not None:
            out.append(tendon_offset(f) + np.asarray(p, dtype=float) * tendon_range(f))
        else:
            out.append(np.asarray(p, dtype=float))
    return np.concatenate(out)

