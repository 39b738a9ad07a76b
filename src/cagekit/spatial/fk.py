"""Vectorised forward kinematics of DH chains (compiled), and the link segments the collision tests use.

A frame is 12 numbers: the rotation R (row-major 3 x 3) and the origin o, in the hand frame *before*
the finger's mirror (the mirror y -> -y is applied to points only, when they leave the chain).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.spatial.model import SpatialFinger

__all__ = ["finger_frames", "finger_points", "finger_segments", "dh_matrix"]


def dh_matrix(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """The standard DH transform Rz(theta) Tz(d) Tx(a) Rx(alpha), (4, 4)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


@nb.njit(cache=True, inline="always")
def joint_values(j, q, types, dh):
    """(d, theta) of joint j at joint variable q."""
    if types[j] == 0:
        return dh[j, 2], dh[j, 3] + q
    return q, dh[j, 3]


@nb.njit(cache=True)
def step_frame(F, j, q, types, dh, out):
    """Frame i-1 (F, 12) -> frame i (out, 12) over joint j = i - 1; returns (px, py, pz) = o + d z, the
    end of the link's d part (the start of its a part)."""
    d, th = joint_values(j, q, types, dh)
    a = dh[j, 0]
    al = dh[j, 1]
    ct = math.cos(th)
    st = math.sin(th)
    ca = math.cos(al)
    sa = math.sin(al)
    # columns of R: x = (F0, F3, F6), y = (F1, F4, F7), z = (F2, F5, F8)
    px = F[9] + d * F[2]
    py = F[10] + d * F[5]
    pz = F[11] + d * F[8]
    # x' = ct x + st y ; y'' = -st x + ct y (after Rz); then Rx(alpha): y' = ca y'' + sa z ; z' = -sa y'' + ca z
    for r in range(3):
        xr = F[3 * r]
        yr = F[3 * r + 1]
        zr = F[3 * r + 2]
        x1 = ct * xr + st * yr
        y1 = -st * xr + ct * yr
        out[3 * r] = x1
        out[3 * r + 1] = ca * y1 + sa * zr
        out[3 * r + 2] = -sa * y1 + ca * zr
    out[9] = px + a * out[0]
    out[10] = py + a * out[3]
    out[11] = pz + a * out[6]
    return px, py, pz


@nb.njit(cache=True)
def base_frame(base, out):
    for r in range(3):
        for c in range(3):
            out[3 * r + c] = base[r, c]
        out[9 + r] = base[r, 3]


@nb.njit(cache=True)
def _chain_points(q, types, dh, base, mirror, out):
    """Points of one configuration: out (2 n + 1, 3): base origin, then per joint the end of its d part
    and the end of its a part (the next frame's origin)."""
    F = np.empty(12)
    G = np.empty(12)
    base_frame(base, F)
    out[0, 0] = F[9]
    out[0, 1] = mirror * F[10]
    out[0, 2] = F[11]
    for j in range(q.shape[0]):
        px, py, pz = step_frame(F, j, q[j], types, dh, G)
        out[2 * j + 1, 0] = px
        out[2 * j + 1, 1] = mirror * py
        out[2 * j + 1, 2] = pz
        out[2 * j + 2, 0] = G[9]
        out[2 * j + 2, 1] = mirror * G[10]
        out[2 * j + 2, 2] = G[11]
        for k in range(12):
            F[k] = G[k]


@nb.njit(cache=True)
def _batch_points(Q, types, dh, base, mirror, out):
    for i in range(Q.shape[0]):
        _chain_points(Q[i], types, dh, base, mirror, out[i])


@nb.njit(cache=True)
def _batch_frames(Q, types, dh, base, out):
    F = np.empty(12)
    G = np.empty(12)
    for i in range(Q.shape[0]):
        base_frame(base, F)
        for k in range(12):
            out[i, 0, k] = F[k]
        for j in range(Q.shape[1]):
            step_frame(F, j, Q[i, j], types, dh, G)
            for k in range(12):
                F[k] = G[k]
                out[i, j + 1, k] = G[k]


def _flat(finger: SpatialFinger, q):
    a = np.asarray(q, dtype=float)
    if a.shape[-1] != finger.n_joints:
        raise ValueError(f"configuration has {a.shape[-1]} joints, the finger has {finger.n_joints}")
    return a, np.ascontiguousarray(a.reshape(-1, finger.n_joints))


def finger_frames(finger: SpatialFinger, q) -> np.ndarray:
    """Frames 0..n as 4x4 transforms, (..., n + 1, 4, 4), for configurations (..., n_joints).

    The mirror flag is *not* applied (a mirrored finger's frames are those of the chain described,
    reflected y -> -y; reflect points with :func:`finger_points`).
    """
    a, flat = _flat(finger, q)
    types, dh, base = finger.kernel_arrays()[:3]
    F = np.empty((len(flat), finger.n_joints + 1, 12))
    _batch_frames(flat, types, dh, base, F)
    T = np.zeros((len(flat), finger.n_joints + 1, 4, 4))
    T[..., :3, :3] = F[..., :9].reshape(len(flat), -1, 3, 3)
    T[..., :3, 3] = F[..., 9:]
    T[..., 3, 3] = 1.0
    return T.reshape(a.shape[:-1] + (finger.n_joints + 1, 4, 4))


def finger_points(finger: SpatialFinger, q) -> np.ndarray:
    """Chain points (..., 2 n + 1, 3) in the hand frame (mirror applied).

    Point 0 is the base origin; for joint j, point 2 j + 1 ends the link's d part and point 2 j + 2 its
    a part (frame j + 1's origin), so the link polyline is points 2 j .. 2 j + 2.
    """
    if not isinstance(finger, SpatialFinger):  # a general chain: its link polyline
        from cagekit.spatial.chainengine import chain_points

        return chain_points(finger, q)
    a, flat = _flat(finger, q)
    types, dh, base, mirror = finger.kernel_arrays()[:4]
    out = np.empty((len(flat), 2 * finger.n_joints + 1, 3))
    _batch_points(flat, types, dh, base, mirror, out)
    return out.reshape(a.shape[:-1] + (2 * finger.n_joints + 1, 3))


def finger_segments(finger: SpatialFinger, q) -> np.ndarray:
    """All 2 n link segments (..., 2 n, 2, 3) (zero-length ones included) of configurations (..., n)."""
    p = finger_points(finger, q)
    return np.stack([p[..., :-1, :], p[..., 1:, :]], axis=-2)


def tip(finger: SpatialFinger, q) -> np.ndarray:
    """Fingertip positions (..., 3)."""
    return finger_points(finger, q)[..., -1, :]
