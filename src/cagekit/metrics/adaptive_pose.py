"""The adaptive refinement at one pose (:mod:`cagekit.metrics.adaptive`): per-pose set-point lists, the engine on
the pose's finite-difference stencil, the two radii and the inputs that decide them.

At a grid pose q the generalised force of a set point is the field's own finite difference: the engine
gives U*(theta, q') at q and at the neighbours q' the field's gradient rule uses (x +- 1, y +- 1 and, for
3-D force sets, beta +- 1 on the periodic axis, where defined), and
:func:`cagekit.energy.gradients.gradient` is applied to exactly those energies on the block of grid poses
around q.  The engine runs in its ``independent`` mode, in which U*(theta, q) is a function of theta and
q alone (:mod:`cagekit.energy.engine`, "The batch and the answer"), so a set point's force is the same
whatever other set points a pose holds, and the forces of the uniform set points equal the whole field's.

* Plain radius r: the fingers' sets (every set point of each, a :class:`FingerSet`) are summed in the
  Minkowski sense (:func:`cagekit.metrics.ball.minkowski_ball_radius`, as :func:`field_scores` does); the
  facets nearest the origin are found on the sums of the fingers' hull vertices only, and each facet
  vertex names one set point per finger.
* Caging radius r_cage: a list of finger set-point *pairs*.  It starts as every pair of the uniform set
  points (the field's inputs) and grows by the pairs of the neighbourhoods of the pairs on the nearest
  facets: never the product of the fingers' whole lists.  Of the pairs evaluated only the hull vertices of
  the cage-scaled set are kept (a point inside the hull can never become a vertex as the set grows).

Both sets only grow, so both radii are non-decreasing from round to round.
"""

from __future__ import annotations

import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.metrics.adaptive_hull import hull_index, nearest_facets
from cagekit.metrics.adaptive_lattice import FingerSet
from cagekit.metrics.ball import minkowski_ball_radius

__all__ = ["PoseStencil", "PoseRefiner", "stencil"]

_PAIR = np.int64(1) << 32  # pair key a * _PAIR + b


def stencil(grid, defined: np.ndarray, shape, pose: tuple[int, int, int], d: int):
    """The poses whose energies the gradient at ``pose`` uses, and the block that holds them.

    Returns
    -------
    cells : (m, 3) int
        Grid indices, the pose itself first, then its defined neighbours along x, y (and beta when d = 3).
    block : tuple of 3 slices
        The x and y ranges around the pose and the whole beta axis (periodic differences need it).
    """
    import math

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


class PoseRefiner:
    """Per-pose state of the refinement: the fingers' set points, the caging pairs, the radii by round.

    Parameters
    ----------
    field : EnergyField
        The uniform field (``independent=True``, ``displaced=True``) the refinement starts from.
    pose : (int, int, int)
        A valid grid pose of ``field``.
    forces0, points0 : list of arrays
        Per finger, the uniform set points' forces (S_k, d) and displaced joint points (S_k, n_k + 1, 2) at
        the pose, as :func:`field_scores` uses them.
    r0, rc0 : float
        r and r_cage of :func:`field_scores` at the pose (round 0).
    opts : dict
        ``per_joint``, ``sizes`` (per finger, or None), ``containment``, ``facets`` (nearest facets refined
        per round), ``band`` (relative), ``max_level``.
    """

    def __init__(self, field, pose, forces0, points0, r0: float, rc0: float, opts: dict):
        self.field = field
        self.shape = field.shape
        self.pose = tuple(int(i) for i in pose)
        self.d = forces0[0].shape[1]
        self.opts = opts
        self.stencil = PoseStencil(field, self.pose, self.d, opts.get("sizes"))
        self.sets = [FingerSet(f.input_lo, f.input_hi, opts["per_joint"], sp, g, p)
                     for f, sp, g, p in zip(field.hand.fingers, field.finger_setpoints, forces0, points0)]
        self.r = [float(r0)]
        self.rc = [float(rc0)]
        self.cage_pairs = None  # (n, 2) hull-vertex pairs of the caging set, created when first needed
        self.cage_pts = None
        self.pairs_evaluated = 0

    @property
    def evaluated(self) -> int:
        """Engine evaluations so far (set point x stencil pose)."""
        return self.stencil.evaluated

    def _evaluate(self, k: int, theta: np.ndarray):
        return self.stencil.evaluate(k, theta)

    def _refine_finger(self, k: int, active) -> None:
        """Add the neighbours of finger k's ``active`` set points at one level finer than each was refined."""
        S = self.sets[k]
        new: dict[tuple, int] = {}
        for i in sorted(set(int(a) for a in active)):
            L = int(S.level[i]) + 1
            if L > self.opts["max_level"]:
                continue
            S.level[i] = L
            child = L - 1 if self.opts.get("travel", False) else L
            for r in S.neighbours(i, L).tolist():
                t = tuple(r)
                if t not in S.key:
                    new[t] = max(new.get(t, 0), child)
        if not new:
            return
        ms = np.array(list(new), dtype=np.int64).reshape(-1, S.n)
        g, p = self._evaluate(k, S.value(ms))
        S.add(ms, np.array(list(new.values())), g, p)

    # --- plain radius --------------------------------------------------------------------------
    def plain_active(self) -> list[np.ndarray]:
        """Per finger, the set points on the facets of the Minkowski sum nearest the origin."""
        A, B = self.sets
        va, vb = hull_index(A.forces), hull_index(B.forces)
        sums = (A.forces[va][:, None, :] + B.forces[vb][None, :, :]).reshape(-1, self.d)
        _, act, _, normals = nearest_facets(sums, self.opts["facets"], self.opts["band"] * max(self.r[-1], 0.0))
        out = [va[act // len(vb)], vb[act % len(vb)]]
        m = int(self.opts.get("top", 0))
        if m > 0 and len(normals):
            out = [np.concatenate([o, _top(s.forces, normals, m)]) for o, s in zip(out, self.sets)]
        return out

    def plain_radius(self) -> float:
        return minkowski_ball_radius([s.forces for s in self.sets])

    # --- caging radius -------------------------------------------------------------------------
    def _strengths(self, pairs: np.ndarray) -> np.ndarray:
        from cagekit.metrics.strength import cage_strength_kernel

        A, B = self.sets
        out = np.empty((len(pairs), 1))
        pose = np.ascontiguousarray(self.field.grid.poses[self.pose][None, :])
        cage_strength_kernel(A.points[:, None], B.points[:, None], np.ascontiguousarray(pairs, dtype=np.int64), pose,
                             float(self.shape.min_width), bool(self.opts["containment"]), TOL_CONTACT, out)
        self.pairs_evaluated += len(pairs)
        return out[:, 0]

    def _cage_add(self, pairs: np.ndarray) -> None:
        """Evaluate new pairs and keep the hull vertices of the caging set (the origin stands for zero strength).

        Pairs already kept are not evaluated again; a pair evaluated before and dropped (inside the hull) may
        be, and is dropped again (no list of every pair ever evaluated is held).
        """
        pairs = np.unique(pairs, axis=0)
        if self.cage_pairs is not None and len(self.cage_pairs):
            keys = pairs[:, 0] * _PAIR + pairs[:, 1]
            kept = self.cage_pairs[:, 0] * _PAIR + self.cage_pairs[:, 1]
            pairs = pairs[~np.isin(keys, kept)]
        A, B = self.sets
        if len(pairs):
            s = self._strengths(pairs)
            pts = s[:, None] * (A.forces[pairs[:, 0]] + B.forces[pairs[:, 1]])
            live = (s > 0.0) & np.any(pts != 0.0, axis=1)
            pairs, pts = pairs[live], pts[live]
        else:
            pts = np.zeros((0, self.d))
        if self.cage_pairs is not None:
            pairs = np.vstack([self.cage_pairs, pairs])
            pts = np.vstack([self.cage_pts, pts])
        keep = hull_index(pts) if len(pts) > self.d + 1 else np.arange(len(pts))
        self.cage_pairs, self.cage_pts = pairs[keep], np.ascontiguousarray(pts[keep])

    def _cage_start(self) -> None:
        """The caging set of the uniform inputs: every pair of the fingers' uniform set points (the field's)."""
        sa, sb = (len(sp) for sp in self.field.finger_setpoints)
        ia, ib = np.meshgrid(np.arange(sa), np.arange(sb), indexing="ij")
        self.cage_pairs = np.zeros((0, 2), dtype=np.int64)
        self.cage_pts = np.zeros((0, self.d))
        self._cage_add(np.stack([ia.ravel(), ib.ravel()], axis=1).astype(np.int64))

    def cage_active(self) -> np.ndarray:
        """The pairs (k, 2) on the caging hull's facets nearest the origin."""
        if self.cage_pairs is None:
            self._cage_start()
        if len(self.cage_pts) == 0:
            return np.zeros((0, 2), dtype=np.int64)
        _, act, _, normals = nearest_facets(self.cage_pts, self.opts["facets"],
                                            self.opts["band"] * max(self.rc[-1], 0.0))
        m = int(self.opts.get("top", 0))
        if m > 0 and len(normals):
            act = np.union1d(act, _top(self.cage_pts, normals, m))
        return self.cage_pairs[act]

    def cage_radius(self) -> float:
        if self.cage_pairs is None:
            self._cage_start()
        if len(self.cage_pts) == 0:
            return 0.0
        return nearest_facets(self.cage_pts, 1)[0]

    # --- one round -----------------------------------------------------------------------------
    def refine(self, plain: bool = True, cage: bool = True) -> tuple[float, float]:
        """One round: refine around the deciding inputs of r (``plain``) and r_cage (``cage``), recompute both.

        The caging radius is refined only where r > 0 (r_cage <= r, since every cage strength is at most 1).
        Returns the new (r, r_cage), each at least its previous value.
        """
        act = [np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)]
        if plain:
            act = self.plain_active()
        cage = cage and self.r[-1] > 0.0
        pairs = self.cage_active() if cage else np.zeros((0, 2), dtype=np.int64)
        for k in range(2):
            self._refine_finger(k, np.concatenate([act[k], pairs[:, k]]))
        r = max(self.r[-1], self.plain_radius())
        if cage:
            A, B = self.sets
            new = []
            zA = np.flatnonzero(~np.any(A.forces != 0.0, axis=1)) if self.opts.get("rows", False) else None
            zB = np.flatnonzero(~np.any(B.forces != 0.0, axis=1)) if self.opts.get("rows", False) else None
            for a, b in pairs.tolist():
                na = _existing(A, A.neighbours(a, int(A.level[a])))
                nb = _existing(B, B.neighbours(b, int(B.level[b])))
                ia, ib = np.meshgrid(na, nb, indexing="ij")
                new.append(np.stack([ia.ravel(), ib.ravel()], axis=1))
                # a zero-force set point's pairs differ only in their strength, which depends on where that
                # finger is, anywhere in its free set: pair the other finger's set point with all of them
                if zB is not None and not np.any(B.forces[b] != 0.0):
                    new.append(np.stack([np.full(len(zB), a), zB], axis=1))
                if zA is not None and not np.any(A.forces[a] != 0.0):
                    new.append(np.stack([zA, np.full(len(zA), b)], axis=1))
            if new:
                self._cage_add(np.unique(np.vstack(new), axis=0))
        if r > 0.0 and self.cage_pairs is None:
            self._cage_start()
        rc = max(self.rc[-1], self.cage_radius()) if r > 0.0 else 0.0
        self.r.append(r)
        self.rc.append(rc)
        return r, rc

    def setpoint_counts(self) -> list[int]:
        """Set points per finger at the pose."""
        return [len(s) for s in self.sets]


def _top(F: np.ndarray, normals: np.ndarray, m: int) -> np.ndarray:
    """Indices of the ``m`` non-zero rows of ``F`` (N, d) of largest support n . F for each normal (k, d), merged
    (zero rows tie at support 0 and say nothing about where to refine)."""
    live = np.flatnonzero(np.any(F != 0.0, axis=1))
    if len(live) == 0:
        return live
    h = F[live] @ normals.T  # (N', k)
    m = min(m, len(live))
    top = np.argpartition(-h, m - 1, axis=0)[:m]
    return live[np.unique(top.ravel())]


def _existing(S: FingerSet, ms: np.ndarray) -> np.ndarray:
    return np.array([S.key[t] for t in map(tuple, ms.tolist()) if t in S.key], dtype=np.int64)


def uniform_radii(field, pose, per_joint: int, *, d: int, sizes=None, containment: bool = False,
                  chunk_pairs: int = 1_000_000, cage: bool = True) -> tuple[float, float, int]:
    """Brute-force r and r_cage at one pose from ``per_joint`` uniform set points per actuator (a reference).

    The forces are the engine's on the pose's stencil (:class:`PoseStencil`), the caging set every pair of
    the fingers' set points, evaluated ``chunk_pairs`` at a time and reduced to its hull vertices after each
    chunk, so memory stays bounded however fine the grid.  Returns (r, r_cage, set points per finger);
    r_cage is NaN with ``cage=False`` (the plain radius alone).
    """
    from cagekit.energy.grids import finger_setpoint_grid
    from cagekit.metrics.strength import cage_strength_kernel

    st = PoseStencil(field, pose, d, sizes)
    hand = field.hand
    if st.flat_axes():
        return 0.0, 0.0, len(finger_setpoint_grid(hand.fingers[0], per_joint))
    G, P = zip(*(st.evaluate(k, finger_setpoint_grid(f, per_joint)) for k, f in enumerate(hand.fingers)))
    r = minkowski_ball_radius(list(G))
    if r <= 0.0 or not cage:
        return r, (0.0 if r <= 0.0 else float("nan")), len(G[0])
    SA, SB = len(G[0]), len(G[1])
    step = max(1, chunk_pairs // SB)
    keep = np.zeros((0, d))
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
    return r, rc, SA
