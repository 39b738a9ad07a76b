"""The adaptive refinement at one pose (:mod:`cagekit.metrics.adaptive`): per-pose set-point lists, the two radii
and the inputs that decide them.

The forces of new set points are the field's own finite differences, from the engine on the pose's stencil
(:class:`~cagekit.metrics.adaptive_stencil.PoseStencil`).  Each round (:meth:`PoseRefiner.refine`):

* Plain radius r: the fingers' sets (every set point of each, a :class:`FingerSet`) are summed in the
  Minkowski sense (:func:`cagekit.metrics.ball.minkowski_ball_radius`, as :func:`field_scores` does); the
  facets nearest the origin are found on the sums of the fingers' hull vertices only, and each facet
  vertex names one set point per finger.  Those set points, and per facet normal the ``top`` set points of
  each finger of largest non-zero support, are refined: their lattice neighbours at half the spacing they
  were last refined at are added (a new point starts one level coarser, so that a moving optimum can travel
  at constant step), and ``explore`` points per finger spread over the whole range (a scrambled Sobol'
  sequence) are added as the search's global part.
* Caging radius r_cage: a list of finger set-point *pairs*.  It starts as every pair of the uniform set
  points (the field's inputs) and grows by: the product of the neighbourhoods of each pair on the nearest
  facets (and of the best new pairs along their normals); each such pair's set points paired with every set
  point of the other finger (a search along each finger: the strength depends on both configurations); and
  the pairs of the ``cross`` best set points of each finger along each normal.  Never the product of the
  fingers' whole lists.  Of the pairs evaluated only the hull vertices of the cage-scaled set are kept (a
  point inside the hull can never become a vertex as the set grows).

* Verification (``opts["verify"]``, :meth:`PoseRefiner.verify`): the inputs that decide either radius are
  re-evaluated with a continuous solver until only verified inputs decide it.

Both sets only grow, so without verification both radii are non-decreasing from round to round; a
verification lowers (or raises) the forces it corrects, and the radii with them.
"""

from __future__ import annotations

import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.metrics.adaptive_hull import hull_index, nearest_facets
from cagekit.metrics.adaptive_lattice import FingerSet
from cagekit.metrics.adaptive_stencil import PoseStencil
from cagekit.metrics.adaptive_verify import cage_deciding, minkowski_vertex_sums, plain_deciding
from cagekit.metrics.ball import minkowski_ball_radius
from cagekit.metrics.supports import top_supporters

__all__ = ["PoseRefiner"]

_PAIR = np.int64(1) << 32  # pair key a * _PAIR + b

#: Lattice level of the exploration points (spacing h0 / 2**EXPLORE_LEVEL).
EXPLORE_LEVEL = 6

#: Verification (``opts["verify"]``): nearest facets whose inputs are verified per iteration, iterations per round.
VERIFY_FACETS = 4
VERIFY_ITERATIONS = 24
#: ... and the band below each facet's support, relative to the radius, within which inputs are verified.
VERIFY_BAND = 0.01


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
        pj = opts["per_joint"]
        pj = [pj] * len(forces0) if np.isscalar(pj) else list(pj)
        self.sets = [FingerSet(f.input_lo, f.input_hi, k, sp, g, p)
                     for f, k, sp, g, p in zip(field.hand.fingers, pj, field.finger_setpoints, forces0, points0)]
        self.r = [float(r0)]
        self.rc = [float(rc0)]
        self.cage_pairs = None  # (n, 2) hull-vertex pairs of the caging set, created when first needed
        self.cage_pts = None
        self._cage_normals = None
        self._cage_next = None  # pairs to refine next round besides the hull's (the best new ones)
        self._sobol: dict = {}
        self.pairs_evaluated = 0
        self.verified = 0  # set points re-evaluated by the verify solver
        self.drop = 0.0  # the largest force change a verification made at the pose (the facet band)
        self.incomplete = False  # the last verification stopped at its cap with deciding inputs unverified

    @property
    def evaluated(self) -> int:
        """Engine evaluations so far (set point x stencil pose)."""
        return self.stencil.evaluated

    def _evaluate(self, k: int, theta: np.ndarray):
        return self.stencil.evaluate(k, theta)

    def _explore(self, k: int) -> dict:
        """``explore`` new set points of finger k spread over its whole range (a scrambled Sobol' sequence, seeded
        by the pose and the finger, snapped to the lattice at level :data:`EXPLORE_LEVEL`), each entered at
        level 1 so that, if it decides a radius, it is refined at a quarter of the start spacing: the global
        part of the search, which finds what no refinement around the current deciding inputs can reach."""
        m = int(self.opts.get("explore", 0))
        if m <= 0:
            return {}
        from scipy.stats import qmc

        S = self.sets[k]
        if k not in self._sobol:
            self._sobol[k] = qmc.Sobol(S.n, scramble=True, seed=_seed(self.pose, k))
        return S.explore(self._sobol[k], m, EXPLORE_LEVEL)

    def _refine_finger(self, k: int, active) -> None:
        """Add the neighbours of finger k's ``active`` set points at one level finer than each was refined, and
        the exploration points (:meth:`_explore`)."""
        S = self.sets[k]
        new: dict[tuple, int] = self._explore(k)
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
        va, vb, sums = minkowski_vertex_sums(A.forces, B.forces)
        _, act, _, normals = nearest_facets(sums, self.opts["facets"], self.opts["band"] * max(self.r[-1], 0.0))
        out = [va[act // len(vb)], vb[act % len(vb)]]
        m = int(self.opts.get("top", 0))
        if m > 0 and len(normals):
            out = [np.concatenate([o, top_supporters(s.forces, normals, m)]) for o, s in zip(out, self.sets)]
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
        pairs = _unique_pairs(pairs)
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
        m = int(self.opts.get("top", 0))
        if m > 0 and self._cage_normals is not None and len(self._cage_normals) and len(pts):
            # the best new pairs along the nearest facets' normals, hull vertices or not: refined next round
            self._cage_next = pairs[top_supporters(pts, self._cage_normals, m)]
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
            act = np.union1d(act, top_supporters(self.cage_pts, normals, m))
        self._cage_normals = normals
        out = self.cage_pairs[act]
        if self._cage_next is not None and len(self._cage_next):
            out = _unique_pairs(np.vstack([out, self._cage_next]))
        self._cage_next = None
        return out

    def _cross_pairs(self) -> np.ndarray:
        """Pairs of the fingers' best set points along each nearest caging facet's normal: for every such normal
        n, the ``cross`` set points of each finger of largest non-zero n . w, all combined (the pairs a local
        search from the current caging pairs would not reach)."""
        m = int(self.opts.get("cross", 0))
        normals = self._cage_normals
        if m <= 0 or normals is None or len(normals) == 0:
            return np.zeros((0, 2), dtype=np.int64)
        A, B = self.sets
        out = []
        for n in normals:
            ta, tb = top_supporters(A.forces, n[None], m), top_supporters(B.forces, n[None], m)
            ia, ib = np.meshgrid(ta, tb, indexing="ij")
            out.append(np.stack([ia.ravel(), ib.ravel()], axis=1))
        return np.vstack(out).astype(np.int64)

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
        Returns the new (r, r_cage): without verification each at least its previous value; with it the radii of
        the verified sets.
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
            rows = self.opts.get("rows", False)
            allA, allB = np.arange(len(A)), np.arange(len(B))
            for a, b in pairs.tolist():
                na = _existing(A, A.neighbours(a, int(A.level[a])))
                nb = _existing(B, B.neighbours(b, int(B.level[b])))
                ia, ib = np.meshgrid(na, nb, indexing="ij")
                new.append(np.stack([ia.ravel(), ib.ravel()], axis=1))
                if rows:
                    # the strength depends on both configurations: pair each set point of an active pair with
                    # every set point of the other finger (a search along each finger, not the product)
                    new.append(np.stack([np.full(len(allB), a), allB], axis=1))
                    new.append(np.stack([allA, np.full(len(allA), b)], axis=1))
            new.append(self._cross_pairs())
            self._cage_add(_unique_pairs(np.vstack(new)))
        if r > 0.0 and self.cage_pairs is None:
            self._cage_start()
        if self.opts.get("verify"):
            self.verify(cage=r > 0.0)
            r = self.plain_radius()
            rc = self.cage_radius() if r > 0.0 else 0.0
        else:
            rc = max(self.rc[-1], self.cage_radius()) if r > 0.0 else 0.0
        self.r.append(r)
        self.rc.append(rc)
        return r, rc

    # --- verification ------------------------------------------------------------------------
    def verify(self, cage: bool = True, iterations: int = VERIFY_ITERATIONS) -> int:
        """Re-evaluate the inputs that decide the radii with the ``verify`` solver until they are all verified.

        Each iteration takes the inputs that decide the plain radius and, with ``cage``, the caging radius
        (:mod:`cagekit.metrics.adaptive_verify`: the supporters of the ``verify_facets`` nearest facets and of
        those within 2 x :attr:`drop` of the nearest, ``drop`` the largest force change a verification has
        made at this pose, within ``verify_band`` x the radius).
        Each such set point not yet verified is re-evaluated with ``opts["verify"]`` (``"polish"`` or
        ``"reference"``, :meth:`PoseStencil.evaluate`) and marked exact; the caging set is then rebuilt
        (:meth:`_cage_rebuild`).  It stops when no input within the bands is unverified, or after
        ``iterations`` (then :attr:`incomplete` is set, and :attr:`residual`, 2 x :attr:`drop`, enters the pose's
        error estimate: unverified inputs may still hold a facet that far out).  A radius of 0 is not verified (its facets say nothing about which inputs decide it).
        Returns the set points re-evaluated.
        """
        solver = self.opts.get("verify")
        nf = int(self.opts.get("verify_facets", VERIFY_FACETS))
        rel = float(self.opts.get("verify_band", VERIFY_BAND))
        done = 0
        self.incomplete = False
        for it in range(int(iterations) + 1):
            need = plain_deciding([s.forces for s in self.sets], nf, self.drop, rel)
            if cage and self.cage_pts is not None:
                more = cage_deciding(self.cage_pairs, self.cage_pts, [len(s) for s in self.sets], nf, self.drop, rel)
                need = [a | b for a, b in zip(need, more)]
            need = [np.flatnonzero(n & ~S.exact) for n, S in zip(need, self.sets)]
            if not any(len(n) for n in need):
                break
            if it == iterations:  # inputs that decide a radius are left unverified: the estimate says so
                self.incomplete = True
                break
            for k, S in enumerate(self.sets):
                if len(need[k]):
                    g, p = self.stencil.evaluate(k, S.theta[need[k]], solver)
                    self.drop = max(self.drop, float(np.max(np.linalg.norm(S.forces[need[k]] - g, axis=1))))
                    S.replace(need[k], g, p)
                    done += len(need[k])
            if self.cage_pairs is not None:
                self._cage_rebuild(need)
        self.verified += done
        return done

    @property
    def residual(self) -> float:
        """2 x :attr:`drop` when the last verification stopped at its iteration cap (:attr:`incomplete`), else 0."""
        return 2.0 * self.drop if self.incomplete else 0.0

    def _cage_rebuild(self, changed) -> None:
        """The caging set again after forces changed: every uniform pair, the kept pairs and the rows of the
        changed set points (each paired with every set point of the other finger), all re-evaluated (a point
        dropped inside the hull may be a vertex once a vertex's force is lowered)."""
        A, B = self.sets
        sa, sb = (len(sp) for sp in self.field.finger_setpoints)
        ia, ib = np.meshgrid(np.arange(sa), np.arange(sb), indexing="ij")
        parts = [np.stack([ia.ravel(), ib.ravel()], axis=1), self.cage_pairs]
        parts += [np.stack([np.full(len(B), a), np.arange(len(B))], axis=1) for a in changed[0].tolist()]
        parts += [np.stack([np.arange(len(A)), np.full(len(A), b)], axis=1) for b in changed[1].tolist()]
        self.cage_pairs = np.zeros((0, 2), dtype=np.int64)
        self.cage_pts = np.zeros((0, self.d))
        self._cage_add(np.vstack(parts).astype(np.int64))

    def setpoint_counts(self) -> list[int]:
        """Set points per finger at the pose."""
        return [len(s) for s in self.sets]


def _unique_pairs(pairs: np.ndarray) -> np.ndarray:
    """The distinct rows of ``pairs`` (k, 2) int, sorted as ``np.unique(pairs, axis=0)`` sorts them (through
    one int64 key per pair: a 1-D sort, ~10x faster than the row sort; and a sort with a mask rather than
    ``np.unique``, whose hash-based path is 3-7x slower on these keys with NumPy 2.4: measured at 3e4-3e5 keys)."""
    keys = np.sort(pairs[:, 0].astype(np.int64) * _PAIR + pairs[:, 1])
    if len(keys) > 1:
        keys = keys[np.concatenate(([True], keys[1:] != keys[:-1]))]
    return np.stack([keys // _PAIR, keys % _PAIR], axis=1)


def _seed(pose, k: int) -> int:
    ix, iy, ib = (int(i) for i in pose)
    return ((ix * 100_003 + iy) * 1_009 + ib) * 4 + k


def _existing(S: FingerSet, ms: np.ndarray) -> np.ndarray:
    return np.array([S.key[t] for t in map(tuple, ms.tolist()) if t in S.key], dtype=np.int64)
