"""The engine on one pose's finite-difference stencil.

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


__all__ = ["stencil", "PoseStencil", "REFERENCE_STARTS"]

#: SLSQP starts of the reference solver (:func:`cagekit.energy.reference.solve_finger`) when ``solver="reference"``.
#: Its default, 6, can miss the optimum at set points on a joint's limit (measured on a 3-prismatic-joint finger:
#: 0.024 U_max above the polish's answer, which 30 starts find too); checks that hold the refinement to the
#: reference solver raise it.
REFERENCE_STARTS = 6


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
        self.exact_evaluated = 0  # of those, polished or by the reference solver

    def flat_axes(self) -> bool:
        """Whether some force component is undefined at the pose (no defined neighbour on its axis): the
        field's rule makes it 0 for every input, so the force set is flat and both radii are 0 for any inputs."""
        diff = self.cells[1:] - self.cells[0]
        return any(not np.any(diff[:, ax] != 0) for ax in range(self.d))

    def evaluate(self, k: int, theta: np.ndarray, solver: str = "engine") -> tuple[np.ndarray, np.ndarray]:
        """Forces (S, d) and displaced joint points (S, n + 1, 2) of finger k's set points ``theta`` (S, n).

        ``solver``: ``"engine"`` (the fast engine, independent mode), ``"polish"`` (its answers polished by a
        local solve of the reference program, :func:`cagekit.energy.polish.polish_energy`; the reference
        solver for tendon-coupled fingers) or ``"reference"`` (:func:`cagekit.energy.reference.solve_finger`).
        """
        from cagekit.energy.fast import finger_energy
        from cagekit.energy.gradients import gradient
        from cagekit.kinematics.fk import finger_points

        f = self.hand.fingers[k]
        theta = np.ascontiguousarray(theta, dtype=float)
        if solver == "polish" and f.coupling is not None:
            solver = "reference"
        if solver == "reference":
            E, D = _reference(f, self.shape, self.poses, theta, REFERENCE_STARTS)
            self.exact_evaluated += E.size
        elif solver == "polish":
            from cagekit.energy.polish import polished_finger_energy

            E, D = polished_finger_energy(f, self.shape, self.poses, theta,
                                          sizes=None if self.sizes is None else self.sizes[k])
            self.exact_evaluated += E.size
        elif solver == "engine":
            E, D = finger_energy(f, self.shape, self.poses, theta,
                                 sizes=None if self.sizes is None else self.sizes[k], independent=True)
        else:
            raise ValueError(f"unknown solver {solver!r}: engine, polish or reference")
        self.evaluated += E.size
        block = np.full((len(theta),) + self.defined.shape, np.nan)
        block[(slice(None),) + self.at] = E
        g = gradient(block, self.grid, self.shape, self.defined)[(slice(None),) + self.centre][:, :self.d]
        g = np.ascontiguousarray(np.nan_to_num(g, nan=0.0, posinf=0.0, neginf=0.0))
        return g, finger_points(f, D[:, 0, :])


def _reference(finger, shape, poses, theta, starts: int):
    """The reference solver's energies (S, P) and configurations (S, P, n); NaN where the finger overlaps."""
    from cagekit.energy.reference import solve_finger

    E = np.full((len(theta), len(poses)), np.nan)
    D = np.full((len(theta), len(poses), finger.n_joints), np.nan)
    for i, th in enumerate(theta):
        for p, q in enumerate(poses):
            sol = solve_finger(finger, shape, q, th, starts=starts)
            if sol.valid:
                E[i, p], D[i, p] = sol.energy, sol.displaced
    return E, D
