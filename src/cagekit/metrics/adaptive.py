"""Planar scores of the continuous actuation space by per-pose refinement of the inputs, with error estimates (#17).

:func:`field_scores` samples every finger's inputs on one uniform grid shared by all poses, and its radii
rise with the grid (docs/design.md: H still rises 10-25% from 7 to 13 set points per joint).  The radius
at a pose is decided by few inputs, those on the hull facets nearest the origin, so
:func:`refined_scores` refines there, pose by pose:

1. Round 0 is the uniform field of :data:`START_PER_JOINT` (or ``per_joint``) set points per actuator,
   computed with the engine's ``independent`` mode (U*(theta, q) a function of theta and q alone), and
   scored by :func:`field_scores`: the round-0 radii, H_O and mean radii are exactly field_scores' for it.
2. Each round, at every pose not yet stopped (:class:`~cagekit.metrics.adaptive_pose.PoseRefiner`, whose
   docstring lists the rules): refine around the set points and caging pairs on the facets nearest the
   origin (:data:`FACETS`) and the best supporters along their normals, explore the whole range with a
   few Sobol' points, evaluate the new set points on the pose's finite-difference stencil only (each force
   is the field's own gradient), verify the inputs that decide the radii (``verify``, below), recompute both
   radii.  Sets only grow; without verification both radii are non-decreasing.
3. A pose stops when both its error estimates are within the tolerance, or after ``max_rounds``.

**Error estimate and stopping rule.**  After round k (k >= ``min_rounds`` = :data:`WINDOW` = 4) a pose's
error is ``GROWTH * max(c_k, c_pool * r_k)`` for each radius: c_k the largest change of the pose's radius
over the last :data:`WINDOW` rounds, c_pool the largest relative change, over the same rounds, of the sum
of that radius over the poses refined together (a ``chunk``), and :data:`GROWTH` = 2.  Radii rise in steps
with plateaus between them (each step an input region found), so one change alone reads 0 on a plateau; the
window and the pooled term cover that (measured in docs/design.md, "Adaptive per-pose refinement (issue
17)").  Plateaus of 3 rounds were measured (a 2-prismatic-joint finger, rising again after each), so the
window is 4 rounds (3 until session 16: the estimate read 0 there while a fine uniform grid was 0.4% above).
A pose stops when ``err <= tol * max(r, floor * mean_0)`` for r and r_cage alike, ``mean_0`` the round-0 mean of
that radius over the valid poses, so that poses of radius near 0 do not run for ever (such a pose may keep an error
of tol * floor * mean_0).  With ``stop="score"`` (opt-in) every pose of a chunk also stops once the chunk's summed
estimates are within ``tol`` of its summed radii, for both radii: the scores, not each pose, meet the tolerance
(measured in docs/design.md; not yet through the honesty check).  The score's error is the sum of the per-pose
errors over the score's normalisation (``H_O_err = sum_q err_cage(q) / (U_max Q)``).  The estimate cannot see an
input region the search never samples, and the search maximises forces, so it also finds the engine's errors that
raise a force: docs/design.md states both as measured.

**Verification.**  The fast engine's energies near contact are up to ~0.3% of U_max too high, and a
difference of such errors over a stencil step is a force error of up to ~0.3 r; a search for the largest
forces finds exactly those.  So each round the inputs that decide a pose's radii are re-evaluated with
``verify`` (default ``"polish"``: :mod:`cagekit.energy.polish`, the engine's answers polished by a local solve
of the reference program, 2.9e-9 U_max from the reference solver on test_fast's sample) until only verified
inputs decide them (:meth:`~cagekit.metrics.adaptive_pose.PoseRefiner.verify`,
:mod:`cagekit.metrics.adaptive_verify`).  Verified radii may fall from round to round, so the changes of the
estimate are taken either way; a verification stopped at its cap adds 2 x the largest force change it saw to
the pose's estimate.  ``verify=None`` keeps the engine's forces (docs/design.md measures both).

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
from collections.abc import Callable, Mapping

import numpy as np

from cagekit.metrics.adaptive_pose import PoseRefiner
from cagekit.metrics.adaptive_result import AdaptiveScores
from cagekit.metrics.results import check_normalisation, normalised_sum

__all__ = ["AdaptiveScores", "refined_scores", "refine_pose", "start_per_joint", "FACETS", "GROWTH", "WINDOW",
           "START_PER_JOINT"]

#: Nearest facets refined per round, by force dimension (2: circles; 3: with the rotation).
FACETS = {2: 8, 3: 16}

#: Round 0's uniform set points per actuator by actuators per finger (65, 169 and 125 set points per finger).
START_PER_JOINT = {1: 65, 2: 13, 3: 5}

#: The estimate: ``GROWTH`` times the largest change of the last ``WINDOW`` rounds, per pose or pooled
#: (module docstring); also the rounds before a pose may stop.
GROWTH = 2.0
WINDOW = 4


def start_per_joint(per_joint, hand) -> list[int]:
    """Round 0's set points per actuator of each finger: ``per_joint`` itself (an int), its entry for the finger's
    actuator count (a mapping), or :data:`START_PER_JOINT` (None; 4 beyond 3 actuators)."""
    from cagekit.errors import UserError

    out = []
    for f in hand.fingers:
        n = f.n_actuators
        v = START_PER_JOINT.get(n, 4) if per_joint is None else (
            per_joint[n] if isinstance(per_joint, Mapping) else per_joint)
        if int(v) != v or int(v) < 2:
            raise UserError(f"set points per actuator must be integers >= 2, got {v!r}", source="per_joint")
        out.append(int(v))
    return out


def _check_verify(verify):
    from cagekit.errors import UserError

    if verify not in (None, "polish", "reference"):
        raise UserError(f"verify must be None, 'polish' or 'reference', got {verify!r}", source="verify")
    return verify


def _changes(h, window: int) -> float:
    """The largest change, either way, over the last ``window`` rounds (radii fall when verification lowers a
    deciding force)."""
    d = np.abs(np.diff(np.asarray(h, dtype=float)[-(window + 1):]))
    return float(d.max()) if len(d) else float("inf")


def refine_pose(field, pose, forces, points, r0: float, rc0: float, opts: dict) -> PoseRefiner:
    """The per-pose state of the refinement at ``pose`` of the round-0 ``field`` (for :func:`refined_scores` and
    checks: :func:`cagekit.metrics.adaptive_reference.uniform_radii` takes it as ``union``)."""
    return PoseRefiner(field, pose, forces, points, r0, rc0, opts)


def refined_scores(hand, shape, grid=None, *, tol: float = 0.01, per_joint=None, sizes=None,
                   containment: bool = False, normalisation: str = "workspace", max_rounds: int = 24,
                   min_rounds: int = WINDOW, floor: float = 0.1, facets: int | None = None, top: int = 3,
                   cross: int = 8, explore: int = 32, max_level: int = 16, chunk: int = 128,
                   verify: str | None = "polish", verify_facets: int | None = None, stop: str = "pose",
                   keep_setpoints: bool = False, keep_refiners: list | None = None,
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
        Relative tolerance (module docstring: the stopping rule), > 0.
    per_joint : int, mapping {actuators: int}, optional
        Round 0's uniform set points per actuator (default :data:`START_PER_JOINT`).
    sizes : per-finger fast-engine joint-grid sizes, optional (the engine's default per finger).
    containment, normalisation
        As in :func:`~cagekit.metrics.scores.field_scores`.
    max_rounds, min_rounds : int
        Refinement rounds at most, and before a pose may stop.  ``max_rounds=0`` returns the round-0
        (uniform) scores with unknown (infinite) error estimates.
    floor : float
        The stopping rule's floor, a fraction of the round-0 mean radius over the valid poses.
    facets : int, optional
        Nearest facets refined per round (default :data:`FACETS` by force dimension).
    top, cross : int
        Per facet normal, also refine the ``top`` set points of each finger (and caging pairs) of largest
        non-zero support, and evaluate the caging pairs of each finger's ``cross`` best set points.
    explore : int
        Set points per finger and round spread over the whole range (a scrambled Sobol' sequence), besides the
        refinement around the deciding inputs: the search's global part (a power of 2).
    verify : {None, "polish", "reference"}
        Re-evaluate the inputs that decide the radii (the vertices of the nearest facets) with a continuous
        solver each round until the nearest facets are spanned by verified inputs only
        (:meth:`~cagekit.metrics.adaptive_pose.PoseRefiner.verify`): ``"polish"`` (the engine's answers
        polished by a local solve of the reference program, :mod:`cagekit.energy.polish`) or ``"reference"``
        (the reference solver).  None: the engine's forces throughout (radii then non-decreasing).
    verify_facets : int, optional
        Nearest facets verified per iteration (default
        :data:`~cagekit.metrics.adaptive_pose.VERIFY_FACETS`).
    stop : {"pose", "score"}
        The stopping rule (module docstring): ``"pose"``, each pose until its own estimates are within ``tol``;
        ``"score"``, also every pose of a chunk at once when the chunk's summed estimates are within ``tol`` of
        its summed radii (both radii; every pose's estimate finite), so the scores, not each pose, are refined to
        ``tol``.  Opt-in: its estimates have not been through the honesty check (docs/design.md).
    max_level : int
        Finest lattice level (spacing h0 / 2**max_level) a set point is refined to.
    chunk : int
        Poses refined together (their per-pose state held at once; the pooled rate is per chunk).
    keep_setpoints : bool
        Keep each refined pose's set points in :attr:`AdaptiveScores.setpoints`.
    keep_refiners : list, optional
        If given, each refined pose's :class:`~cagekit.metrics.adaptive_pose.PoseRefiner` is appended to it
        (for checks: :func:`~cagekit.metrics.adaptive_reference.uniform_radii` takes one as ``union``).
    progress : callable(done, total), optional
        Called after each round of each chunk with the poses finished and the poses to refine.
    """
    from cagekit.energy.field import PoseGrid, compute_field
    from cagekit.energy.grids import finger_setpoint_grid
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
    pj = start_per_joint(per_joint, hand)
    grid = PoseGrid.default(hand, shape, 24, 12, 6) if grid is None else grid
    sps = [finger_setpoint_grid(f, k) for f, k in zip(hand.fingers, pj)]
    fld = compute_field(hand, shape, grid, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False,
                        independent=True)
    base = field_scores(fld, containment=containment, normalisation=normalisation)
    d = gradient_dims(shape, grid)
    opts = {"per_joint": pj, "sizes": sizes, "containment": bool(containment),
            "facets": int(FACETS[d] if facets is None else facets), "band": 0.0, "max_level": int(max_level),
            "top": int(top), "cross": int(cross), "explore": int(explore), "travel": True, "rows": True,
            "verify": _check_verify(verify), "verify_band": float(tol)}
    if verify_facets is not None:
        opts["verify_facets"] = int(verify_facets)
    if stop not in ("pose", "score"):
        raise UserError(f"stop must be 'pose' or 'score', got {stop!r}", source="stop")
    idx = valid_pose_indices(fld)
    partner = mirror_partner(fld)
    todo = idx if partner is None else idx[idx <= partner[idx]]
    r0, rc0 = base.radius.ravel(), base.cage_radius.ravel()
    floors = [floor * float(np.mean(v[idx])) if len(idx) else 0.0 for v in (r0, rc0)]
    n = grid.size
    acc = {"r": r0.copy(), "rc": rc0.copy(), "er": np.full(n, np.nan), "erc": np.full(n, np.nan),
           "rounds": np.zeros(n, dtype=np.int64), "bad": np.zeros(n, dtype=bool),
           "counts": np.tile(np.array([len(sp) for sp in sps], dtype=np.int64), (n, 1))}
    acc["er"][idx] = acc["erc"][idx] = np.inf if max_rounds < min_rounds else 0.0
    stats = {"ev": 0, "pairs": 0, "kept": {}, "done": 0, "exact": 0, "verify": opts["verify"]}
    step = max(1, int(chunk))
    for c0 in range(0, len(todo), step):
        part = todo[c0:c0 + step]
        vecs, pts = _finger_vectors(fld, part, d), _finger_points(fld, part)
        prs = [refine_pose(fld, np.unravel_index(int(q), grid.shape), [v[:, j] for v in vecs],
                           [p[:, j] for p in pts], r0[q], rc0[q], opts) for j, q in enumerate(part)]
        _refine_chunk(prs, part, acc, tol, floors, max_rounds, min_rounds, stats, len(todo), progress,
                      score_rule=stop == "score")
        for pr, q in zip(prs, part):
            stats["ev"] += pr.evaluated
            stats["pairs"] += pr.pairs_evaluated
            stats["exact"] += pr.stencil.exact_evaluated
            if keep_setpoints:
                stats["kept"][pr.pose] = tuple(s.theta.copy() for s in pr.sets)
            if keep_refiners is not None:
                keep_refiners.append(pr)
        del prs, vecs, pts
    if partner is not None:  # mirror-symmetric: the partner pose has the mirrored sets, hence the same radii
        for k in acc:
            acc[k][partner[todo]] = acc[k][todo]
    return _assemble(base, fld, acc, stats, tol, pj, d, normalisation, containment, time.perf_counter() - t0)


def _refine_chunk(prs, part, acc, tol, floors, max_rounds, min_rounds, stats, total, progress, score_rule=False):
    """Refine a chunk of poses round by round, each until its stopping rule holds (module docstring), or with
    ``score_rule`` all of them once the chunk's summed estimates are within ``tol`` of its summed radii."""
    live = [j for j, pr in enumerate(prs) if not pr.stencil.flat_axes()]
    for j, pr in enumerate(prs):  # a force component undefined for every input: radius 0 for any inputs
        if j not in live:
            acc["er"][part[j]] = acc["erc"][part[j]] = 0.0
    rates = {"r": [], "rc": []}
    k = 0
    while live and k < max_rounds:
        k += 1
        before = {key: sum(getattr(prs[j], key)[-1] for j in live) for key in rates}
        for j in live:
            prs[j].refine()
        for key in rates:
            after = sum(getattr(prs[j], key)[-1] for j in live)
            rates[key].append(abs(after - before[key]) / after if after > 0 else 0.0)
        pooled = {key: (max(v[-WINDOW:]) if len(v) >= min_rounds else np.inf) for key, v in rates.items()}
        still = []
        for j in live:
            pr, q = prs[j], part[j]
            e = [GROWTH * max(_changes(h, WINDOW) if len(h) > min_rounds else np.inf, pooled[key] * h[-1])
                 + (pr.residual if h[-1] > 0.0 else 0.0) for key, h in (("r", pr.r), ("rc", pr.rc))]
            acc["r"][q], acc["rc"][q], acc["er"][q], acc["erc"][q] = pr.r[-1], pr.rc[-1], e[0], e[1]
            acc["rounds"][q], acc["counts"][q] = k, pr.setpoint_counts()
            ok = e[0] <= tol * max(pr.r[-1], floors[0]) and e[1] <= tol * max(pr.rc[-1], floors[1])
            acc["bad"][q] = not ok
            if ok:
                stats["done"] += 1
            else:
                still.append(j)
        if score_rule and still and _chunk_within(acc, part, tol):
            acc["bad"][part[still]] = False
            stats["done"] += len(still)
            still = []
        live = still
        if progress is not None:
            progress(stats["done"], total)
    stats["done"] += len(live)


def _chunk_within(acc, part, tol: float) -> bool:
    """Whether the chunk's summed estimates are finite and within ``tol`` of its summed radii, for both radii."""
    for r, e in (("r", "er"), ("rc", "erc")):
        tot_r, tot_e = float(np.nansum(acc[r][part])), float(np.nansum(acc[e][part]))
        if not np.isfinite(tot_e) or tot_e > tol * tot_r:
            return False
    return True


def _assemble(base, fld, acc, stats, tol, pj, d, normalisation, containment, seconds) -> AdaptiveScores:
    from cagekit.metrics.scores import valid_pose_indices

    idx = valid_pose_indices(fld)
    U = float(fld.hand.u_max)
    nQ = base.Q
    tot = {k: float(np.sum(acc[k][idx])) for k in ("r", "rc", "er", "erc")}
    g = fld.grid.shape
    arr = {k: np.where(fld.valid.ravel(), acc[k], np.nan).reshape(g) for k in ("r", "rc", "er", "erc")}
    return AdaptiveScores(
        object=base.object, Q=nQ,
        H_O=normalised_sum(tot["rc"], nQ) / U if U > 0 else 0.0,
        H_O_err=normalised_sum(tot["erc"], nQ) / U if U > 0 else 0.0,
        mean_radius=normalised_sum(tot["r"], nQ), mean_radius_err=normalised_sum(tot["er"], nQ),
        mean_cage_radius=normalised_sum(tot["rc"], nQ), mean_cage_radius_err=normalised_sum(tot["erc"], nQ),
        radius=arr["r"], radius_err=arr["er"], cage_radius=arr["rc"], cage_radius_err=arr["erc"],
        uniform=base, rounds=acc["rounds"].reshape(g), setpoint_counts=acc["counts"].reshape(g + (2,)),
        setpoints=stats["kept"], converged=not acc["bad"][idx].any(), n_unconverged=int(acc["bad"][idx].sum()),
        tol=float(tol), per_joint=tuple(pj), dims=d, Q_valid=base.Q_valid, Q_workspace=base.Q_workspace,
        normalisation=normalisation, containment=bool(containment), engine_evaluations=int(stats["ev"]),
        pairs_evaluated=int(stats["pairs"]), verify=stats["verify"], verified_evaluations=int(stats["exact"]),
        seconds=seconds)
