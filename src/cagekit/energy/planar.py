"""The planar finger model of the engines: :class:`PlanarChain` bound to :mod:`cagekit.energy.engine`.

* the model is :class:`PlanarChain` (types, lengths, angles, right-finger base, mirror sign), the
  scene is ``(discs, verts, starts)`` of :attr:`Shape.kernel_arrays`, a pose is (x, y, beta);
* collision tests are those of :mod:`cagekit.energy.cspace` (zero-thickness segment links, exact
  shape kernels; the hot single-configuration test reads the shape's bounding radius from the pose
  context, ``(px, py, cos beta, sin beta, rho)``, instead of recomputing it);
* a pose is out of reach when the object's bounding disc lies beyond the finger's reach from its base.

The fully actuated front is :func:`cagekit.energy.fast.finger_energy`, the tendon-coupled one
:func:`cagekit.energy.tendon.finger_energy`; both use these hooks.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.energy import cspace
from cagekit.energy.closing import axis_extent
from cagekit.energy.hooks import model_record, register_model
from cagekit.kinematics.fk import chain_step
from cagekit.kinematics.model import Finger

__all__ = ["PlanarChain", "planar_chain", "default_sizes"]

#: Default grid resolution per joint, by the number of joints of the finger.
_SIZES = {1: (513,), 2: (97, 49), 3: (49, 25, 25)}

#: The planar finger as the engine sees it: ``Finger.kernel_arrays()`` as named fields.
PlanarChain = model_record("PlanarChain", "types lengths angles base_r sign",
                           "A planar finger as the compiled engine sees it (:meth:`Finger.kernel_arrays`).", """\
lengths : (n,) float
    Link lengths (normalised).
angles : (n,) float
    Fixed direction phi of each prismatic joint relative to the previous link (rad; 0 for revolute).
base_r : (2,) float
    The finger base as a right finger, (sign * base_x, base_y), hand frame.
sign : float
    +1.0 for a right finger, -1.0 for a left one (mirrored about the y axis).
""")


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
    return cspace.config_free_rho(alpha, model.types, model.lengths, model.angles, model.base_r, model.sign, scene[0],
                                  scene[1], scene[2], ctx[0], ctx[1], ctx[2], ctx[3], ctx[4])


@nb.njit(cache=True, inline="always")
def _level_buffers(total):
    """The six (total,) float work buffers of the level-by-level grid kernels of :mod:`cagekit.energy.cspace`
    (frame origin, angle: this level's and the next)."""
    return np.empty(total), np.empty(total), np.empty(total), np.empty(total), np.empty(total), np.empty(total)


@nb.njit(cache=True)
def _free_grid(G, sizes, model, scene, ctx, free):
    total = free.shape[0]
    b0, b1, b2, b3, b4, b5 = _level_buffers(total)
    ok = np.empty(total, dtype=np.bool_)
    cspace.free_grid(G, sizes, model.types, model.lengths, model.angles, model.base_r, model.sign,
                     scene[0], scene[1], scene[2], ctx[0], ctx[1], ctx[2], ctx[3], free, b0, b1, b2, b3, b4, b5, ok)


@nb.njit(cache=True)
def _gap_grid(G, sizes, model, scene, ctx, gap):
    total = gap.shape[0]
    b0, b1, b2, b3, b4, b5 = _level_buffers(total)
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
    x, y, psi, palm = base_r[0], base_r[1], 0.0, True
    g = np.inf
    for j in range(alpha.shape[0]):
        nx, ny, psi, palm = chain_step(j, alpha[j], x, y, psi, palm, types, lengths, angles)
        if j >= j0:
            ax, ay, bx, by = cspace.body_link(x, y, nx, ny, sign, px, py, c, s)
            g = min(g, cspace.segment_gap_lb(ax, ay, bx, by, rho, discs, verts, starts))
        x, y = nx, ny
    return g


@nb.njit(cache=True)
def _out_of_reach(model, scene, ctx, G, sizes):
    """The object's bounding disc (radius rho) lies beyond the finger's largest reach from its base."""
    reach = 0.0
    for j in range(sizes.shape[0]):
        reach += model.lengths[j] if model.types[j] == 0 else axis_extent(G, sizes, j)
    bx = model.sign * model.base_r[0]
    by = model.base_r[1]
    return math.sqrt((ctx[0] - bx) ** 2 + (ctx[1] - by) ** 2) > reach + ctx[4]


@nb.njit(cache=True)
def _link_gaps(alpha, model, scene, ctx, out):
    cspace.link_gaps(alpha, model.types, model.lengths, model.angles, model.base_r, model.sign, scene[0], scene[1],
                     scene[2], ctx[0], ctx[1], ctx[2], ctx[3], out)


register_model(PlanarChain, pose_context=_pose_context, config_free=_config_free, free_grid=_free_grid,
               out_of_reach=_out_of_reach, gap_grid=_gap_grid, gap_from=_gap_from, link_gaps=_link_gaps)


def planar_chain(finger: Finger) -> PlanarChain:
    """The engine model of a planar finger."""
    return PlanarChain(*finger.kernel_arrays())

