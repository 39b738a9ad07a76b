"""Vectorised planar forward kinematics."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.kinematics.model import Finger, Hand
from cagekit.kinematics.tendon import unobstructed

__all__ = ["finger_points", "hand_points"]


@nb.njit(cache=True, inline="always")
def chain_step(j, a, x, y, psi, palm, types, lengths, angles):
    """Advance the right-finger chain over joint j at displacement a.

    ``palm`` is True while every joint so far is prismatic: such joints move the finger base in the
    palm's frame (direction pi - angle) and leave the frame unchanged, so the first revolute joint
    is measured from +x.  Returns the link end (x, y), the new frame angle and the new palm flag.
    """
    if types[j] == 0:
        psi = psi + a
        return x + lengths[j] * math.cos(psi), y + lengths[j] * math.sin(psi), psi, False
    if palm:
        d = math.pi - angles[j]
        return x + a * math.cos(d), y + a * math.sin(d), psi, True
    psi = psi + angles[j]
    return x + a * math.cos(psi), y + a * math.sin(psi), psi, False


@nb.njit(cache=True)
def chain_points(alpha, types, lengths, angles, base_r, sign, out):
    """Joint positions of one configuration.

    alpha (n,), out (n + 1, 2): out[0] is the base, out[k + 1] the end of link k, hand frame.
    The chain is evaluated as a right finger and mirrored by ``sign`` on x.
    """
    n = alpha.shape[0]
    psi = 0.0
    palm = True
    x = base_r[0]
    y = base_r[1]
    out[0, 0] = sign * x
    out[0, 1] = y
    for j in range(n):
        x, y, psi, palm = chain_step(j, alpha[j], x, y, psi, palm, types, lengths, angles)
        out[j + 1, 0] = sign * x
        out[j + 1, 1] = y


@nb.njit(cache=True)
def _batch_points(alpha, types, lengths, angles, base_r, sign, out):
    for i in range(alpha.shape[0]):
        chain_points(alpha[i], types, lengths, angles, base_r, sign, out[i])


def finger_points(finger: Finger, alpha) -> np.ndarray:
    """Joint positions for configurations ``alpha`` of shape (..., n_joints).

    A coupled (tendon-driven) finger also takes its input (..., 1), the normalised tendon set
    point: the points are then those of its commanded pose, the unobstructed rest
    (:func:`cagekit.kinematics.tendon.unobstructed`), as a fully actuated finger's set point is
    its commanded pose.

    Returns
    -------
    (..., n_joints + 1, 2) float
        Point 0 is the base (joint 1); point k + 1 is the distal end of link k, hand frame.
    """
    a = np.asarray(alpha, dtype=float)
    if finger.coupling is not None and a.shape[-1] == 1:
        a = unobstructed(finger, a[..., 0])
    if a.shape[-1] != finger.n_joints:
        raise ValueError(f"alpha has {a.shape[-1]} joints, the finger has {finger.n_joints}")
    flat = np.ascontiguousarray(a.reshape(-1, finger.n_joints))
    out = np.empty((len(flat), finger.n_joints + 1, 2))
    _batch_points(flat, *finger.kernel_arrays(), out)
    return out.reshape(a.shape[:-1] + (finger.n_joints + 1, 2))


def finger_segments(finger: Finger, alpha) -> np.ndarray:
    """Link segments (..., n_joints, 4) as (ax, ay, bx, by)."""
    p = finger_points(finger, alpha)
    return np.concatenate([p[..., :-1, :], p[..., 1:, :]], axis=-1)


def hand_points(hand: Hand, setpoints) -> list[np.ndarray]:
    """Per-finger joint positions for hand configurations (..., n_joints) or inputs (..., n_actuators)."""
    return [finger_points(f, a) for f, a in zip(hand.fingers, hand.split(setpoints))]
