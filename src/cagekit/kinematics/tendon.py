"""Tendon mechanics of coupled fingers: free swing, tendon excursion and the unobstructed rest.

A coupled finger (:class:`~cagekit.kinematics.model.Coupling`) has a proximal and a distal
revolute joint; write x_p = theta_p - lo_p and x_d = theta_d - lo_d for the closing of each joint
from its open stop (the distal angle is relative to the proximal link, the documentation (The model, Fingers, joints and set points)).  One
tendon wraps a pulley of radius r_p at the proximal joint and r_d at the distal one, so closing
takes up the tendon excursion

    e = r_p x_p + r_d x_d,

and a torsion spring at each joint (stiffness k_p, k_d, at rest at the open stop) opens it.

**Free swing** (docs: The model, Under-actuated fingers and passive caging).  With nothing touching the finger, moment balance at each joint
under tendon tension T gives T r_p = k_p x_p and T r_d = k_d x_d, so the distal closing follows the
proximal one,

    x_d = c x_p,    c = (k_p r_d) / (k_d r_p),

until the distal joint reaches its stop (pi/2 by default); from then on x_d stays there and the
proximal joint goes on closing (the stop takes the excess distal torque).  That is the path along
which a finger *closes*, parametrised by theta_p from its open stop to its closed stop (pi):
:func:`free_swing`, :func:`free_swing_config`.

**Tendon view.**  Parametrised by the excursion instead, the same path continues past the proximal
stop when the distal joint has not reached its stop yet (c span_p < span_d): the proximal joint
rests on its stop and the remaining tendon closes the distal joint.  The whole tendon travel is
``e_max = r_p span_p + r_d span_d`` (:func:`tendon_range`); an actuator input u in [0, 1] commands
the excursion S = u e_max.  The tension needed along the path grows monotonically to
``max(k_p span_p / r_p, k_d span_d / r_d)`` (:func:`max_free_swing_tension`).  The motor is a
back-drivable servo that pulls with at most ``tension`` (tau K); if the springs need more, it
stalls short of the commanded excursion.  :func:`unobstructed` gives the resulting rest
configuration, which is also the minimum of the finger's potential energy with no object (see
:mod:`cagekit.energy.tendon`).

A finger here is any object with ``coupling``, ``lo`` and ``hi`` (a planar
:class:`~cagekit.kinematics.model.Finger`, or the planar view of a spatial one); no model is imported, so
:mod:`cagekit.kinematics.model` can use these functions.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["free_swing", "free_swing_config", "tendon_excursion", "tendon_range", "max_free_swing_tension",
           "default_tension", "motor_weight", "unobstructed", "spring_energy", "TENSION_MARGIN"]

#: Default motor strength: this many times the largest tension the free swing needs, so that an
#: unobstructed finger follows the whole free-swing path and a blocked one can still wrap.
TENSION_MARGIN = 2.0


def _params(finger):
    if finger.coupling is None:
        raise ValueError("this finger has no tendon coupling (declare a 'coupling' section)")
    (rp, rd), (kp, kd) = finger.coupling.pulley_radii, finger.coupling.stiffness
    lo, hi = finger.lo, finger.hi
    return rp, rd, kp, kd, lo, hi - lo


def free_swing(theta_p, ratio, distal_max: float = math.pi / 2, theta_rest: float = 0.0) -> np.ndarray:
    """Free-swing distal angle (relative to the proximal link) for proximal angles ``theta_p``.

    ``theta_d = min(ratio * (theta_p - theta_rest), distal_max)`` with ``ratio = (k_p r_d) / (k_d r_p)``
    (the documentation, The model, Under-actuated fingers and passive caging, writes the absolute distal angle, ``theta_p`` plus this).  Broadcasts.
    """
    t = np.asarray(theta_p, dtype=float)
    return np.minimum(np.asarray(ratio, dtype=float) * (t - theta_rest), distal_max)


def free_swing_config(finger, theta_p) -> np.ndarray:
    """Joint configurations (..., 2) of a coupled finger along its closing path.

    ``theta_p`` (...) proximal angles, clipped to the proximal range.
    """
    rp, rd, kp, kd, lo, span = _params(finger)
    t = np.clip(np.asarray(theta_p, dtype=float), lo[0], lo[0] + span[0])
    d = lo[1] + free_swing(t, finger.coupling.ratio, span[1], theta_rest=lo[0])
    return np.stack([t, d], axis=-1)


def tendon_excursion(finger, alpha) -> np.ndarray:
    """Tendon excursion e = r_p x_p + r_d x_d of configurations ``alpha`` (..., 2) -> (...)."""
    rp, rd, kp, kd, lo, span = _params(finger)
    a = np.asarray(alpha, dtype=float)
    return rp * (a[..., 0] - lo[0]) + rd * (a[..., 1] - lo[1])


def tendon_range(finger) -> float:
    """Full tendon travel e_max = r_p span_p + r_d span_d (input u = 1 commands it)."""
    rp, rd, kp, kd, lo, span = _params(finger)
    return float(rp * span[0] + rd * span[1])


def max_free_swing_tension(pulley_radii, stiffness, spans) -> float:
    """Largest tendon tension along the free-swing path over the whole tendon travel."""
    (rp, rd), (kp, kd) = pulley_radii, stiffness
    return float(max(kp * spans[0] / rp, kd * spans[1] / rd))


def default_tension(pulley_radii, stiffness, spans) -> float:
    """Default motor strength: :data:`TENSION_MARGIN` times :func:`max_free_swing_tension`."""
    return TENSION_MARGIN * max_free_swing_tension(pulley_radii, stiffness, spans)


def motor_weight(finger) -> float:
    """Energy the tendon motor stores per unit of normalised input: tension * e_max (its U_max)."""
    return float(finger.coupling.tension * tendon_range(finger))


def spring_energy(finger, alpha) -> np.ndarray:
    """0.5 k_p x_p^2 + 0.5 k_d x_d^2 of configurations (..., 2)."""
    rp, rd, kp, kd, lo, span = _params(finger)
    a = np.asarray(alpha, dtype=float)
    return 0.5 * kp * (a[..., 0] - lo[0]) ** 2 + 0.5 * kd * (a[..., 1] - lo[1]) ** 2


def unobstructed(finger, u) -> np.ndarray:
    """Rest configuration (..., 2) of a coupled finger at normalised tendon inputs ``u`` (...).

    The free-swing point whose excursion is ``u * e_max`` when the motor is strong enough to hold
    it (needed tension at most ``coupling.tension``); otherwise the stall point, where the springs
    balance the motor's largest tension.  This is the minimiser over the joint box of the energy of
    :mod:`cagekit.energy.tendon` (no object).
    """
    rp, rd, kp, kd, lo, span = _params(finger)
    T = finger.coupling.tension
    c = finger.coupling.ratio
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    S = u * (rp * span[0] + rd * span[1])
    # Phase 1: x_d = min(c x_p, span_d), x_p <= span_p; phase 2: x_p = span_p, distal closes.
    xb = span[1] / c  # proximal closing at which the distal joint reaches its stop
    e_b = (rp + rd * c) * xb if xb <= span[0] else np.inf
    e_1 = rp * span[0] + rd * min(c * span[0], span[1])  # end of phase 1 (proximal stop)
    x1 = np.where(S <= e_b, S / (rp + rd * c), (S - rd * span[1]) / rp)
    x1 = np.where(S <= e_1, x1, span[0])
    x2 = np.where(S <= e_1, np.minimum(c * x1, span[1]), (S - rp * span[0]) / rd)
    need = np.where(S <= e_1, kp * x1 / rp, kd * x2 / rd)
    stall = need > T * (1 + 1e-12)
    x1 = np.where(stall, min(T * rp / kp, span[0]), x1)
    x2 = np.where(stall, min(T * rd / kd, span[1]), x2)
    return np.stack([lo[0] + x1, lo[1] + np.clip(x2, 0.0, span[1])], axis=-1)
