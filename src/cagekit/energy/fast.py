"""Fast engine, planar model: U*(theta, q) for all set points and poses of one finger at once.

The algorithm (joint-grid free mask, flood fill from the open configuration, prefix maximum of
w . alpha, continuous contact refinement) lives in :mod:`cagekit.energy.engine` and is shared with
the spatial model (:mod:`cagekit.spatial.engine`).  This module binds the planar chain of
:mod:`cagekit.kinematics` and the planar shapes of :mod:`cagekit.geometry` to it:

* the model is :class:`PlanarChain` (types, lengths, angles, right-finger base, mirror sign), the
  scene is ``(discs, verts, starts)`` of :attr:`Shape.kernel_arrays`, a pose is (x, y, beta);
* collision tests are those of :mod:`cagekit.energy.cspace` (zero-thickness segment links, exact
  shape kernels; the hot single-configuration test reads the shape's bounding radius from the pose
  context instead of recomputing it);
* a pose is out of reach when the object's bounding disc lies beyond the finger's reach from its base.

Per pose the cost is prod(sizes) link tests for the grid and O(S * n * iterations) for the
refinement of S set points; poses run in parallel (Numba ``prange``).  Accuracy against the
reference solver is stated in :mod:`cagekit.constants` (FAST_TOL_P99, FAST_TOL_MAX).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from cagekit.energy import cspace
from cagekit.energy.engine import register_model, solve_batch
from cagekit.geometry.kernels import to_body
from cagekit.kinematics.fk import chain_step
from cagekit.kinematics.model import Finger

__all__ = ["finger_energy", "default_sizes", "PlanarChain"]

#: Default grid resolution per joint, by the number of joints of the finger.
_SIZES = {1: (513,), 2: (97, 49), 3: (49, 25, 25)}

#: The planar finger as the engine sees it: ``Finger.kernel_arrays()`` as named fields.
PlanarChain = namedtuple("PlanarChain", "types lengths angles base_r sign")
PlanarChain.__doc__ = """A planar finger as the compiled engine sees it (:meth:`Finger.kernel_arrays`).

Attributes
----------
types : (n,) int64
    Joint types, 0 = revolute, 1 = prismatic.
lengths : (n,) float
    Link lengths (normalised).
angles : (n,) float
    Fixed direction phi of each prismatic joint relative to the previous link (rad; 0 for revolute).
base_r : (2,) float
    The finger base as a right finger, (sign * base_x, base_y), hand frame.
sign : float
    +1.0 for a right finger, -1.0 for a left one (mirrored about the y axis).
"""


def default_sizes(finger: Finger) -> tuple[int, ...]:
    """Default joint-grid resolution for a finger (more joints, coarser per joint)."""
    return _SIZES.get(finger.n_joints, (13,) * finger.n_joints)


# --- engine hooks (see cagekit.energy.engine) ----------------------------------------------------------------
@nb.njit(cache=True)
def _pose_context(model, scene, pose):
    """(px, py, cos beta, sin beta, rho): rho bounds the shape about its reference point."""
    return pose[0], pose[1], math.cos(pose[2]), math.sin(pose[2]), cspace.shape_rho(scene[0], scene[1])


@nb.njit(cache=True)
def _config_free(alpha, model, scene, ctx):
    """:func:`cspace.config_free` with the bounding radius rho taken from the pose context (the hot test)."""
    types, lengths, angles, base_r, sign = model
    discs, verts, starts = scene
    px, py, c, s, rho = ctx
    psi = 0.0
    palm = True
    x = base_r[0]
    y = base_r[1]
    for j in range(alpha.shape[0]):
        nx, ny, psi, palm = chain_step(j, alpha[j], x, y, psi, palm, types, lengths, angles)
        ax, ay = to_body(sign * x, y, px, py, c, s)
        bx, by = to_body(sign * nx, ny, px, py, c, s)
        if not cspace.segment_free(ax, ay, bx, by, rho, discs, verts, starts):
            return False
        x = nx
        y = ny
    return True


@nb.njit(cache=True)
def _free_grid(G, sizes, model, scene, ctx, free):
    total = free.shape[0]
    b0 = np.empty(total)
    b1 = np.empty(total)
    b2 = np.empty(total)
    b3 = np.empty(total)
    b4 = np.empty(total)
    b5 = np.empty(total)
    ok = np.empty(total, dtype=np.bool_)
    cspace.free_grid(G, sizes, model.types, model.lengths, model.angles, model.base_r, model.sign,
                     scene[0], scene[1], scene[2], ctx[0], ctx[1], ctx[2], ctx[3], free, b0, b1, b2, b3, b4, b5, ok)


@nb.njit(cache=True)
def _gap_grid(G, sizes, model, scene, ctx, gap):
    total = gap.shape[0]
    b0 = np.empty(total)
    b1 = np.empty(total)
    b2 = np.empty(total)
    b3 = np.empty(total)
    b4 = np.empty(total)
    b5 = np.empty(total)
    g0 = np.empty(total)
    far0 = np.empty(total, dtype=np.bool_)
    far1 = np.empty(total, dtype=np.bool_)
    cspace.gap_grid(G, sizes, model.types, model.lengths, model.angles, model.base_r, model.sign,
                    scene[0], scene[1], scene[2], ctx[0], ctx[1], ctx[2], ctx[3], gap, b0, b1, b2, b3, b4, b5, g0,
                    far0, far1)


@nb.njit(cache=True)
def _gap_from(alpha, j0, model, scene, ctx):
    """Lower bound of the gap of links j0..n-1 (the links that move with joint j0)."""
    types, lengths, angles, base_r, sign = model
    discs, verts, starts = scene
    px, py, c, s, rho = ctx
    psi = 0.0
    palm = True
    x = base_r[0]
    y = base_r[1]
    g = np.inf
    for j in range(alpha.shape[0]):
        nx, ny, psi, palm = chain_step(j, alpha[j], x, y, psi, palm, types, lengths, angles)
        if j >= j0:
            ax, ay = to_body(sign * x, y, px, py, c, s)
            bx, by = to_body(sign * nx, ny, px, py, c, s)
            g = min(g, cspace.segment_gap_lb(ax, ay, bx, by, rho, discs, verts, starts))
        x = nx
        y = ny
    return g


@nb.njit(cache=True)
def _out_of_reach(model, scene, ctx, G, sizes):
    """The object's bounding disc (radius rho) lies beyond the finger's largest reach from its base."""
    reach = 0.0
    for j in range(sizes.shape[0]):
        reach += model.lengths[j] if model.types[j] == 0 else max(abs(G[j, 0]), abs(G[j, sizes[j] - 1]))
    bx = model.sign * model.base_r[0]
    by = model.base_r[1]
    return math.sqrt((ctx[0] - bx) ** 2 + (ctx[1] - by) ** 2) > reach + ctx[4]


register_model(PlanarChain, pose_context=_pose_context, config_free=_config_free, free_grid=_free_grid,
               out_of_reach=_out_of_reach, gap_grid=_gap_grid, gap_from=_gap_from)


def planar_chain(finger: Finger) -> PlanarChain:
    """The engine model of a planar finger."""
    return PlanarChain(*finger.kernel_arrays())


def finger_energy(finger: Finger, shape, poses, setpoints, *, sizes=None, iters: int = 8):
    """Energy and displaced configuration of one finger for every (set point, pose) pair.

    Parameters
    ----------
    finger : Finger
    shape : Shape
    poses : (P, 3) float
        Object poses (x, y, beta), hand frame.
    setpoints : (S, n_joints) float
        Commanded set points, inside the joint ranges.
    sizes : sequence of int, optional
        Joint-grid resolution; default :func:`default_sizes`.
    iters : int
        Bisection steps of the contact refinement (each halves a sub-step of the grid).

    Returns
    -------
    energy : (S, P) float
        U* per pair; NaN where the open finger overlaps the object (an invalid pose).
    displaced : (S, P, n_joints) float
        The minimum-energy configuration alpha (NaN at invalid poses).

    Examples
    --------
    Both fingers of the T42-like hand at the pose of :func:`cagekit.energy.reference.solve_hand`'s
    example (the reference solver gives 0.4588):

    >>> import numpy as np
    >>> from cagekit import circle, load_hand
    >>> hand = load_hand("builtin:t42f")
    >>> U = [finger_energy(f, circle(0.15), [(0.0, 0.45, 0.0)], [(2.0, 1.5)])[0][0, 0] for f in hand.fingers]
    >>> round(float(np.sum(U)), 4)
    0.4588
    """
    if finger.coupling is not None:  # tendon-driven (under-actuated) finger: its own engine
        from cagekit.underactuated.energy import finger_energy as coupled_finger_energy

        return coupled_finger_energy(finger, shape, poses, setpoints, sizes=sizes)
    poses = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, 3))
    theta = np.ascontiguousarray(np.asarray(setpoints, dtype=float).reshape(-1, finger.n_joints))
    sizes = default_sizes(finger) if sizes is None else tuple(int(s) for s in sizes)
    return solve_batch(planar_chain(finger), shape.kernel_arrays, finger.lo, finger.hi, finger.weights, poses,
                       theta, sizes, cspace.chain_levers(finger), iters)
