"""The fast engine and forward kinematics of general spatial chains (:mod:`cagekit.spatial.chain`), and the joint-grid
sizing of every spatial finger (:func:`default_sizes`, re-exported by :mod:`cagekit.spatial.engine`).

The shared algorithm of :mod:`cagekit.energy.engine` bound to :class:`JointChain` (the compiled arrays of
a :class:`~cagekit.spatial.chain.ChainFinger`) against the solids of :mod:`cagekit.spatial.kernels`, as
:mod:`cagekit.spatial.engine` binds DH chains: the same pose context (rotation, bounding sphere), the same
contact tolerance, level-by-level grids (each prefix's body frame kept, so link j is tested once per
prefix of joints 0..j), and capsules of a radius per link.

A frame is 12 numbers: R row-major (9), then the origin (3), in the hand frame before the mirror.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.engine import batch_arrays, register_model, solve_batch
from cagekit.spatial.chain import ChainFinger
from cagekit.spatial.kernels import (GAP_CAP, capsule_gap_lb, frame_levels, frame_row, next_level, rotation_ctx,
                                     segment_to_body, store_frame)

__all__ = ["JointChain", "joint_chain", "chain_points", "chain_frames", "joint_origins", "finger_energy",
           "chain_levers", "coordinate_levers", "default_sizes"]

JointChain = namedtuple("JointChain", "types fixed axis seg seg_start seg_r slider_r mirror radius drive ratio offset "
                                     "level block reach")
JointChain.__doc__ = """A general chain as the compiled engine sees it (:meth:`ChainFinger.kernel_arrays`, plus
``reach``: an upper bound of the distance from the first joint's origin to any link point, slider motion
included).  The engine's coordinates are the motorised joints; joint j's value is
``offset[j] + ratio[j] * alpha[drive[j]]``."""


def joint_chain(finger: ChainFinger) -> JointChain:
    """The :class:`JointChain` of ``finger``."""
    reach = float(sum(j.reach for j in finger.joints))
    return JointChain(*finger.kernel_arrays(), reach)


# --- frames ---------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _compose(F, M):
    """F @ M of two 12-frames."""
    return (F[0] * M[0] + F[1] * M[3] + F[2] * M[6], F[0] * M[1] + F[1] * M[4] + F[2] * M[7],
            F[0] * M[2] + F[1] * M[5] + F[2] * M[8],
            F[3] * M[0] + F[4] * M[3] + F[5] * M[6], F[3] * M[1] + F[4] * M[4] + F[5] * M[7],
            F[3] * M[2] + F[4] * M[5] + F[5] * M[8],
            F[6] * M[0] + F[7] * M[3] + F[8] * M[6], F[6] * M[1] + F[7] * M[4] + F[8] * M[7],
            F[6] * M[2] + F[7] * M[5] + F[8] * M[8],
            F[0] * M[9] + F[1] * M[10] + F[2] * M[11] + F[9],
            F[3] * M[9] + F[4] * M[10] + F[5] * M[11] + F[10],
            F[6] * M[9] + F[7] * M[10] + F[8] * M[11] + F[11])


@nb.njit(cache=True, inline="always")
def _motion(t, axis, j, q):
    """The 12-frame of joint j's motion: rotation q about its axis (R) or translation q along it (P)."""
    ux = axis[j, 0]
    uy = axis[j, 1]
    uz = axis[j, 2]
    if t == 1:
        return (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, q * ux, q * uy, q * uz)
    c = math.cos(q)
    s = math.sin(q)
    v = 1.0 - c
    return (c + ux * ux * v, ux * uy * v - uz * s, ux * uz * v + uy * s,
            uy * ux * v + uz * s, c + uy * uy * v, uy * uz * v - ux * s,
            uz * ux * v - uy * s, uz * uy * v + ux * s, c + uz * uz * v, 0.0, 0.0, 0.0)


@nb.njit(cache=True, inline="always")
def _step(F, j, q, model):
    """Previous body frame F -> (joint frame J, body frame B) over joint j at q."""
    J = _compose(F, frame_row(model.fixed, j))
    return J, _compose(J, _motion(model.types[j], model.axis, j, q))


@nb.njit(cache=True, inline="always")
def _apply(F, x, y, z):
    return (F[0] * x + F[1] * y + F[2] * z + F[9], F[3] * x + F[4] * y + F[5] * z + F[10],
            F[6] * x + F[7] * y + F[8] * z + F[11])


# --- capsule gaps -------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _cap_gap(ax, ay, az, bx, by, bz, r, mirror, scene, ctx):
    """A lower bound of the signed gap of the capsule (radius r) around hand-frame segment ab (before the
    mirror): exact within the solid's bounding sphere (rho = ctx[12] - ctx[13]) plus r, the distance to it
    beyond."""
    qx, qy, qz, sx, sy, sz = segment_to_body(ax, ay, az, bx, by, bz, mirror, ctx)
    return capsule_gap_lb(qx, qy, qz, sx, sy, sz, ctx[12] - ctx[13] + r, r, scene)


@nb.njit(cache=True, inline="always")
def _link_gap(J, B, j, model, scene, ctx):
    """A lower bound of the gap of joint j's link (body frame B, joint frame J)."""
    g = np.inf
    m = model.mirror
    if model.slider_r[j] >= 0.0:
        g = min(g, _cap_gap(J[9], J[10], J[11], B[9], B[10], B[11], model.slider_r[j], m, scene, ctx))
    for k in range(model.seg_start[j], model.seg_start[j + 1]):
        s = model.seg
        ax, ay, az = _apply(B, s[k, 0], s[k, 1], s[k, 2])
        bx, by, bz = _apply(B, s[k, 3], s[k, 4], s[k, 5])
        g = min(g, _cap_gap(ax, ay, az, bx, by, bz, model.seg_r[k], m, scene, ctx))
    return g


_IDENT = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)


# --- engine hooks -------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _pose_context(model, scene, pose):
    return rotation_ctx(pose, scene, model.radius)


@nb.njit(cache=True, inline="always")
def _q(model, j, alpha):
    return model.offset[j] + model.ratio[j] * alpha[model.drive[j]]


@nb.njit(cache=True)
def _config_free(alpha, model, scene, ctx):
    F = _IDENT
    for j in range(model.types.shape[0]):
        J, B = _step(F, j, _q(model, j, alpha), model)
        if _link_gap(J, B, j, model, scene, ctx) < -TOL_CONTACT:
            return False
        F = B
    return True


@nb.njit(cache=True)
def _gap_grid(G, sizes, model, scene, ctx, gap):
    """Per grid cell, a lower bound of its smallest link gap, level by level (prefix body frames kept): level
    l places the joints of block l (the motorised joint l and the joints coupled to earlier ones after it)."""
    n = sizes.shape[0]
    total = gap.shape[0]
    A, Bb, g0 = frame_levels(total, _IDENT)
    X = np.zeros((total, n))  # the prefix's coordinates (coupled joints read earlier ones)
    Xb = np.zeros((total, n))
    alpha = np.zeros(n)
    cnt = 1
    for lev in range(n):
        N = sizes[lev]
        last = lev == n - 1
        for p in range(cnt):
            gp = g0[p]
            for c in range(lev):
                alpha[c] = X[p, c]
            for k in range(N):
                idx = p * N + k
                alpha[lev] = G[lev, k]
                F = frame_row(A, p)
                g = gp
                for j in range(model.block[lev], model.block[lev + 1]):
                    J, B = _step(F, j, _q(model, j, alpha), model)
                    g = min(g, _link_gap(J, B, j, model, scene, ctx))
                    F = B
                gap[idx] = g
                if not last:
                    store_frame(Bb, idx, F)
                    for c in range(lev + 1):
                        Xb[idx, c] = alpha[c]
        cnt *= N
        if not last:
            next_level(cnt, gap, g0, A, Bb)
            for i in range(cnt):
                for c in range(lev + 1):
                    X[i, c] = Xb[i, c]


@nb.njit(cache=True)
def _free_grid(G, sizes, model, scene, ctx, free):
    gap = np.empty(free.shape[0])
    _gap_grid(G, sizes, model, scene, ctx, gap)
    for i in range(free.shape[0]):
        free[i] = gap[i] >= -TOL_CONTACT


@nb.njit(cache=True)
def _gap_from(alpha, j0, model, scene, ctx):
    """A lower bound of the gap of the links that move with coordinate j0 (the joints placed at level >= j0)."""
    F = _IDENT
    g = np.inf
    for j in range(model.types.shape[0]):
        J, B = _step(F, j, _q(model, j, alpha), model)
        if model.level[j] >= j0:
            g = min(g, _link_gap(J, B, j, model, scene, ctx))
        F = B
    return g


@nb.njit(cache=True)
def _out_of_reach(model, scene, ctx, G, sizes):
    """The solid's bounding sphere (plus the largest link radius, ctx[12]) lies beyond the chain's reach."""
    bx = model.fixed[0, 9] - ctx[9]
    by = model.mirror * model.fixed[0, 10] - ctx[10]
    bz = model.fixed[0, 11] - ctx[11]
    return math.sqrt(bx * bx + by * by + bz * bz) > model.reach + ctx[12]


@nb.njit(cache=True)
def _link_gaps(alpha, model, scene, ctx, out):
    """Per coordinate, the least gap of the links it places (level), at most
    :data:`~cagekit.spatial.kernels.GAP_CAP`: the ``link_gaps`` hook.  Exact
    within the solid's bounding sphere plus the link radius, a lower bound beyond (:func:`_link_gap`)."""
    for i in range(out.shape[0]):
        out[i] = GAP_CAP
    F = _IDENT
    for j in range(model.types.shape[0]):
        J, B = _step(F, j, _q(model, j, alpha), model)
        lev = max(model.level[j], 0)
        out[lev] = min(out[lev], _link_gap(J, B, j, model, scene, ctx))
        F = B


register_model(JointChain, pose_context=_pose_context, config_free=_config_free, free_grid=_free_grid,
               out_of_reach=_out_of_reach, gap_grid=_gap_grid, gap_from=_gap_from, link_gaps=_link_gaps)


# --- forward kinematics -------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _batch_frames(Q, model, out):
    for i in range(Q.shape[0]):
        F = _IDENT
        for j in range(Q.shape[1]):
            J, B = _step(F, j, Q[i, j], model)
            for k in range(12):
                out[i, j, k] = B[k]
            F = B


def _flat(finger, q):
    a = np.asarray(q, dtype=float)
    if a.shape[-1] != finger.n_joints:
        raise ValueError(f"configuration has {a.shape[-1]} joints, the finger has {finger.n_joints}")
    return a, np.ascontiguousarray(a.reshape(-1, finger.n_joints))


def chain_frames(finger: ChainFinger, q) -> np.ndarray:
    """Body frames of every joint (..., n_chain, 4, 4) in the hand frame before the mirror, for coordinates
    (..., n_joints) (the motorised joints; :meth:`ChainFinger.joint_values`)."""
    a, flat = _flat(finger, q)
    n = finger.n_chain
    F = np.empty((len(flat), n, 12))
    _batch_frames(np.ascontiguousarray(finger.joint_values(flat)), joint_chain(finger), F)
    T = np.zeros((len(flat), n, 4, 4))
    T[..., :3, :3] = F[..., :9].reshape(len(flat), -1, 3, 3)
    T[..., :3, 3] = F[..., 9:]
    T[..., 3, 3] = 1.0
    return T.reshape(a.shape[:-1] + (n, 4, 4))


def chain_points(finger: ChainFinger, q) -> np.ndarray:
    """The finger's polyline (..., m, 3) in the hand frame (mirror applied): the first joint's origin, then
    each joint's link points (body frame), the last point the fingertip."""
    T = chain_frames(finger, q)
    pts = [(finger.base @ finger.joints[0].frame)[:3, 3] + np.zeros(T.shape[:-3] + (1, 3))]
    for i in range(finger.n_chain):
        P = finger.link_points(i)
        R, t = T[..., i, :3, :3], T[..., i, :3, 3]
        pts.append(np.einsum("...ab,mb->...ma", R, P) + t[..., None, :])
    out = np.concatenate(pts, axis=-2)
    if finger.mirror:
        out[..., 1] *= -1.0
    return out


def joint_origins(finger: ChainFinger, q) -> np.ndarray:
    """(..., n_chain + 1, 3): the body origins of every joint (on their axes) then the fingertip, hand frame,
    for coordinates (..., n_joints)."""
    T = chain_frames(finger, q)
    tip = np.einsum("...ab,b->...a", T[..., -1, :3, :3], finger.tip) + T[..., -1, :3, 3]
    out = np.concatenate([T[..., :, :3, 3], tip[..., None, :]], axis=-2)
    if finger.mirror:
        out[..., 1] *= -1.0
    return out


def chain_levers(finger: ChainFinger) -> np.ndarray:
    """Per coordinate, the largest distance a point of the links it moves travels per unit of its motion (the
    sum over the joints it drives of |ratio| times the joint's lever)."""
    reach = [j.reach for j in finger.joints]
    lever = [sum(reach[i:]) + finger.max_radius if j.type == "R" else 1.0 for i, j in enumerate(finger.joints)]
    drive, ratio, _ = finger.coupling_arrays()
    out = np.zeros(finger.n_joints)
    for i in range(finger.n_chain):
        out[drive[i]] += abs(ratio[i]) * lever[i]
    return out


def coordinate_levers(finger: ChainFinger) -> np.ndarray:
    """Per coordinate, its span times the reach it moves (:func:`chain_levers` without the link radius), for
    :func:`cagekit.spatial.engine.default_sizes`."""
    reach = [j.reach for j in finger.joints]
    lever = [max(sum(reach[i:]), 1e-3) if j.type == "R" else 1.0 for i, j in enumerate(finger.joints)]
    drive, ratio, _ = finger.coupling_arrays()
    out = np.zeros(finger.n_joints)
    for i in range(finger.n_chain):
        out[drive[i]] += abs(ratio[i]) * lever[i]
    return out * (finger.hi - finger.lo)


def default_sizes(finger, budget: int = 20000, minimum: int = 5) -> tuple[int, ...]:
    """Joint-grid resolution of a spatial finger (DH or general chain) with about ``budget`` cells, resolving
    tip motion evenly across joints.

    A joint's grid step moves the fingertip by at most (span / (N - 1)) times its lever (the chain
    length beyond a revolute joint; 1 for a prismatic one); N_j is chosen so that this is about the same
    for every joint.  Each axis has at least ``minimum`` values.
    """
    lever = []
    rest = [j.reach for j in finger.joints]
    for i, j in enumerate(finger.joints):
        span = j.range[1] - j.range[0]
        lev = max(sum(rest[i:]), 1e-3) if j.type == "R" else 1.0
        lever.append(span * lev)
    if getattr(finger, "n_chain", finger.n_joints) != finger.n_joints:  # a general chain with coupled joints
        lever = coordinate_levers(finger)
    lever = np.maximum(np.array(lever), 1e-9)
    n = len(lever)
    # prod(lever / delta + 1) ~ budget: solve for delta by bisection
    lo_, hi_ = 1e-6, float(lever.max())
    for _ in range(100):
        mid = math.sqrt(lo_ * hi_)
        cells = np.prod(np.maximum(np.ceil(lever / mid) + 1, minimum))
        if cells > budget:
            lo_ = mid
        else:
            hi_ = mid
    N = np.maximum(np.ceil(lever / hi_) + 1, minimum).astype(int)
    return tuple(int(v) for v in N[:n])


def finger_energy(finger: ChainFinger, solid, poses, setpoints, *, sizes=None, iters: int | None = None,
                  independent: bool = False):
    """Energy and displaced configuration of one general-chain finger for every (set point, pose) pair;
    the contract of :func:`cagekit.spatial.engine.finger_energy` (``independent``: each set point's U* a
    function of that set point and the pose only, :func:`cagekit.energy.engine.solve_batch`)."""
    poses, theta, sizes = batch_arrays(poses, setpoints, 6, finger.n_joints, sizes, default_sizes, finger)
    extra = {} if iters is None else {"iters": int(iters)}
    return solve_batch(joint_chain(finger), solid.params, finger.lo, finger.hi, finger.weights, poses, theta, sizes,
                       levers=chain_levers(finger), independent=independent, **extra)
