"""Settling experiments of spatial hands in MuJoCo against the 6-D energy model (``cagekit validate`` with a
spatial hand; the documentation (The model, Physics validation)).

Per trial (seeded; the same trials at every friction):

1. **Input**: set points uniform in the actuators' ranges (joints of one shared input alike; a tendon's
   input u uniform in [0, 1]; a coupled joint follows its driver).
2. **Start pose**: among ``candidates`` random poses (positions over the palm, x, y in +-palm, z from
   resting on the palm up to 0.6 finger lengths above it; random orientations), one where the object
   overlaps neither the palm nor an open finger and the commanded fingers touch it (U* > 0).
3. **Model** (:class:`SpatialProbe`, the fast engine): w = -grad U at the start (central differences of
   step ``h``, rotations by h / rho about the hand axes, the field's metric,
   :mod:`cagekit.spatial.field`), and the local minimum reached by descending from the start (steps of
   0.02 L along w, halved down to 0.002 L when the energy does not drop; poses where the object overlaps
   the palm or an open finger are walls).  It is *distinct* when U there is > 1e-3 U_max (fingers press on
   the object: a point, not the U = 0 plateau of a loose cage).
4. **Physics** (:class:`cagekit.sim.spatial_engine.SpatialSim`): the held protocol, until rest.

Measures (finger lengths L, the field metric): the *settle error* |rest - local minimum| (position and
rho * rotation; the rotation compared modulo the cube's 24 symmetries, a box's 4, ignored for a sphere),
its position and orientation (rad) parts, the *direction cosine* between the first motion and w (where
|w| > ``W_MIN`` F0 and the object moved), and *ejections* (left the workspace, or no finger touches it at
the end).  Summary rows have the planar ``validate`` keys (:mod:`cagekit.sim.experiment`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from cagekit.sim.experiment import W_MIN, percentile_or_none
from cagekit.sim.params import SimParams
from cagekit.sim.predict import stencil_force

__all__ = ["SpatialProbe", "run_spatial_experiment", "spatial_summary", "W_MIN"]


def _symmetries(solid) -> np.ndarray:
    """Rotation matrices (k, 3, 3) that map the solid onto itself."""
    if solid.is_sphere:
        return np.eye(3)[None]
    mats = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            M = np.zeros((3, 3))
            for i, (p, s) in enumerate(zip(perm, signs)):
                M[i, p] = s
            if np.linalg.det(M) > 0:
                h = np.asarray(solid.half)
                if np.allclose(np.abs(M) @ h, h):
                    mats.append(M)
    return np.array(mats)


class SpatialProbe:
    """Hand energy U*(pose) of one hand input (per finger its set points, a tendon's u; the fast engine, per
    finger summed; module docstring)."""

    def __init__(self, hand, solid, inputs, budget: int = 4000):
        from cagekit.spatial.engine import default_sizes

        self.hand, self.solid = hand, solid
        self.sp = _split_inputs(hand, inputs)
        self.sizes = [default_sizes(f, budget) for f in hand.fingers]
        self.rho = solid.radius

    def energy(self, poses) -> np.ndarray:
        from cagekit.spatial.engine import finger_energy
        from cagekit.spatial.objects import solid_min_z

        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        U = np.zeros(len(poses))
        for f, sp, sz in zip(self.hand.fingers, self.sp, self.sizes):
            e, _ = finger_energy(f, self.solid, poses, np.asarray(sp)[None], sizes=sz)
            U = U + e[0]
        U[solid_min_z(self.solid, poses) < -1e-9] = np.nan
        return U

    def moved(self, pose, d, s) -> np.ndarray:
        """The pose moved by s along the unit 6-D direction d (translation, then rotation / rho)."""
        from cagekit.spatial.objects import compose_rotvec

        out = np.asarray(pose, dtype=float).copy()
        out[:3] += s * d[:3]
        out[3:] = compose_rotvec(s * d[3:] / self.rho, out[3:])
        return out

    def force(self, pose, h) -> np.ndarray:
        """-grad U (6,) at ``pose`` by central differences (one-sided next to a wall)."""
        from cagekit.spatial.field import stencil_poses

        st = stencil_poses(np.asarray(pose, dtype=float)[None], h, self.rho)[0]
        return stencil_force(self.energy(st), 6, h, 6)


def _split_inputs(hand, inputs):
    out, k = [], 0
    for f in hand.fingers:
        out.append(np.asarray(inputs[k:k + f.n_actuators], dtype=float))
        k += f.n_actuators
    return out


def descend(probe: SpatialProbe, start, L: float, h: float, max_steps: int = 120):
    """(local minimum pose, its energy, path) from ``start`` (module docstring)."""
    pose = np.asarray(start, dtype=float)
    e = float(probe.energy(pose[None])[0])
    path = [pose]
    s = 0.02 * L
    for _ in range(max_steps):
        if s < 0.002 * L:
            break
        w = probe.force(pose, h)
        n = np.linalg.norm(w)
        if n == 0:
            break
        cand = probe.moved(pose, w / n, s)
        ec = float(probe.energy(cand[None])[0])
        if np.isfinite(ec) and ec < e - 1e-12:
            pose, e = cand, ec
            path.append(pose)
        else:
            s *= 0.5
    return pose, e, np.array(path)


@dataclass
class SpatialTrial:
    index: int
    joints: np.ndarray
    start: np.ndarray
    start_energy: float
    force: np.ndarray
    local_min: np.ndarray
    local_energy: float
    distinct: bool
    sims: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"index": self.index, "joints": self.joints.tolist(), "start": self.start.tolist(),
                "start_energy": self.start_energy, "force": self.force.tolist(), "local_min": self.local_min.tolist(),
                "local_energy": self.local_energy, "distinct": self.distinct, "sims": self.sims}


def _sample(hand, solid, rng, candidates: int, max_tries: int = 50):
    lo = np.concatenate([f.input_lo for f in hand.fingers])
    hi = np.concatenate([f.input_hi for f in hand.fingers])
    offs = np.cumsum([0] + [f.n_actuators for f in hand.fingers])
    L = _L(hand)
    px, py = hand.palm
    u_max = hand.u_max
    for _ in range(max_tries):
        q = lo + rng.uniform(0, 1, len(lo)) * (hi - lo)
        for g in hand.shared_inputs:
            (k0, j0) = g[0]
            for k, j in g[1:]:
                q[offs[k] + j] = q[offs[k0] + j0]
        probe = SpatialProbe(hand, solid, q)
        P = np.zeros((candidates, 6))
        P[:, 0] = rng.uniform(-px, px, candidates)
        P[:, 1] = rng.uniform(-py, py, candidates)
        P[:, 2] = 0.5 * solid.side + rng.uniform(0, 0.6 * L, candidates)
        if solid.rotational:
            v = rng.normal(size=(candidates, 3))
            v /= np.linalg.norm(v, axis=1, keepdims=True)
            P[:, 3:] = v * rng.uniform(0, math.pi, (candidates, 1))
        E = probe.energy(P)
        ok = np.flatnonzero(np.isfinite(E) & (E > 1e-6 * u_max))
        if len(ok):
            i = int(rng.choice(ok))
            return q, P[i], float(E[i]), probe
    raise RuntimeError("no input found whose fingers touch the object at a valid pose")


def _L(hand) -> float:
    from cagekit.sim.spatial_mjcf import spatial_finger_length

    return spatial_finger_length(hand)


def _errors(final, target, solid, syms, rho, L):
    from cagekit.spatial.objects import rotation_matrix, rotation_vector

    dp = float(np.linalg.norm(np.asarray(final[:3]) - target[:3])) / L
    if solid.is_sphere:
        return dp, 0.0, dp
    Ra, Rb = rotation_matrix(np.asarray(final[3:])), rotation_matrix(target[3:])
    ang = min(float(np.linalg.norm(rotation_vector(Ra @ M @ Rb.T))) for M in syms)
    return dp, ang, math.hypot(dp, rho * ang / L)


def run_spatial_experiment(hand, solid, frictions=(0.0, 0.1, 0.5, 1.0), trials: int = 10, seed: int = 0,
                           params: SimParams | None = None, candidates: int = 400, max_time: float = 8.0,
                           progress: bool = False) -> dict:
    """The trials (module docstring); returns ``{"summary": rows, "trials": [...], ...}``."""
    from cagekit.progress import progress_bar
    from cagekit.sim.spatial_engine import SpatialSim
    from cagekit.sim.spatial_mjcf import spatial_force_scale

    params = SimParams() if params is None else params
    L = _L(hand)
    F0 = spatial_force_scale(hand)
    h = 0.01 * L
    rng = np.random.default_rng(seed)
    sims = {float(mu): SpatialSim(hand, solid, params.with_friction(mu)) for mu in frictions}
    rho = solid.radius
    syms = _symmetries(solid)
    out = []
    with progress_bar(disable=not progress) as bar:
        task = bar.add_task(f"validate {hand.name}", total=trials)
        for t in range(trials):
            q, start, e0, probe = _sample(hand, solid, rng, candidates)
            w = probe.force(start, h)
            loc, eloc, _ = descend(probe, start, L, h)
            tr = SpatialTrial(t, q, start, e0, w, loc, eloc, bool(eloc > 1e-3 * hand.u_max))
            wn = float(np.linalg.norm(w))
            for mu, sim in sims.items():
                r = sim.settle(start, q, max_time=max_time)
                dp, ang, err = _errors(r.final, loc, solid, syms, rho, L)
                cos = None
                if wn > W_MIN * F0 and np.all(np.isfinite(r.first_direction)):
                    cos = float(r.first_direction @ w / wn)
                tr.sims.append({"friction": mu, "final": r.final.tolist(), "rested": bool(r.rested),
                                "settle_error": err, "position_error": dp, "orientation_error": ang,
                                "cosine": cos, "ejected": bool(r.left or r.contacts == 0),
                                "contacts": r.contacts, "time": float(r.times[-1])})
            out.append(tr)
            bar.advance(task)
    return {"hand": hand.name, "object": solid.spec, "frictions": [float(m) for m in frictions], "seed": seed,
            "finger_length": L, "rho": rho, "summary": spatial_summary(out, list(sims), F0),
            "trials": [t.to_dict() for t in out]}


def spatial_summary(trials, frictions, F0) -> list[dict]:
    """One row per friction, with the planar ``validate`` keys (module docstring)."""
    rows = []
    for k, mu in enumerate(frictions):
        allr = [(t, t.sims[k]) for t in trials]
        dist = [(t, s) for t, s in allr if t.distinct]
        moving = [(t, s) for t, s in dist if np.linalg.norm(t.force) > W_MIN * F0]
        rows.append({
            "friction": mu, "trials": len(allr),
            "settle_error_median": percentile_or_none([s["settle_error"] for _, s in dist], 50),
            "settle_error_p90": percentile_or_none([s["settle_error"] for _, s in dist], 90),
            "direction_cosine_median": percentile_or_none([s["cosine"] for _, s in moving], 50),
            "ejected": int(sum(s["ejected"] for _, s in allr)),
            "distinct": len(dist),
            "direction_trials": int(sum(s["cosine"] is not None for _, s in moving)),
            "stuck": int(sum(s["cosine"] is None for _, s in moving)),
            "settle_position_error_median": percentile_or_none([s["position_error"] for _, s in dist], 50),
            "settle_orientation_error_median": percentile_or_none([s["orientation_error"] for _, s in dist], 50),
            "settle_error_median_all": percentile_or_none([s["settle_error"] for _, s in allr], 50),
            "direction_cosine_median_all": percentile_or_none([s["cosine"] for _, s in allr], 50),
            "rested": int(sum(s["rested"] for _, s in allr)),
        })
    return rows
