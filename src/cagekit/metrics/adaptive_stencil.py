"""The engine on one pose's finite-difference stencil, and a brute-force uniform reference at that pose.

At a grid pose q the generalised force of a set point is the field's own finite difference: the engine gives
U*(theta, q') at q and at the neighbours q' the field's gradient rule uses (x +- 1, y +- 1 and, for 3-D force
sets, beta +- 1 on the periodic axis, where defined), and :func:`cagekit.energy.gradients.gradient` is applied to
exactly those energies on the block of grid poses around q.  The engine runs in its ``independent`` mode, in
which U*(theta, q) is a function of theta and q alone (:mod:`cagekit.energy.engine`, "The batch and the
answer"), so the forces of any set points at q are those a whole field of them would have there.
"""

from __future__ import annotations

import math

import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.metrics.adaptive_hull import hull_index, nearest_facets
from cagekit.metrics.ball import minkowski_ball_radius

__all__ = ["stencil", "PoseStencil", "uniform_radii"]


def stencil(grid, defined: np.ndarray, shape, pose: tuple[int, int, int], d: int):
    """The poses whose energies the gradient at ``pose`` uses, and the block that holds them.

    Returns
    -------
    cells : (m, 3) int
        Grid indices, the pose itself first, then its defined neighbours along x, y (and beta when d = 3).
    block : tuple of 3 slices
        The x and y ranges around the pose and the whole beta axis (periodic differences need it).
    """
    ix, iy, ib = pose
    nx, ny, nb = grid.shape
    cells = [pose]
    for ax, n in ((0, nx), (1, ny), (2, nb)):
        if ax == 2 and d < 3:
            break
        if n < 2:
            continue
        periodic = ax == 2 and math.isfinite(shape.period)
        for s in (-1, 1):
            c = list(pose)
            c[ax] += s
            if periodic:
                c[ax] %= n
            elif not 0 <= c[ax] < n:
                continue
            if defined[tuple(c)] and tuple(c) not in cells:
                cells.append(tuple(c))
    block = (slice(max(ix - 1, 0), ix + 2), slice(max(iy - 1, 0), iy + 2), slice(0, nb))
    return np.array(cells, dtype=np.int64), block


class PoseStencil:
    """The engine at one pose's finite-difference stencil: forces and displaced joint points of any set points.

    Parameters
    ----------
    field : EnergyField
        Gives the hand, the object, the grid and its :attr:`~EnergyField.defined` mask (which does not depend
        on the set points: the object clear of the palm and of every open finger).
    pose : (int, int, int)
        Grid index of the pose.
    d : int
        Force dimension (2 or 3, :func:`cagekit.metrics.radii.gradient_dims`).
    sizes : per-finger engine joint-grid sizes, or None (the engine's default).
    """

    def __init__(self, field, pose, d: int, sizes=None):
        from cagekit.energy.grids import PoseGrid

        grid = field.grid
        self.hand, self.shape, self.d, self.sizes = field.hand, field.shape, d, sizes
        self.cells, block = stencil(grid, field.defined, field.shape, pose, d)
        self.poses = np.ascontiguousarray(grid.poses[tuple(self.cells.T)])
        bx, by, bb = block
        self.grid = PoseGrid(grid.x[bx], grid.y[by], grid.beta[bb])
        self.defined = field.defined[bx, by, bb]
        self.at = (self.cells[:, 0] - bx.start, self.cells[:, 1] - by.start, self.cells[:, 2])
        self.centre = tuple(int(c[0]) for c in self.at)
        self.evaluated = 0

    def flat_axes(self) -> bool:
        """Whether some force component is undefined at the pose (no defined neighbour on its axis): the
        field's rule makes it 0 for every input, so the force set is flat and both radii are 0 for any inputs."""
        diff = self.cells[1:] - self.cells[0]
        return any(not np.any(diff[:, ax] != 0) for ax in range(self.d))

    def evaluate(self, k: int, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forces (S, d) and displaced joint points (S, n + 1, 2) of finger k's set points ``theta`` (S, n)."""
        from cagekit.energy.fast import finger_energy
        from cagekit.energy.gradients import gradient
        from cagekit.kinematics.fk import finger_points

        f = self.hand.fingers[k]
        E, D = finger_energy(f, self.shape, self.poses, np.ascontiguousarray(theta, dtype=float),
                             sizes=None if self.sizes is None else self.sizes[k], independent=True)
        self.evaluated += E.size
        block = np.full((len(theta),) + self.defined.shape, np.nan)
        block[(slice(None),) + self.at] = E
        g = gradient(block, self.grid, self.shape, self.defined)[(slice(None),) + self.centre][:, :self.d]
        g = np.ascontiguousarray(np.nan_to_num(g, nan=0.0, posinf=0.0, neginf=0.0))
        return g, finger_points(f, D[:, 0, :])


def uniform_radii(field, pose, per_joint: int, *, d: int, sizes=None, containment: bool = False,
                  chunk_pairs: int = 1_000_000, cage: bool = True, union: "PoseRefiner | None" = None):
    """Brute-force r and r_cage at one pose from ``per_joint`` uniform set points per actuator (a reference).

    The forces are the engine's on the pose's stencil (:class:`PoseStencil`), the caging set every pair of
    the fingers' set points, evaluated ``chunk_pairs`` at a time and reduced to its hull vertices after each
    chunk, so memory stays bounded however fine the grid.  ``union``: a refined pose whose inputs are added
    (its fingers' set points to the plain sets, its kept caging points to the caging set), which gives the
    radii of the union of both input sets, a lower bound of the continuous radius at least as large as
    either.  Returns (r, r_cage, set points per finger); r_cage is NaN with ``cage=False``.
    """
    from cagekit.energy.grids import finger_setpoint_grid
    from cagekit.metrics.strength import cage_strength_kernel

    st = PoseStencil(field, pose, d, sizes)
    hand = field.hand
    if st.flat_axes():
        return 0.0, 0.0, len(finger_setpoint_grid(hand.fingers[0], per_joint))
    G, P = zip(*(st.evaluate(k, finger_setpoint_grid(f, per_joint)) for k, f in enumerate(hand.fingers)))
    SA, SB = len(G[0]), len(G[1])
    plain = list(G) if union is None else [np.vstack([g, s.forces]) for g, s in zip(G, union.sets)]
    r = minkowski_ball_radius(plain)
    if union is not None:
        r = max(r, union.r[-1])
    if r <= 0.0 or not cage:
        return r, (0.0 if r <= 0.0 else float("nan")), SA
    step = max(1, chunk_pairs // SB)
    keep = np.zeros((0, d)) if union is None or union.cage_pts is None else union.cage_pts
    q = np.ascontiguousarray(field.grid.poses[tuple(pose)][None, :])
    for a0 in range(0, SA, step):
        ia = np.arange(a0, min(SA, a0 + step))
        pairs = np.stack(np.meshgrid(ia, np.arange(SB), indexing="ij"), axis=-1).reshape(-1, 2).astype(np.int64)
        s = np.empty((len(pairs), 1))
        cage_strength_kernel(P[0][:, None], P[1][:, None], pairs, q, float(field.shape.min_width), bool(containment),
                             TOL_CONTACT, s)
        pts = s[:, 0:1] * (G[0][pairs[:, 0]] + G[1][pairs[:, 1]])
        pts = np.vstack([keep, pts[(s[:, 0] > 0.0) & np.any(pts != 0.0, axis=1)]])
        keep = pts[hull_index(pts)] if len(pts) > d + 1 else pts
    rc = nearest_facets(keep, 1)[0] if len(keep) else 0.0
    if union is not None:
        rc = max(rc, union.rc[-1])
    return r, rc, SA
