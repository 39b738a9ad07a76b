"""Configuration-space kernels shared by the solvers: collision tests of whole finger configurations
and free-space grids.

Admissibility (docs: The model, The energy forward model): a displaced configuration alpha is admissible when no link overlaps
the object and alpha lies in the connected component of collision-free configurations (within the
joint ranges) that contains the open configuration ``lo``: the finger cannot have passed through
the object while closing.  Links are zero-thickness segments; contact anywhere along a link counts.
The palm and the finger do not collide with each other (joint ranges keep first links above it).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.jointgrids import joint_grid
from cagekit.geometry.kernels import point_segment_dist, segment_shape_gap, to_body
from cagekit.kinematics.fk import chain_step

__all__ = ["config_gap", "config_free", "free_grid", "joint_grids"]


@nb.njit(cache=True, inline="always")
def body_link(x, y, nx, ny, sign, px, py, c, s):
    """The link from (x, y) to (nx, ny) (right-finger hand frame; mirrored by ``sign``) in the body frame of the
    object at (px, py) with cos/sin of beta = (c, s): (ax, ay, bx, by)."""
    ax, ay = to_body(sign * x, y, px, py, c, s)
    bx, by = to_body(sign * nx, ny, px, py, c, s)
    return ax, ay, bx, by


@nb.njit(cache=True, inline="always")
def _level_link(j, a, p, bx0, by0, bpsi, palm, types, lengths, angles, sign, px, py, c, s):
    """Joint j at ``a`` after prefix p of a level-by-level walk: the link end and frame angle (right-finger
    hand frame) and the link in the body frame, (nx, ny, psi, ax, ay, bx, by)."""
    x = bx0[p]
    y = by0[p]
    nx, ny, psi, _ = chain_step(j, a, x, y, bpsi[p], palm, types, lengths, angles)
    ax, ay, bx, by = body_link(x, y, nx, ny, sign, px, py, c, s)
    return nx, ny, psi, ax, ay, bx, by


@nb.njit(cache=True, inline="always")
def _start_level(base_r, bx0, by0, bpsi):
    """The walk's single empty prefix: the finger base, frame angle 0."""
    bx0[0] = base_r[0]
    by0[0] = base_r[1]
    bpsi[0] = 0.0


@nb.njit(cache=True, inline="always")
def _store(idx, nx, ny, psi, bx1, by1, bpsi1):
    bx1[idx] = nx
    by1[idx] = ny
    bpsi1[idx] = psi


@nb.njit(cache=True, inline="always")
def _next_level(cnt, bx0, by0, bpsi, bx1, by1, bpsi1):
    """The level just written becomes the next level's prefixes (first ``cnt`` entries)."""
    for i in range(cnt):
        bx0[i] = bx1[i]
        by0[i] = by1[i]
        bpsi[i] = bpsi1[i]


@nb.njit(cache=True)
def config_gap(alpha, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s):
    """Smallest signed gap between any link of configuration ``alpha`` and the object at
    (px, py) with cos/sin of beta = (c, s).  Also returns nothing else: a float."""
    x, y, psi, palm = base_r[0], base_r[1], 0.0, True
    g = np.inf
    for j in range(alpha.shape[0]):
        nx, ny, psi, palm = chain_step(j, alpha[j], x, y, psi, palm, types, lengths, angles)
        ax, ay, bx, by = body_link(x, y, nx, ny, sign, px, py, c, s)
        gj = segment_shape_gap(ax, ay, bx, by, discs, verts, starts)
        if gj < g:
            g = gj
        x, y = nx, ny
    return g


@nb.njit(cache=True)
def path_gap_ok(a, b, t, tol, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s):
    """True when every configuration a + (b - a) * t_i (t (m,)) has :func:`config_gap` >= -tol (the reference's
    straight-motion test, compiled)."""
    q = np.empty(a.shape[0])
    for i in range(t.shape[0]):
        for j in range(a.shape[0]):
            q[j] = a[j] + (b[j] - a[j]) * t[i]
        if config_gap(q, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s) < -tol:
            return False
    return True


@nb.njit(cache=True)
def link_gaps(alpha, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s, out):
    """Per-link signed gaps of configuration ``alpha``; out (n,)."""
    x, y, psi, palm = base_r[0], base_r[1], 0.0, True
    for j in range(alpha.shape[0]):
        nx, ny, psi, palm = chain_step(j, alpha[j], x, y, psi, palm, types, lengths, angles)
        ax, ay, bx, by = body_link(x, y, nx, ny, sign, px, py, c, s)
        out[j] = segment_shape_gap(ax, ay, bx, by, discs, verts, starts)
        x, y = nx, ny


@nb.njit(cache=True, inline="always")
def segment_free(ax, ay, bx, by, rho, discs, verts, starts):
    """Body-frame segment does not overlap the shape.  A segment farther than rho from the body
    origin misses the bounding disc, so most links far from the object skip the exact test."""
    if point_segment_dist(0.0, 0.0, ax, ay, bx, by) > rho:
        return True
    return segment_shape_gap(ax, ay, bx, by, discs, verts, starts) >= -TOL_CONTACT


@nb.njit(cache=True, inline="always")
def segment_gap_lb(ax, ay, bx, by, rho, discs, verts, starts):
    """A lower bound of the signed gap, exact near the object: far links get the bounding-disc gap."""
    d = point_segment_dist(0.0, 0.0, ax, ay, bx, by)
    if d > rho:
        return d - rho
    return segment_shape_gap(ax, ay, bx, by, discs, verts, starts)


@nb.njit(cache=True)
def gap_grid(G, sizes, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s,
             gap, bx0, by0, bpsi, bx1, by1, bpsi1, g0, far0, far1):
    """Lower bound of the smallest link gap over the Cartesian joint grid, C order, into ``gap``.

    Same level-by-level evaluation as :func:`free_grid`; a cell is free iff gap >= -TOL_CONTACT.
    When the rest of the chain beyond a prefix cannot reach the object's bounding disc (the joint
    lies farther from the object than the remaining reach plus rho), the whole subtree gets that
    distance as its bound without any more kinematics.  The engine joins two neighbouring free
    cells only when their gaps add up to more than the largest link motion between them.
    """
    n = sizes.shape[0]
    rho = shape_rho(discs, verts)
    # rest[j]: largest reach of links j..n-1 (prismatic links at their largest extension).
    rest = np.zeros(n + 1)
    for j in range(n - 1, -1, -1):
        ext = lengths[j] if types[j] == 0 else max(abs(G[j, 0]), abs(G[j, sizes[j] - 1]))
        rest[j] = rest[j + 1] + ext
    _start_level(base_r, bx0, by0, bpsi)
    g0[0] = np.inf
    far0[0] = False
    cnt = 1
    palm = True
    for j in range(n):
        N = sizes[j]
        for p in range(cnt):
            for k in range(N):
                idx = p * N + k
                if g0[p] < -TOL_CONTACT or far0[p]:
                    gap[idx] = g0[p]
                    far1[idx] = far0[p]
                    continue
                nx, ny, psi, ax, ay, qx, qy = _level_link(j, G[j, k], p, bx0, by0, bpsi, palm, types, lengths, angles,
                                                          sign, px, py, c, s)
                g = min(g0[p], segment_gap_lb(ax, ay, qx, qy, rho, discs, verts, starts))
                dq = math.sqrt(qx * qx + qy * qy) - rest[j + 1] - rho
                far1[idx] = dq > 0.0
                if dq > 0.0 and dq < g:
                    g = dq
                gap[idx] = g
                _store(idx, nx, ny, psi, bx1, by1, bpsi1)
        cnt *= N
        palm = palm and types[j] == 1
        _next_level(cnt, bx0, by0, bpsi, bx1, by1, bpsi1)
        for i in range(cnt):
            g0[i] = gap[i]
            far0[i] = far1[i]


def chain_levers(finger) -> np.ndarray:
    """Per joint, the largest distance a link point can move per unit motion of that joint: a
    revolute joint's reach to the end of the chain (P links at full extension), 1 for a prismatic one."""
    ext = [j.length if j.type == "R" else max(abs(j.range[0]), abs(j.range[1])) for j in finger.joints]
    return np.array([sum(ext[i:]) if j.type == "R" else 1.0 for i, j in enumerate(finger.joints)])


@nb.njit(cache=True)
def config_free(alpha, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s):
    """No link of configuration ``alpha`` overlaps the object (touching allowed)."""
    return config_free_rho(alpha, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s,
                           shape_rho(discs, verts))


@nb.njit(cache=True, inline="always")
def config_free_rho(alpha, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s, rho):
    """:func:`config_free` with the shape's bounding radius ``rho`` (:func:`shape_rho`) given."""
    x, y, psi, palm = base_r[0], base_r[1], 0.0, True
    for j in range(alpha.shape[0]):
        nx, ny, psi, palm = chain_step(j, alpha[j], x, y, psi, palm, types, lengths, angles)
        ax, ay, bx, by = body_link(x, y, nx, ny, sign, px, py, c, s)
        if not segment_free(ax, ay, bx, by, rho, discs, verts, starts):
            return False
        x, y = nx, ny
    return True


@nb.njit(cache=True)
def shape_rho(discs, verts):
    """Radius of the body-origin-centred disc that bounds the shape."""
    r = 0.0
    for k in range(discs.shape[0]):
        r = max(r, math.sqrt(discs[k, 0] ** 2 + discs[k, 1] ** 2) + discs[k, 2])
    for k in range(verts.shape[0]):
        r = max(r, math.sqrt(verts[k, 0] ** 2 + verts[k, 1] ** 2))
    return r * (1.0 + 1e-12) + 1e-12


@nb.njit(cache=True)
def free_grid(G, sizes, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s,
              free, bx0, by0, bpsi, bx1, by1, bpsi1, ok0):
    """Collision-free mask over the Cartesian joint grid, C order, written to ``free`` (prod(sizes),).

    ``G`` (n, Nmax) holds joint j's grid values in ``G[j, :sizes[j]]``.  The chain is evaluated
    level by level so that link j is tested once per prefix (joints 0..j), not once per cell.
    The remaining arguments are work buffers of length prod(sizes).
    """
    n = sizes.shape[0]
    rho = shape_rho(discs, verts)
    _start_level(base_r, bx0, by0, bpsi)
    ok0[0] = True
    cnt = 1
    palm = True
    for j in range(n):
        N = sizes[j]
        for p in range(cnt):
            for k in range(N):
                idx = p * N + k
                if not ok0[p]:
                    free[idx] = False
                    continue
                nx, ny, psi, ax, ay, qx, qy = _level_link(j, G[j, k], p, bx0, by0, bpsi, palm, types, lengths, angles,
                                                          sign, px, py, c, s)
                free[idx] = segment_free(ax, ay, qx, qy, rho, discs, verts, starts)
                _store(idx, nx, ny, psi, bx1, by1, bpsi1)
        cnt *= N
        palm = palm and types[j] == 1
        # Next level reads this level's state: swap by copying (buffers are small).
        _next_level(cnt, bx0, by0, bpsi, bx1, by1, bpsi1)
        for i in range(cnt):
            ok0[i] = free[i]


def joint_grids(lo: np.ndarray, hi: np.ndarray, sizes) -> tuple[np.ndarray, np.ndarray]:
    """Uniform joint grids including both hard stops (:func:`cagekit.energy.jointgrids.joint_grid`)."""
    return joint_grid(lo, hi, sizes)


def free_mask(finger, shape, pose, sizes, insert=None) -> tuple[np.ndarray, np.ndarray]:
    """Collision-free mask of ``finger`` against ``shape`` at ``pose`` on a joint grid.

    ``insert`` (n,) optionally adds one value per joint to its axis (kept sorted), e.g. the set
    point, so that the grid resolves configurations between the last uniform value and it.
    Returns ``(free (sizes...) bool, G)``; the axes are ``G[j, :free.shape[j]]``.  Python front
    used by the reference solver and tests.
    """
    G, sizes = joint_grids(finger.lo, finger.hi, sizes)
    if insert is not None:
        axes = [np.unique(np.append(G[j, :sizes[j]], insert[j])) for j in range(len(sizes))]
        sizes = np.array([len(a) for a in axes], dtype=np.int64)
        G = np.zeros((len(sizes), int(sizes.max())))
        for j, a in enumerate(axes):
            G[j, :len(a)] = a
    total = int(np.prod(sizes))
    buf = [np.empty(total) for _ in range(6)]
    ok = np.empty(total, dtype=np.bool_)
    free = np.empty(total, dtype=np.bool_)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    free_grid(G, sizes, *finger.kernel_arrays(), *shape.kernel_arrays, float(pose[0]), float(pose[1]), c, s,
              free, *buf, ok)
    return free.reshape(tuple(sizes)), G
