"""The spatial refinement at one pose (:mod:`cagekit.spatial.refine`): each finger's inputs on a lattice, their 6-D
forces on the pose's stencil, and the step check of the inputs that decide the radius.
"""

from __future__ import annotations

import itertools

import numpy as np

from cagekit.metrics.adaptive_lattice import FingerSet
from cagekit.metrics.supports import top_supporters

__all__ = ["PoseRefiner6", "Summand", "summands", "resolved", "FACETS", "STEP_REL", "EXPLORE_LEVEL"]

#: Nearest facets of the inner hull whose supporters are refined per round.
FACETS = 8
#: The step check: components at h/2 within this fraction of those at h (:mod:`cagekit.spatial.refine`, "Energy jumps").
STEP_REL = 0.25
#: Lattice level of the exploration points (spacing h0 / 2**EXPLORE_LEVEL).
EXPLORE_LEVEL = 6


class Summand:
    """One summand of the hand's Minkowski sum: one finger, or a group of fingers whose joints share one actuator
    (:attr:`~cagekit.spatial.model.SpatialHand.shared_inputs`), whose set is the union over the shared set point v
    of the sums of the fingers' sets at v.  Its inputs: (v, then each member's other actuators in order) for a
    group, the finger's own for one finger.

    Attributes
    ----------
    fingers : tuple of int
    maps : tuple of (n_k,) int
        For each member, the positions in the summand's input of that finger's actuators.
    lo, hi : (n,) float
    """

    def __init__(self, hand, members):
        fingers = [hand.fingers[k] for k, _ in members]
        if len(members) == 1:
            k, _ = members[0]
            f = fingers[0]
            self.fingers, self.maps = (k,), (np.arange(f.n_actuators),)
            self.lo, self.hi = np.asarray(f.input_lo, dtype=float), np.asarray(f.input_hi, dtype=float)
            return
        from cagekit.errors import UserError

        (k0, j0), f0 = members[0], fingers[0]
        rng = (f0.input_lo[j0], f0.input_hi[j0])
        lo, hi, maps = [rng[0]], [rng[1]], []
        for (k, j), f in zip(members, fingers):
            if f.coupling is not None or not np.allclose((f.input_lo[j], f.input_hi[j]), rng, atol=1e-12):
                raise UserError(f"{hand.name}: the shared input of fingers {[m[0] for m in members]} is refined only "
                                "between fully actuated fingers over one joint range", source="hand")
            m = np.empty(f.n_actuators, dtype=np.int64)
            for a in range(f.n_actuators):
                if a == j:
                    m[a] = 0
                else:
                    m[a] = len(lo)
                    lo.append(f.input_lo[a])
                    hi.append(f.input_hi[a])
            maps.append(m)
        self.fingers, self.maps = tuple(k for k, _ in members), tuple(maps)
        self.lo, self.hi = np.array(lo, dtype=float), np.array(hi, dtype=float)

    def split(self, theta: np.ndarray) -> list[np.ndarray]:
        """Each member's inputs (S, n_k) of summand inputs ``theta`` (S, n)."""
        return [np.ascontiguousarray(theta[:, m]) for m in self.maps]


def summands(hand) -> list[Summand]:
    """The summands of ``hand``'s Minkowski sum: each group of :attr:`shared_inputs`, then every other finger."""
    groups = [tuple(tuple(int(x) for x in m) for m in g) for g in getattr(hand, "shared_inputs", ())]
    used = {k for g in groups for k, _ in g}
    if len(used) != sum(len(g) for g in groups):
        from cagekit.errors import UserError

        raise UserError(f"{hand.name}: a finger in two shared inputs is not refined", source="hand")
    return [Summand(hand, g) for g in groups] + [Summand(hand, [(k, None)]) for k in range(len(hand.fingers))
                                                 if k not in used]


class PoseRefiner6:
    """Per-pose state of the spatial refinement: each summand's inputs (a lattice, :class:`Summand`: a finger, or the
    fingers sharing an actuator) and their 6-D forces, the radii by round.

    Parameters
    ----------
    field : SpatialField
        The round-0 field (``independent=True``).
    p : int
        Flat index of a valid workspace pose whose forces are all defined.
    opts : dict
        ``per_joint``, ``sizes`` (per finger, or None), ``facets``, ``top``, ``explore``, ``max_level``.
    """

    def __init__(self, field, p: int, r0: float, opts: dict):
        from cagekit.spatial.field import stencil_poses

        self.field, self.p, self.opts = field, int(p), opts
        self.hand, self.solid = field.hand, field.solid
        self.poses = stencil_poses(field.workspace.flat[p:p + 1], field.h, field.solid.radius)[0]
        self.defined = field.defined[p:p + 1]
        grads = field.finger_gradients
        pj = int(opts["per_joint"])
        self.summands = summands(self.hand)
        envelope = opts.get("forces", "envelope") == "envelope"
        if opts.get("forces", "envelope") not in ("envelope", "stencil"):
            raise ValueError(f"forces must be 'envelope' or 'stencil', got {opts.get('forces')!r}")
        self.exact_finger = [envelope and getattr(f, "coupling", None) is None for f in self.hand.fingers]
        self.evaluated = 0
        self.undefined = 0  # inputs in contact whose exact force is not defined (force 0; envelope_forces' ok)
        self.sets, self.parts = [], []  # per summand: its lattice, and each member's forces (S, 6)
        for sm in self.summands:
            idx = np.array(list(itertools.product(range(pj), repeat=len(sm.lo))),
                           dtype=np.int64).reshape(-1, len(sm.lo))
            theta0 = np.array(list(itertools.product(*[np.linspace(a, b, pj) for a, b in zip(sm.lo, sm.hi)])))
            # each member's uniform input of the field (its C-order product grid of pj per actuator), or its exact
            # forces
            parts = [self.forces(k, th) if self.exact_finger[k] else
                     grads[k][np.ravel_multi_index(tuple(idx[:, m].T), (pj,) * len(m)), p]
                     for k, m, th in zip(sm.fingers, sm.maps, sm.split(theta0))]
            self.parts.append(parts)
            self.sets.append(FingerSet(sm.lo, sm.hi, pj, theta0, np.sum(parts, axis=0),
                                       np.zeros((len(theta0), 1, 1))))  # no joint points: no caging radius
            self.sets[-1].exact[:] = self._exact(sm)
        self._hulls: list = [None] * len(self.sets)  # per summand: (rows covered, their hull vertices)
        self._memo = None  # (rows per summand, (radius, normals)) of the last radius
        self.r = [float(r0) if not any(self.exact_finger) else float(self.radius())]
        self.checked = 0  # inputs step-checked (step_check)
        self.jumps = 0  # of those, found not resolved by the stencil (force set to 0)
        self.incomplete = False
        self._half = None
        self._sobol: dict = {}

    def _exact(self, sm: Summand) -> bool:
        return all(self.exact_finger[f] for f in sm.fingers)

    def forces(self, k: int, theta: np.ndarray) -> np.ndarray:
        """Forces (S, 6) of finger k's inputs ``theta`` (S, n_k) at the pose: exact (:mod:`cagekit.spatial.envelope`;
        0 where undefined) or central differences on the stencil (the engine, independent mode)."""
        from cagekit.energy.gradients import gradient6
        from cagekit.spatial.engine import finger_energy

        sizes = self.opts.get("sizes")
        if self.exact_finger[k]:
            from cagekit.spatial.envelope import envelope_forces

            E, F, ok = envelope_forces(self.hand.fingers[k], self.solid, self.poses[0], theta,
                                       sizes=None if sizes is None else sizes[k])
            self.evaluated += len(theta)
            self.undefined += int(np.sum(~ok & np.isfinite(E) & (E > 0)))
            F[~ok] = 0.0
            return F
        E, _ = finger_energy(self.hand.fingers[k], self.solid, self.poses, np.ascontiguousarray(theta, dtype=float),
                             sizes=None if sizes is None else sizes[k], independent=True)
        self.evaluated += E.size
        return gradient6(E[:, None, :], self.defined, self.field.h)[:, 0, :]

    def radius(self, normals: bool = False):
        """The radius of the summands' current forces (and the nearest facets' normals).  Sets only grow between
        step checks, so each summand's hull is kept and updated with the new rows only (conv(A u B) = conv(vert A u
        B)), and a radius of unchanged sets is not recomputed: a round asks for it up to three times."""
        from cagekit.metrics.ball import hull_vertices
        from cagekit.spatial.minkowski import minkowski_radius

        key = tuple(len(S.forces) for S in self.sets)
        if self._memo is None or self._memo[0] != key:
            for k, S in enumerate(self.sets):
                n, hv = self._hulls[k] if self._hulls[k] is not None else (0, S.forces[:0])
                if n != len(S.forces):
                    self._hulls[k] = (len(S.forces), hull_vertices(np.vstack([hv, S.forces[n:]])))
            self._memo = (key, minkowski_radius([h for _, h in self._hulls], batch=int(self.opts["facets"]),
                                                return_normals=True, reduced=True))
        r, nv = self._memo[1]
        return (r, nv) if normals else r

    def _explore(self, k: int) -> dict:
        m = int(self.opts.get("explore", 0))
        if m <= 0:
            return {}
        from scipy.stats import qmc

        S = self.sets[k]
        if k not in self._sobol:
            self._sobol[k] = qmc.Sobol(S.n, scramble=True, seed=self.p * 64 + k)
        return S.explore(self._sobol[k], m, EXPLORE_LEVEL)

    def refine(self) -> float:
        """One round (:mod:`cagekit.spatial.refine`); returns the new radius (of checked deciding inputs when ``check``)."""
        _, normals = self.radius(normals=True)
        m = int(self.opts["top"])
        for k, S in enumerate(self.sets):
            new = self._explore(k)
            if len(normals) and normals.shape[1] == 6:
                for i in top_supporters(S.forces, normals, m).tolist():
                    L = int(S.level[i]) + 1
                    if L > self.opts["max_level"]:
                        continue
                    S.level[i] = L
                    for r in S.neighbours(i, L).tolist():
                        t = tuple(r)
                        if t not in S.key:
                            new[t] = max(new.get(t, 0), L - 1)
            if new:
                ms = np.array(list(new), dtype=np.int64).reshape(-1, S.n)
                sm = self.summands[k]
                parts = [self.forces(f, th) for f, th in zip(sm.fingers, sm.split(S.value(ms)))]
                self.parts[k] = [np.vstack([a, b]) for a, b in zip(self.parts[k], parts)]
                S.add(ms, np.array(list(new.values())), np.sum(parts, axis=0), np.zeros((len(ms), 1, 1)))
                S.exact[len(S.exact) - len(ms):] = self._exact(sm)
        if self.opts.get("check", True):
            self.check_deciding()
            r = float(self.radius())
        else:
            r = max(self.r[-1], float(self.radius()))
        self.r.append(r)
        return r

    # --- the step check --------------------------------------------------------------------------
    def step_check(self, k: int, idx: np.ndarray) -> np.ndarray:
        """Whether summand k's inputs ``idx`` have forces the stencil resolves (:mod:`cagekit.spatial.refine`, "Energy
        jumps"), per member finger: its central differences at h/2 agree with those at h within :data:`STEP_REL`
        per component (plus 1e-9 of the largest); a member's force that does not is set to 0 (no force at the
        pose), and the summand's force is the sum of the rest.  Marks the inputs checked; returns (len(idx),) bool,
        every member resolved."""
        from cagekit.energy.gradients import gradient6
        from cagekit.spatial.engine import finger_energy
        from cagekit.spatial.field import stencil_poses

        S, sm = self.sets[k], self.summands[k]
        if self._half is None:
            self._half = stencil_poses(self.field.workspace.flat[self.p:self.p + 1], 0.5 * self.field.h,
                                       self.solid.radius)[0]
        sizes = self.opts.get("sizes")
        ok = np.ones(len(idx), dtype=bool)
        for m, (f, th) in enumerate(zip(sm.fingers, sm.split(S.theta[idx]))):
            E, _ = finger_energy(self.hand.fingers[f], self.solid, self._half, th,
                                 sizes=None if sizes is None else sizes[f], independent=True)
            self.evaluated += E.size
            c2 = gradient6(E[:, None, :], self.defined, 0.5 * self.field.h)[:, 0, :]
            good = resolved(self.parts[k][m][idx], c2)
            self.parts[k][m][idx[~good]] = 0.0
            ok &= good
        S.forces[idx] = np.sum([part[idx] for part in self.parts[k]], axis=0)
        S.exact[idx] = True
        self._hulls[k], self._memo = None, None  # forces changed in place: the kept hull no longer holds
        self.jumps += int(np.sum(~ok))
        self.checked += len(idx)
        return ok

    def check_deciding(self, iterations: int = 32) -> None:
        """Step-check the inputs that decide the radius until only checked ones do: along the normals of the
        ``facets`` nearest facets, every unchecked input whose support is within ``band`` x r of the largest
        (:func:`cagekit.metrics.adaptive_verify.within`)."""
        from cagekit.metrics.adaptive_verify import within

        band = float(self.opts.get("band", 0.01))
        for _ in range(int(iterations)):
            r, normals = self.radius(normals=True)
            if len(normals) == 0 or normals.shape[1] != 6:
                return
            todo = False
            for k, S in enumerate(self.sets):
                need = np.flatnonzero(within(S.forces, normals, band * max(r, 0.0)) & ~S.exact
                                      & np.any(S.forces != 0.0, axis=1))
                if len(need):
                    todo = True
                    self.step_check(k, need)
            if not todo:
                return
        self.incomplete = True


def resolved(c1: np.ndarray, c2: np.ndarray, rel: float = None) -> np.ndarray:
    """(S,) bool: forces ``c1`` (S, 6), central differences at step h, are resolved by the stencil, given ``c2``, the
    same inputs' differences at h / 2: every component agrees within ``rel`` (default :data:`STEP_REL`) of the
    larger magnitude, plus 1e-9 of the largest component of ``c1`` (:mod:`cagekit.spatial.refine`, "Energy jumps"); NaN: not."""
    rel = STEP_REL if rel is None else rel
    c1, c2 = np.atleast_2d(c1), np.atleast_2d(c2)
    scale = max(float(np.nanmax(np.abs(c1), initial=0.0)), 1e-300)
    with np.errstate(invalid="ignore"):
        return np.all(np.abs(c2 - c1) <= rel * np.maximum(np.abs(c1), np.abs(c2)) + 1e-9 * scale, axis=1)
