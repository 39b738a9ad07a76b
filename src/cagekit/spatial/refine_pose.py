"""The spatial refinement at one pose (:mod:`cagekit.spatial.refine`): each finger's inputs on a lattice, their 6-D
forces on the pose's stencil, the step check of the inputs that decide the radius, and a reference re-check.
"""

from __future__ import annotations

import numpy as np

from cagekit.metrics.adaptive_lattice import LMAX, FingerSet

__all__ = ["PoseRefiner6", "resolved", "verify_radius", "FACETS", "STEP_REL", "EXPLORE_LEVEL"]

#: Nearest facets of the inner hull whose supporters are refined per round.
FACETS = 8
#: The step check: components at h/2 within this fraction of those at h (:mod:`cagekit.spatial.refine`, "Energy jumps").
STEP_REL = 0.25
#: Lattice level of the exploration points (spacing h0 / 2**EXPLORE_LEVEL).
EXPLORE_LEVEL = 6


class PoseRefiner6:
    """Per-pose state of the spatial refinement: each finger's inputs (a lattice) and their 6-D forces, the radii by
    round.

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
        self.sets = [FingerSet(f.input_lo, f.input_hi, pj, field.finger_inputs[k], grads[k][:, p],
                               np.zeros((len(field.finger_inputs[k]), 1, 1)))  # no joint points: no caging radius
                     for k, f in enumerate(self.hand.fingers)]
        self.r = [float(r0)]
        self.evaluated = 0
        self.checked = 0  # inputs step-checked (step_check)
        self.jumps = 0  # of those, found not resolved by the stencil (force set to 0)
        self.incomplete = False
        self._half = None
        self._sobol: dict = {}

    def forces(self, k: int, theta: np.ndarray, solver: str = "engine") -> np.ndarray:
        """Forces (S, 6) of finger k's inputs ``theta`` (S, n_k) at the pose: ``"engine"`` (independent mode) or
        ``"reference"`` (:func:`cagekit.spatial.reference.solve_finger`, DH fingers)."""
        from cagekit.energy.gradients import gradient6
        from cagekit.spatial.engine import finger_energy

        f = self.hand.fingers[k]
        theta = np.ascontiguousarray(theta, dtype=float)
        if solver == "reference":
            from cagekit.spatial.reference import solve_finger

            E = np.full((len(theta), len(self.poses)), np.nan)
            for i, th in enumerate(theta):
                for j, q in enumerate(self.poses):
                    if self.defined[0, j]:
                        s = solve_finger(f, self.solid, q, th)
                        E[i, j] = s.energy if s.valid else np.nan
        elif solver == "engine":
            sizes = self.opts.get("sizes")
            E, _ = finger_energy(f, self.solid, self.poses, theta, sizes=None if sizes is None else sizes[k],
                                 independent=True)
        else:
            raise ValueError(f"unknown solver {solver!r}: engine or reference")
        self.evaluated += E.size
        return gradient6(E[:, None, :], self.defined, self.field.h)[:, 0, :]

    def radius(self, normals: bool = False):
        from cagekit.spatial.minkowski import minkowski_radius

        return minkowski_radius([s.forces for s in self.sets], batch=int(self.opts["facets"]),
                                return_normals=normals)

    def _explore(self, k: int) -> dict:
        m = int(self.opts.get("explore", 0))
        if m <= 0:
            return {}
        from scipy.stats import qmc

        S = self.sets[k]
        if k not in self._sobol:
            self._sobol[k] = qmc.Sobol(S.n, scramble=True, seed=self.p * 64 + k)
        u = self._sobol[k].random(m)
        unit = np.int64(1) << (LMAX - EXPLORE_LEVEL)
        ms = np.round(u * (S.top // unit)).astype(np.int64) * unit
        return {tuple(r): 1 for r in ms.tolist() if tuple(r) not in S.key}

    def refine(self) -> float:
        """One round (:mod:`cagekit.spatial.refine`); returns the new radius (of checked deciding inputs when ``check``)."""
        _, normals = self.radius(normals=True)
        m = int(self.opts["top"])
        for k, S in enumerate(self.sets):
            new = self._explore(k)
            if len(normals) and normals.shape[1] == 6:
                for i in _top(S.forces, normals, m).tolist():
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
                g = self.forces(k, S.value(ms))
                S.add(ms, np.array(list(new.values())), g, np.zeros((len(ms), 1, 1)))
        if self.opts.get("check", True):
            self.check_deciding()
            r = float(self.radius())
        else:
            r = max(self.r[-1], float(self.radius()))
        self.r.append(r)
        return r

    # --- the step check --------------------------------------------------------------------------
    def step_check(self, k: int, idx: np.ndarray) -> np.ndarray:
        """Whether finger k's inputs ``idx`` have a force the stencil resolves (:mod:`cagekit.spatial.refine`, "Energy jumps"):
        their central differences at h/2 agree with those at h within :data:`STEP_REL` per component (plus
        1e-9 of the largest); the others' forces are set to 0 (no force at the pose).  Marks them checked."""
        from cagekit.energy.gradients import gradient6
        from cagekit.spatial.engine import finger_energy
        from cagekit.spatial.field import stencil_poses

        S = self.sets[k]
        if self._half is None:
            self._half = stencil_poses(self.field.workspace.flat[self.p:self.p + 1], 0.5 * self.field.h,
                                       self.solid.radius)[0]
        sizes = self.opts.get("sizes")
        E, _ = finger_energy(self.hand.fingers[k], self.solid, self._half, np.ascontiguousarray(S.theta[idx]),
                             sizes=None if sizes is None else sizes[k], independent=True)
        self.evaluated += E.size
        c2 = gradient6(E[:, None, :], self.defined, 0.5 * self.field.h)[:, 0, :]
        ok = resolved(S.forces[idx], c2)
        bad = idx[~ok]
        S.forces[bad] = 0.0
        S.exact[idx] = True
        self.jumps += len(bad)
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


def _top(F: np.ndarray, normals: np.ndarray, m: int) -> np.ndarray:
    """Indices of the ``m`` rows of ``F`` (N, d) of largest support for each normal (k, d), merged."""
    h = F @ normals.T
    m = min(m, len(F))
    return np.unique(np.argpartition(-h, m - 1, axis=0)[:m].ravel())


def verify_radius(pr: PoseRefiner6, facets: int = FACETS, band: float = 0.01) -> float:
    """The pose's radius with the inputs that decide it re-evaluated by the reference solver (DH fingers): the
    supporters within ``band`` x r of the largest support along the normals of the ``facets`` nearest facets,
    repeated until every such input is verified.  Returns the verified radius (the refiner's sets are changed).
    A check, not part of :func:`refined_object` (about 1 s per input)."""
    from cagekit.metrics.adaptive_verify import within

    exact = [np.zeros(len(s), dtype=bool) for s in pr.sets]
    for _ in range(32):
        r, normals = pr.radius(normals=True)
        if r <= 0.0 or len(normals) == 0:
            return float(r)
        todo = False
        for k, S in enumerate(pr.sets):
            need = np.flatnonzero(within(S.forces, normals, band * r) & ~exact[k])
            if len(need):
                todo = True
                S.forces[need] = pr.forces(k, S.theta[need], "reference")
                exact[k][need] = True
        if not todo:
            return float(r)
    return float(pr.radius())
