"""Planar scores of the continuous actuation space by per-pose refinement of the inputs, with error estimates (issue 17).

:func:`field_scores` samples every finger's inputs on one uniform grid shared by all poses, and its radii
rise with the grid (docs/design.md: H still rises 10-25% from 7 to 13 set points per joint).  The radius
at a pose is decided by few inputs, those on the hull facets nearest the origin, so
:func:`refined_scores` refines there, pose by pose:

1. Round 0 is the uniform field of ``per_joint`` set points per actuator, computed with the engine's
   ``independent`` mode (U*(theta, q) a function of theta and q alone), and scored by :func:`field_scores`:
   the round-0 radii, H_O and mean radii are exactly field_scores' for that field.
2. Each round, at every pose not yet converged (:class:`~cagekit.metrics.adaptive_pose.PoseRefiner`):
   take the ``facets`` facets nearest the origin of the plain set (Minkowski sum of the fingers' sets) and
   of the caging set (finger set-point pairs), the set points spanning them, and the ``top`` set points of
   each finger (or pairs) of largest non-zero support along each of those facets' normals; add their
   neighbours on the dyadic lattice (:mod:`~cagekit.metrics.adaptive_lattice`) at half the spacing each
   was last refined at; evaluate the engine for the new set points on the pose's finite-difference stencil
   (so each force is the field's own gradient), and the caging pairs of the refined pairs'
   neighbourhoods (and, for a pair with a zero-force set point, that finger's every zero-force set point);
   recompute both radii.  Set points are never removed, so both radii are non-decreasing.
3. A pose stops when both its radius estimates are below the tolerance (below) or after ``max_rounds``.

**Error estimate (per pose).**  With Delta_k = r_k - r_(k-1) the change of round k, the remaining error
after round k is estimated as ``err_k = growth * max(Delta_k, Delta_(k-1))``: the larger of the last two
changes (one round without a gain does not end a pose that gained the round before), times
:data:`GROWTH`, the sum of a geometric series of changes with contraction rate 1/2 per halving of the
local spacing (rate 1/2 is first order in the spacing, the order docs/design.md observed for the uniform
grids, 0.4 - 1.4).  No estimate exists before ``min_rounds`` rounds (2).  A pose stops when
``err <= tol * max(r, floor)`` for r and r_cage alike, the floor being ``floor`` times the round-0 mean
of that radius over the valid poses, so that poses of radius near 0 do not run for ever: a near-zero
pose may keep an error of tol * floor * mean.  The score's error is the sum of the per-pose errors over
the same normalisation as the score (``H_O_err = sum_q err_cage(q) / (U_max Q)``).  The estimate cannot
see an input region the refinement never samples (a narrow peak of the support inside a coarse cell not
next to any refined input); ``docs/design.md`` ("Adaptive per-pose refinement") states how it held on
the measured cases.

**Poses.**  The valid poses are those of the round-0 field.  A pose that only a finer grid makes valid (a
finger first reaches the object with an input between the coarse ones) is not added: measured, such poses
had radius exactly 0 at 7 and 10 set points per joint (RRP-p0.250-d0.400-phi1.571, circle 0.275 and square
0.55).  A pose with a force component the grid leaves undefined (no defined neighbour on that axis) has
radius 0 for any inputs and is not refined (error 0).

**Memory.**  Per pose, per-finger lists of set points and the caging pairs that are hull vertices; poses
are refined ``chunk`` at a time, so no product of all inputs of a pose, and no per-pose state of the
whole grid, is ever held.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field as dfield

import numpy as np

from cagekit.metrics.adaptive_pose import PoseRefiner
from cagekit.metrics.results import check_normalisation, normalised_sum

__all__ = ["AdaptiveScores", "refined_scores", "FACETS", "GROWTH", "pose_error"]

#: Nearest facets refined per round, by force dimension (2: circles; 3: with the rotation).
FACETS = {2: 8, 3: 16}

#: The estimated remaining error per unit of the last change: 1 + 1/2 + 1/4 + ... = 2 would count the
#: change itself; the remaining part of a series of rate 1/2 is 1 times the last change.
GROWTH = 1.0


def pose_error(history, growth: float = GROWTH, min_rounds: int = 2) -> float:
    """Estimated remaining error of a radius after its refinement rounds ``history`` (r_0, r_1, ..., r_k).

    ``growth * max(r_k - r_(k-1), r_(k-1) - r_(k-2))``; ``inf`` with fewer than ``min_rounds`` rounds.
    """
    h = np.asarray(history, dtype=float)
    if len(h) - 1 < min_rounds:
        return float("inf")
    d = np.diff(h[-3:])
    return float(growth * max(0.0, float(d.max())))


@dataclass(frozen=True, eq=False)
class AdaptiveScores:
    """Refined scores of one hand and one object (:func:`refined_scores`).

    Attributes
    ----------
    object : str
        The object's spec string.
    Q : int
        The count of ``normalisation`` (workspace size, or the valid poses of round 0).
    H_O, H_O_err : float
        sum_q r_cage(q) / (U_max Q) and its error estimate (1 / length).
    mean_radius, mean_radius_err : float
        sum_q r(q) / Q (the no-caging score of the object, in the field's force units) and its estimate.
    mean_cage_radius, mean_cage_radius_err : float
        sum_q r_cage(q) / Q and its estimate.
    radius, radius_err, cage_radius, cage_radius_err : (nx, ny, nb) float
        The refined radii and their estimates; NaN at poses not valid at round 0.
    uniform : ObjectScore
        :func:`field_scores` of the round-0 field (the uniform ``per_joint`` inputs).
    rounds : (nx, ny, nb) int
        Refinement rounds of each pose (0 where none was run).
    setpoint_counts : (nx, ny, nb, 2) int
        Set points per finger each pose ended with (the round-0 count where not refined).
    setpoints : dict
        (ix, iy, ib) -> (theta_A (S_A, n_A), theta_B (S_B, n_B)), the set points each refined pose used
        (``keep_setpoints=True``; else empty).
    converged : bool
        Every pose met its stopping rule (else some stopped at ``max_rounds``).
    n_unconverged : int
        Poses stopped by ``max_rounds``.
    tol, per_joint, dims, Q_valid, Q_workspace, normalisation, containment
        The inputs and counts, as in :class:`~cagekit.metrics.results.ObjectScore`.
    engine_evaluations, pairs_evaluated : int
        Engine calls (set point x stencil pose) and cage-strength pairs of the refinement.
    seconds : float
        Wall time, round 0 included.
    """

    object: str
    Q: int
    H_O: float
    H_O_err: float
    mean_radius: float
    mean_radius_err: float
    mean_cage_radius: float
    mean_cage_radius_err: float
    radius: np.ndarray = dfield(repr=False)
    radius_err: np.ndarray = dfield(repr=False)
    cage_radius: np.ndarray = dfield(repr=False)
    cage_radius_err: np.ndarray = dfield(repr=False)
    uniform: object = dfield(repr=False, default=None)
    rounds: np.ndarray = dfield(repr=False, default=None)
    setpoint_counts: np.ndarray = dfield(repr=False, default=None)
    setpoints: dict = dfield(repr=False, default_factory=dict)
    converged: bool = True
    n_unconverged: int = 0
    tol: float = 0.01
    per_joint: int = 4
    dims: int = 2
    Q_valid: int = 0
    Q_workspace: int = 0
    normalisation: str = "workspace"
    containment: bool = False
    engine_evaluations: int = 0
    pairs_evaluated: int = 0
    seconds: float = 0.0

    def to_dict(self, spec: str | None = None) -> dict:
        """The JSON item: ``object``, ``H_O``, ``H_O_err``, the mean radii and their errors, counts, the round-0
        (uniform) values, the set points per finger (median and maximum over the refined poses), timing."""
        cnt = self.setpoint_counts[np.isfinite(self.radius)] if self.setpoint_counts is not None else np.zeros((0, 2))
        return {"object": self.object if spec is None else spec, "H_O": float(self.H_O), "H_O_err": float(self.H_O_err),
                "mean_radius": float(self.mean_radius), "mean_radius_err": float(self.mean_radius_err),
                "mean_cage_radius": float(self.mean_cage_radius),
                "mean_cage_radius_err": float(self.mean_cage_radius_err),
                "Q": int(self.Q), "Q_valid": int(self.Q_valid), "Q_workspace": int(self.Q_workspace),
                "normalisation": self.normalisation, "containment": bool(self.containment), "tol": float(self.tol),
                "per_joint": int(self.per_joint), "converged": bool(self.converged),
                "n_unconverged": int(self.n_unconverged),
                "max_rounds_used": int(self.rounds.max()) if self.rounds is not None and self.rounds.size else 0,
                "setpoints_per_finger_median": [float(v) for v in np.median(cnt, axis=0)] if len(cnt) else [],
                "setpoints_per_finger_max": [int(v) for v in np.max(cnt, axis=0)] if len(cnt) else [],
                "uniform": {"H_O": float(self.uniform.H_O), "mean_radius": float(self.uniform.mean_radius),
                            "mean_cage_radius": float(self.uniform.mean_cage_radius)} if self.uniform else None,
                "engine_evaluations": int(self.engine_evaluations), "pairs_evaluated": int(self.pairs_evaluated),
                "seconds": round(float(self.seconds), 3)}


def refined_scores(hand, shape, grid=None, *, tol: float = 0.01, per_joint: int = 4, sizes=None,
                   containment: bool = False, normalisation: str = "workspace", max_rounds: int = 8,
                   min_rounds: int = 2, floor: float = 0.1, facets: int | None = None, top: int = 3,
                   max_level: int = 12, chunk: int = 64, keep_setpoints: bool = False,
                   progress: Callable[[int, int], None] | None = None) -> AdaptiveScores:
    """H_O, the mean radii and the per-pose radii of ``hand`` and ``shape`` refined to ``tol``, with error estimates.

    Parameters
    ----------
    hand : Hand or str
        A two-finger hand (or a :func:`~cagekit.kinematics.handfile.load_hand` reference).
    shape : Shape or str
        The object (or a spec string).
    grid : PoseGrid, optional
        Default :meth:`PoseGrid.default` with 24 x 12 positions and 6 orientations (``hand_scores``' sizes).
    tol : float
        Relative tolerance of each pose's radii (module docstring: the stopping rule), > 0.
    per_joint : int
        Uniform set points per actuator of round 0 (>= 2).
    sizes : per-finger fast-engine joint-grid sizes, optional (the engine's default per finger).
    containment, normalisation
        As in :func:`~cagekit.metrics.scores.field_scores`.
    max_rounds, min_rounds : int
        Refinement rounds at most per pose, and before any pose may stop.  ``max_rounds=0`` returns the
        round-0 (uniform) scores with infinite error estimates.
    floor : float
        The stopping rule's floor, a fraction of the round-0 mean radius over the valid poses.
    facets : int, optional
        Nearest facets refined per round (default :data:`FACETS` by force dimension).
    top : int
        Also refine, per facet normal, the ``top`` set points of each finger (and caging pairs) of largest
        non-zero support.
    max_level : int
        Finest lattice level (spacing h0 / 2**max_level) a set point is refined to.
    chunk : int
        Poses refined together (their per-pose state held at once).
    keep_setpoints : bool
        Keep each refined pose's set points in :attr:`AdaptiveScores.setpoints`.
    progress : callable(done, total), optional
        Called after each refined pose.

    Returns
    -------
    AdaptiveScores
    """
    from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
    from cagekit.errors import UserError
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand
    from cagekit.metrics.radii import _check_two_fingers, _finger_points, _finger_vectors, gradient_dims
    from cagekit.metrics.scores import field_scores, mirror_partner, valid_pose_indices

    t0 = time.perf_counter()
    hand, shape = load_hand(hand), parse_object(shape)
    _check_two_fingers(hand)
    check_normalisation(normalisation)
    if not tol > 0:
        raise UserError(f"the tolerance must be > 0, got {tol!r}", source="--tol")
    if int(per_joint) < 2:
        raise UserError(f"per_joint must be >= 2, got {per_joint!r}", source="per_joint")
    grid = PoseGrid.default(hand, shape, 24, 12, 6) if grid is None else grid
    fld = compute_field(hand, shape, grid, finger_setpoints=setpoint_grid(hand, int(per_joint)), displaced=True,
                        sizes=sizes, palm_poses=False, independent=True)
    base = field_scores(fld, containment=containment, normalisation=normalisation)
    d = gradient_dims(shape, grid)
    opts = {"per_joint": int(per_joint), "sizes": sizes, "containment": bool(containment),
            "facets": int(FACETS[d] if facets is None else facets), "band": 0.0, "max_level": int(max_level),
            "top": int(top), "travel": True, "rows": True}
    idx = valid_pose_indices(fld)
    partner = mirror_partner(fld)
    todo = idx if partner is None else idx[idx <= partner[idx]]
    r0, rc0 = base.radius.ravel(), base.cage_radius.ravel()
    floors = (floor * float(np.mean(r0[idx])) if len(idx) else 0.0,
              floor * float(np.mean(rc0[idx])) if len(idx) else 0.0)
    n = grid.size
    out = {k: np.full(n, np.nan) for k in ("r", "rc", "er", "erc")}
    rounds = np.zeros(n, dtype=np.int64)
    counts = np.tile(np.array([len(s) for s in fld.finger_setpoints], dtype=np.int64), (n, 1))
    kept: dict = {}
    stats = {"ev": 0, "pairs": 0}
    bad = np.zeros(n, dtype=bool)
    done = 0
    for c0 in range(0, len(todo), max(1, int(chunk))):
        part = todo[c0:c0 + max(1, int(chunk))]
        vecs, pts = _finger_vectors(fld, part, d), _finger_points(fld, part)
        for j, flat in enumerate(part):
            pose = np.unravel_index(int(flat), grid.shape)
            pr = PoseRefiner(fld, pose, [v[:, j] for v in vecs], [p[:, j] for p in pts], r0[flat], rc0[flat], opts)
            er, erc, k = _refine_pose(pr, tol, floors, max_rounds, min_rounds)
            bad[flat] = er > tol * max(pr.r[-1], floors[0]) or erc > tol * max(pr.rc[-1], floors[1])
            out["r"][flat], out["rc"][flat], out["er"][flat], out["erc"][flat] = pr.r[-1], pr.rc[-1], er, erc
            rounds[flat], counts[flat] = k, pr.setpoint_counts()
            stats["ev"] += pr.evaluated
            stats["pairs"] += pr.pairs_evaluated
            if keep_setpoints:
                kept[tuple(int(i) for i in pose)] = tuple(s.theta.copy() for s in pr.sets)
            done += 1
            if progress is not None:
                progress(done, len(todo))
    if partner is not None:  # a mirror-symmetric field: the partner pose has the mirrored sets, the same radii
        for v in (*out.values(), rounds, counts, bad):
            v[partner[todo]] = v[todo]
    stats["unconverged"] = int(np.count_nonzero(bad))
    return _assemble(base, fld, out, rounds, counts, kept, stats, tol, per_joint, d, normalisation, containment,
                     time.perf_counter() - t0)


def _refine_pose(pr: PoseRefiner, tol: float, floors, max_rounds: int, min_rounds: int):
    """Refine one pose until its stopping rule holds; returns (err_r, err_rc, rounds)."""
    if pr.stencil.flat_axes():  # a force component undefined for every input: both radii 0 for any inputs
        return 0.0, 0.0, 0
    k = 0
    er = erc = float("inf")
    while k < max_rounds:
        pr.refine()
        k += 1
        er, erc = pose_error(pr.r, min_rounds=min_rounds), pose_error(pr.rc, min_rounds=min_rounds)
        if er <= tol * max(pr.r[-1], floors[0]) and erc <= tol * max(pr.rc[-1], floors[1]):
            break
    return er, erc, k


def _assemble(base, fld, out, rounds, counts, kept, stats, tol, per_joint, d, normalisation, containment, seconds):
    from cagekit.metrics.scores import valid_pose_indices

    idx = valid_pose_indices(fld)
    U = float(fld.hand.u_max)
    nQ = base.Q
    sums = {k: float(np.sum(out[k][idx])) for k in out}
    shape3 = fld.grid.shape
    return AdaptiveScores(
        object=base.object, Q=nQ,
        H_O=normalised_sum(sums["rc"], nQ) / U if U > 0 else 0.0,
        H_O_err=normalised_sum(sums["erc"], nQ) / U if U > 0 else 0.0,
        mean_radius=normalised_sum(sums["r"], nQ), mean_radius_err=normalised_sum(sums["er"], nQ),
        mean_cage_radius=normalised_sum(sums["rc"], nQ), mean_cage_radius_err=normalised_sum(sums["erc"], nQ),
        radius=out["r"].reshape(shape3), radius_err=out["er"].reshape(shape3),
        cage_radius=out["rc"].reshape(shape3), cage_radius_err=out["erc"].reshape(shape3),
        uniform=base, rounds=rounds.reshape(shape3), setpoint_counts=counts.reshape(shape3 + (2,)), setpoints=kept,
        converged=stats["unconverged"] == 0, n_unconverged=int(stats["unconverged"]), tol=float(tol),
        per_joint=int(per_joint), dims=d, Q_valid=base.Q_valid, Q_workspace=base.Q_workspace,
        normalisation=normalisation, containment=bool(containment), engine_evaluations=int(stats["ev"]),
        pairs_evaluated=int(stats["pairs"]), seconds=seconds)
