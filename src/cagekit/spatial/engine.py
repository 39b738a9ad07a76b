"""The fast engine for spatial fingers: the shared algorithm of :mod:`cagekit.energy.engine` bound to DH
chains against solids.

* the model is :class:`DHChain` (joint types, DH table, base frame, mirror sign, link radius); the scene
  is the solid's ``params`` array (:mod:`cagekit.spatial.kernels`); a pose is the 6-vector
  (x, y, z, rx, ry, rz), rotation vector (:mod:`cagekit.spatial.objects`);
* a configuration is free when no link capsule overlaps the solid (touching allowed, tolerance
  :data:`cagekit.constants.TOL_CONTACT`); links far from the solid (beyond its bounding sphere plus the
  link radius) skip the exact test;
* the free-grid filler walks the joint grid level by level, keeping each prefix's frame (12 numbers), so
  joint j's link is tested once per prefix;
* a pose is out of reach when the solid's bounding sphere lies beyond the finger's reach from its base.

Admissibility is that of the planar model (docs: The model, The energy forward model, :mod:`cagekit.energy.engine`): no overlap, and
reachable from the open configuration by closing moves through free cells, each joined only when provably
collision-free (the cells' gap bounds, :func:`_gap_grid`, exceed the largest link motion between them,
:func:`chain_levers`).  :func:`finger_energy` has the planar contract.
Tendon-coupled fingers are solved by :func:`tendon_energy` on the same hooks (through
:mod:`cagekit.energy.coupled`), general chains by :mod:`cagekit.spatial.chainengine`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.closing import axis_extent
from cagekit.energy.coupled import solve_coupled_batch
from cagekit.energy.engine import batch_arrays, register_model, solve_batch
from cagekit.energy.hooks import model_record
from cagekit.kinematics.tendon import unobstructed
from cagekit.spatial.chainengine import default_sizes  # noqa: F401  (re-export: one sizing rule for every chain)
from cagekit.spatial.chainengine import finger_energy as chain_energy
from cagekit.spatial.kernels import (GAP_CAP, capsule_gap_lb, frame_levels, frame_row, next_level,  # noqa: F401
                                     point_segment_dist2, rotation_ctx, segment_solid_gap, segment_to_body,
                                     store_frame, to_body3)
from cagekit.spatial.model import SpatialFinger

__all__ = ["DHChain", "dh_chain", "finger_energy", "link_gaps", "tendon_energy", "tendon_rest", "default_sizes",
           "rotation_ctx",
           "chain_levers", "SPATIAL_TOL_P99", "SPATIAL_TOL_MAX"]

#: Stated accuracy against :mod:`cagekit.spatial.reference` (fractions of the finger's U_max, 99th percentile
#: and maximum over random 1-3 joint R/P DH fingers, cubes, boxes and spheres, tests/spatial/test_engine.py):
#: measured p99 0.65 % / max 0.67 % (seed 5, 105 pairs, 55 in contact) and 0.03 % / 0.17 % (seed 11), median
#: ~5e-9.  The residual comes from fingers with heavily weighted prismatic joints (rack and pinion, tau K ~ 10),
#: whose optimum slides along a contact further than the shared engine's single-step trade moves reach;
#: revolute fingers agree to ~1e-6.  The maximum is the planar engine's (FAST_TOL_MAX).
SPATIAL_TOL_P99 = 0.01
SPATIAL_TOL_MAX = 0.02

#: The spatial finger as the engine sees it (``SpatialFinger.kernel_arrays()`` as named fields).
DHChain = model_record("DHChain", "types dh base mirror radius collide",
                       "A spatial finger as the compiled engine sees it (:meth:`SpatialFinger.kernel_arrays`).", """\
dh : (n, 4) float
    Denavit-Hartenberg parameters per joint, ``[a, alpha, d, theta]`` (lengths normalised, angles in rad).
base : (4, 4) float
    Homogeneous transform of the finger base in the hand (palm) frame.
mirror : float
    +1.0, or -1.0 for a mirrored finger.
radius : float
    Link (capsule) radius, normalised length.
collide : (n,) int64
    1 where the link touches objects, 0 where it is ignored.
""")


def dh_chain(finger: SpatialFinger) -> DHChain:
    """The :class:`DHChain` of ``finger`` (its kernel arrays as named fields)."""
    return DHChain(*finger.kernel_arrays())


# --- frames as 12-tuples (rotation row-major, origin) ------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _base12(base):
    return (base[0, 0], base[0, 1], base[0, 2], base[1, 0], base[1, 1], base[1, 2], base[2, 0], base[2, 1],
            base[2, 2], base[0, 3], base[1, 3], base[2, 3])


@nb.njit(cache=True, inline="always")
def _step12(F, j, q, types, dh):
    """Frame over joint j at variable q: (new frame, end of the d part (px, py, pz), d, a)."""
    if types[j] == 0:
        d = dh[j, 2]
        th = dh[j, 3] + q
    else:
        d = q
        th = dh[j, 3]
    a = dh[j, 0]
    ct = math.cos(th)
    st = math.sin(th)
    ca = math.cos(dh[j, 1])
    sa = math.sin(dh[j, 1])
    px = F[9] + d * F[2]
    py = F[10] + d * F[5]
    pz = F[11] + d * F[8]
    x0 = ct * F[0] + st * F[1]
    x1 = ct * F[3] + st * F[4]
    x2 = ct * F[6] + st * F[7]
    y0 = -st * F[0] + ct * F[1]
    y1 = -st * F[3] + ct * F[4]
    y2 = -st * F[6] + ct * F[7]
    G = (x0, ca * y0 + sa * F[2], -sa * y0 + ca * F[2],
         x1, ca * y1 + sa * F[5], -sa * y1 + ca * F[5],
         x2, ca * y2 + sa * F[8], -sa * y2 + ca * F[8],
         px + a * x0, py + a * x1, pz + a * x2)
    return G, px, py, pz, d, a


@nb.njit(cache=True, inline="always")
def _seg_free(ax, ay, az, bx, by, bz, mirror, scene, ctx):
    """Capsule (radius ctx[13]) around hand-frame segment ab (before the mirror) does not overlap the solid."""
    qx, qy, qz, sx, sy, sz = segment_to_body(ax, ay, az, bx, by, bz, mirror, ctx)
    # bounding-sphere early-out: segment to centre (the body origin) farther than rho + radius
    if point_segment_dist2(0.0, 0.0, 0.0, qx, qy, qz, sx, sy, sz) > ctx[12] * ctx[12]:
        return True
    return segment_solid_gap(qx, qy, qz, sx, sy, sz, scene) - ctx[13] >= -TOL_CONTACT


@nb.njit(cache=True, inline="always")
def _link_free(F, G, px, py, pz, d, a, mirror, scene, ctx):
    if d != 0.0 and not _seg_free(F[9], F[10], F[11], px, py, pz, mirror, scene, ctx):
        return False
    if a != 0.0 and not _seg_free(px, py, pz, G[9], G[10], G[11], mirror, scene, ctx):
        return False
    return True


# --- engine hooks -------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _pose_context(model, scene, pose):
    return rotation_ctx(pose, scene, model.radius)


@nb.njit(cache=True)
def _config_free(alpha, model, scene, ctx):
    types = model.types
    dh = model.dh
    mirror = model.mirror
    F = _base12(model.base)
    for j in range(alpha.shape[0]):
        G, px, py, pz, d, a = _step12(F, j, alpha[j], types, dh)
        if model.collide[j] and not _link_free(F, G, px, py, pz, d, a, mirror, scene, ctx):
            return False
        F = G
    return True


@nb.njit(cache=True, inline="always")
def _seg_gap_bound(ax, ay, az, bx, by, bz, mirror, scene, ctx):
    """A lower bound of the capsule's signed gap to the solid: exact near it, and the distance to the
    bounding sphere (centre distance - rho - radius) beyond it."""
    qx, qy, qz, sx, sy, sz = segment_to_body(ax, ay, az, bx, by, bz, mirror, ctx)
    return capsule_gap_lb(qx, qy, qz, sx, sy, sz, ctx[12], ctx[13], scene)


@nb.njit(cache=True, inline="always")
def _link_gap(F, G, px, py, pz, d, a, mirror, scene, ctx):
    g = np.inf
    if d != 0.0:
        g = min(g, _seg_gap_bound(F[9], F[10], F[11], px, py, pz, mirror, scene, ctx))
    if a != 0.0:
        g = min(g, _seg_gap_bound(px, py, pz, G[9], G[10], G[11], mirror, scene, ctx))
    return g


@nb.njit(cache=True)
def _walk_grid(G, sizes, model, scene, ctx, gap, exact_free):
    """Level by level over the joint grid (prefix frames in two (total, 12) buffers, the link of joint j
    tested once per prefix of joints 0..j), into ``gap`` (C order): with ``exact_free`` the collision test
    (inf where free, -inf where not; cells under a colliding prefix are skipped), otherwise a lower bound
    of each cell's smallest link gap."""
    n = sizes.shape[0]
    total = gap.shape[0]
    types = model.types
    dh = model.dh
    mirror = model.mirror
    A, B, g0 = frame_levels(total, _base12(model.base))
    cnt = 1
    for j in range(n):
        N = sizes[j]
        last = j == n - 1
        for p in range(cnt):
            Fp = frame_row(A, p)
            gp = g0[p]
            for k in range(N):
                idx = p * N + k
                if exact_free and gp < 0.0:
                    gap[idx] = gp
                    continue
                Gk, px, py, pz, d, a = _step12(Fp, j, G[j, k], types, dh)
                if model.collide[j] == 0:
                    gap[idx] = gp
                elif exact_free:
                    gap[idx] = gp if _link_free(Fp, Gk, px, py, pz, d, a, mirror, scene, ctx) else -np.inf
                else:
                    gap[idx] = min(gp, _link_gap(Fp, Gk, px, py, pz, d, a, mirror, scene, ctx))
                if not last:
                    store_frame(B, idx, Gk)
        cnt *= N
        if not last:
            next_level(cnt, gap, g0, A, B)


@nb.njit(cache=True)
def _free_grid(G, sizes, model, scene, ctx, free):
    """The collision-free mask over the joint grid (:func:`_walk_grid`'s exact test)."""
    gap = np.empty(free.shape[0])
    _walk_grid(G, sizes, model, scene, ctx, gap, True)
    for i in range(free.shape[0]):
        free[i] = gap[i] > 0.0


@nb.njit(cache=True)
def _gap_grid(G, sizes, model, scene, ctx, gap):
    """Per grid cell, a lower bound of its smallest link gap (:func:`_walk_grid`)."""
    _walk_grid(G, sizes, model, scene, ctx, gap, False)


@nb.njit(cache=True)
def _gap_from(alpha, j0, model, scene, ctx):
    """A lower bound of the gap of the links of joints j0..n-1 (those that move with joint j0)."""
    F = _base12(model.base)
    g = np.inf
    for j in range(alpha.shape[0]):
        G, px, py, pz, d, a = _step12(F, j, alpha[j], model.types, model.dh)
        if j >= j0 and model.collide[j]:
            g = min(g, _link_gap(F, G, px, py, pz, d, a, model.mirror, scene, ctx))
        F = G
    return g


@nb.njit(cache=True)
def _out_of_reach(model, scene, ctx, G, sizes):
    """The solid's bounding sphere (plus the link radius, ctx[12]) lies beyond the chain's reach."""
    reach = 0.0
    for j in range(sizes.shape[0]):
        if model.types[j] == 0:
            reach += abs(model.dh[j, 0]) + abs(model.dh[j, 2])
        else:
            reach += abs(model.dh[j, 0]) + axis_extent(G, sizes, j)
    bx = model.base[0, 3] - ctx[9]
    by = model.mirror * model.base[1, 3] - ctx[10]
    bz = model.base[2, 3] - ctx[11]
    return math.sqrt(bx * bx + by * by + bz * bz) > reach + ctx[12]


@nb.njit(cache=True)
def _exact_cap_gap(ax, ay, az, bx, by, bz, mirror, scene, ctx):
    qx, qy, qz = to_body3(ax, mirror * ay, az, ctx)
    sx, sy, sz = to_body3(bx, mirror * by, bz, ctx)
    return segment_solid_gap(qx, qy, qz, sx, sy, sz, scene) - ctx[13]


@nb.njit(cache=True)
def link_gaps(alpha, model, scene, ctx, out):
    """Per-joint signed gap of its link capsule (both parts) to the solid, at most
    :data:`~cagekit.spatial.kernels.GAP_CAP`; out (n,) (the cap where the joint has no colliding link).  The
    engine's ``link_gaps`` hook (the local solver's constraints)."""
    F = _base12(model.base)
    for j in range(alpha.shape[0]):
        G, px, py, pz, d, a = _step12(F, j, alpha[j], model.types, model.dh)
        g = np.inf
        if model.collide[j] == 0:
            out[j] = GAP_CAP
            F = G
            continue
        if d != 0.0:
            g = min(g, _exact_cap_gap(F[9], F[10], F[11], px, py, pz, model.mirror, scene, ctx))
        if a != 0.0:
            g = min(g, _exact_cap_gap(px, py, pz, G[9], G[10], G[11], model.mirror, scene, ctx))
        out[j] = min(g, GAP_CAP)
        F = G


register_model(DHChain, pose_context=_pose_context, config_free=_config_free, free_grid=_free_grid,
               out_of_reach=_out_of_reach, gap_grid=_gap_grid, gap_from=_gap_from, link_gaps=link_gaps)


def chain_levers(finger: SpatialFinger) -> np.ndarray:
    """Per joint, the largest distance a point of the links it moves travels per unit of joint motion: for a
    revolute joint the reach of the chain beyond it plus the link radius, 1 for a prismatic one."""
    reach = [j.reach for j in finger.joints]
    return np.array([sum(reach[i:]) + finger.link_radius if j.type == "R" else 1.0
                     for i, j in enumerate(finger.joints)])


# --- Python fronts -----------------------------------------------------------------------------------------
def finger_energy(finger: SpatialFinger, solid, poses, setpoints, *, sizes=None, iters: int | None = None,
                  independent: bool = False):
    """Energy and displaced configuration of one spatial finger for every (set point, pose) pair.

    Parameters
    ----------
    finger : SpatialFinger
        Fully actuated (a tendon-coupled finger goes to :func:`tendon_energy`).
    solid : Solid
    poses : (P, 6) float
        Object poses (x, y, z, rotation vector), hand frame.
    setpoints : (S, n_actuators) float
    sizes : sequence of int, optional
        Joint-grid resolution (default :func:`default_sizes`).
    iters : int, optional
        Bisection steps of the contact refinement (default: the shared engine's).
    independent : bool
        U* of each set point a function of that set point and the pose only, not of the other set points
        of the batch (:func:`cagekit.energy.engine.solve_batch`; coupled fingers:
        :func:`cagekit.energy.coupled.solve_coupled_batch`).  Default False (unchanged).

    Returns
    -------
    energy : (S, P) float
        U*; NaN where the open finger overlaps the object.
    displaced : (S, P, n_joints) float
    """
    if not isinstance(finger, SpatialFinger):  # a general chain (cagekit.spatial.chain)
        return chain_energy(finger, solid, poses, setpoints, sizes=sizes, iters=iters, independent=independent)
    if finger.coupling is not None:
        return tendon_energy(finger, solid, poses, setpoints, sizes=sizes, independent=independent)
    poses, theta, sizes = batch_arrays(poses, setpoints, 6, finger.n_joints, sizes, default_sizes, finger)
    extra = {} if iters is None else {"iters": int(iters)}  # default: the shared engine's (as the planar front)
    return solve_batch(dh_chain(finger), solid.params, finger.lo, finger.hi, finger.weights, poses, theta, sizes,
                       levers=chain_levers(finger), independent=independent, **extra)


def tendon_rest(finger: SpatialFinger, u) -> np.ndarray:
    """Unobstructed (proximal, distal) rest of the tendon pair at inputs u (...) -> (..., 2)."""
    return unobstructed(finger.planar_tendon_finger(), u)


def tendon_energy(finger: SpatialFinger, solid, poses, inputs, *, sizes=None, iters: int = 20, rounds: int = 3,
                  seeds: int = 2, independent: bool = False):
    """Energy and displaced configuration of a coupled spatial finger for every (input, pose) pair, through the
    shared coupled engine (:mod:`cagekit.energy.coupled`; accuracy: :mod:`cagekit.spatial.tendon`).

    ``inputs`` (S, n_lead + 1): lead set points then the tendon input u.  Same contract as
    :func:`finger_energy` (``independent``: :func:`cagekit.energy.coupled.solve_coupled_batch`).
    """
    if finger.coupling is None:
        raise ValueError("this finger is not coupled")
    poses = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, 6))
    inputs = np.asarray(inputs, dtype=float).reshape(-1, finger.n_actuators)
    sizes = default_sizes(finger) if sizes is None else tuple(int(s) for s in sizes)
    rest = tendon_rest(finger, inputs[:, -1])
    return solve_coupled_batch(dh_chain(finger), solid.params, finger.lo, finger.hi,
                               finger.weights, finger.n_lead, finger.coupling, poses, inputs, rest, sizes,
                               iters=iters, rounds=rounds, seeds=seeds, independent=independent)
