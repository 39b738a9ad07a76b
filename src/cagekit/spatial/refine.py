"""Spatial M_avg of the continuous actuation space by per-pose refinement of the inputs, with an error estimate
(issues #17 and #18; docs/design.md, "Adaptive per-pose refinement").

:func:`cagekit.spatial.metric.hand_m_avg` samples every finger's inputs on one uniform grid, and M_avg rises with
it (the Allegro: 6.6-fold from 3 to 4 inputs per joint, a further 1.4-fold to 5).  The radius at a pose is the
6-D Minkowski radius r = min over unit n of sum_k max over theta of n . w_k(theta), decided by the few inputs
that support the facets of the sum nearest the origin, so :func:`refined_object` refines there, pose by pose,
as the planar :mod:`cagekit.metrics.adaptive` does for the plain radius:

1. Round 0 is the uniform field of ``per_joint`` inputs per actuator (tendon inputs included), computed in the
   engine's ``independent`` mode (U*(theta, q) a function of theta and q alone): its radii are exactly
   :func:`~cagekit.spatial.metric.field_radii`'s of that field.
2. Each round, at every pose not yet stopped: the ``facets`` facets nearest the origin of the inner hull that
   decides the radius (:func:`~cagekit.spatial.minkowski.minkowski_radius`'s normals), and per normal the
   ``top`` inputs of each finger of largest support; their lattice neighbours at half the spacing they were
   last refined at are added (:class:`~cagekit.metrics.adaptive_lattice.FingerSet`; a new input starts one
   level coarser, so that a moving optimum travels at constant step), with ``explore`` inputs per finger
   spread over the whole range (a scrambled Sobol' sequence, the search's global part).  New inputs are
   evaluated on the pose's 13-point stencil only (:func:`~cagekit.spatial.field.stencil_poses`), and
   :func:`~cagekit.energy.gradients.gradient6` gives their forces, exactly as a whole field of them would.
3. The error estimate and the stopping rule are the planar ones (:mod:`cagekit.metrics.adaptive`): after round
   k >= ``min_rounds``, err = GROWTH x max(c_k, c_pool x r_k), c_k the largest change of the pose's radius
   over the last WINDOW rounds, c_pool the largest relative change of the sum of the radii of the poses still
   refined; a pose stops when err <= tol x max(r, floor x mean_0).  M_avg_err = sum of the poses' errors / Q.

**Energy jumps.**  U*(theta, q) of a spatial finger is not continuous in q everywhere: where the object enters the
sweep of a closing finger, the finger stops behind it instead of at its set point, and U* jumps by up to a
quarter of the finger's U_max between neighbouring stencil poses (measured on the Allegro: 1% of the stencil
differences above 0.14 U_f).  A central difference across such a jump is no force the hand can apply at q, but
it is a large vector, and a search for the largest supports finds exactly those: without a check the refined
M_avg of the Allegro on the test workspace rose 29-fold over round 0's in 16 rounds, and kept rising.  So every
input that decides a radius (the supporters within ``tol`` x r of the largest along the normals of the
``facets`` nearest facets, :meth:`PoseRefiner6.check_deciding`) is **step-checked** each round: its forces are
recomputed at step h / 2, and where some component differs by more than :data:`STEP_REL` (25%) of the larger of
the two, the input's force is set to 0 (the stencil does not resolve a force there: a jump within h gives twice
or none of the difference at h / 2; a smooth or kinked energy gives the same or a smaller one), until only
checked inputs decide the radius.  The check changes the metric's definition, and a uniform field's M_avg
(:func:`~cagekit.spatial.metric.hand_m_avg` without ``tol``) is not checked: a refined M_avg may be *below* the
uniform M_avg of its own round 0 (model_qf, cube 0.3, the test workspace: 0.0100 against 0.0145, one pose whose
whole radius of 0.375 came from jump inputs).  It costs 12 more evaluations per checked input.

**Measured not honest on 4-joint fingers.**  At an Allegro pose the refined radius (0.209 +- 0.004, "converged")
was exceeded by brute-force uniform grids with the same check (0.225 and 0.236 at 9 and 11 inputs per joint), and
more search (``explore=64``, ``top=6``, a start of 5 per actuator) raised it to 0.236-0.324: the search does not
find the deciding inputs of four-joint fingers and the window estimate does not see it (docs/design.md).  On
model_qf (2- and 3-joint fingers) the refined radius is within 1-2.3% above a 17-per-actuator grid (tested).

**What is not covered.**  The spatial engine's energies are up to ~1% of U_max from the reference solver
(tests/spatial) and no continuous polish verifies them here (the planar refinement's :mod:`cagekit.energy.polish`
has no spatial program yet), nor does the reference solver.  A pose that has not met its rule after ``max_rounds`` keeps the window estimate, which
for a radius still rising is not a bound (it is reported: ``converged``, ``n_unconverged``).  Hands with inputs
shared between fingers (the Model B's spread joints) are refined as one summand per group
(:class:`~cagekit.spatial.refine_pose.Summand`: inputs (v, the members' other actuators), force the members' sum),
whose set is the union over v of the sums, as :func:`~cagekit.spatial.minkowski.coupled_sets` forms it for a
uniform field.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from cagekit.metrics.adaptive import _changes
from cagekit.spatial.refine_pose import FACETS, STEP_REL, PoseRefiner6, resolved, summands

__all__ = ["RefinedObject", "refined_object", "PoseRefiner6", "resolved", "FACETS", "GROWTH", "WINDOW",
           "STEP_REL"]

#: The estimate: GROWTH x the largest change of the last WINDOW rounds (module docstring).
GROWTH = 2.0
WINDOW = 3


@dataclass(frozen=True, eq=False)
class RefinedObject:
    """M_avg of one spatial hand and one object, refined to ``tol`` (:func:`refined_object`).

    Attributes
    ----------
    object : str
    Q : int
        Workspace poses where the object does not intersect the palm (the normalisation).
    m_avg, m_avg_err : float
        Sum of the refined radii / Q, and its error estimate (sum of the per-pose estimates / Q).
    m_avg_uniform : float
        Round 0's M_avg (the uniform field of ``per_joint`` inputs per actuator).
    radius, radius_err : (P,) float
        Per workspace pose (flat, C order); NaN where undefined.
    rounds : (P,) int
        Rounds each pose was refined.
    converged : bool
        Every pose met its stopping rule within ``max_rounds``; ``n_unconverged`` those that did not.
    evaluations : int
        Engine evaluations of the refinement (input x stencil pose), beyond round 0's field.
    inputs : (P, m) int
        Inputs per summand (:func:`~cagekit.spatial.refine_pose.summands`: the shared-input groups, then the other
        fingers) at each pose at the end.
    seconds : float
    defined, reached, all_reach : int
        Poses clear of the palm and the open fingers; of those, some finger reaches; every finger reaches
        (:class:`~cagekit.spatial.field.SpatialField`).
    checked, jumps : int
        Inputs step-checked, and of those not resolved by the stencil (force set to 0; module docstring).
    undefined : int
        Inputs in contact whose exact force is not defined (force set to 0; :mod:`cagekit.spatial.envelope`).
    """

    object: str
    Q: int
    m_avg: float
    m_avg_err: float
    m_avg_uniform: float
    radius: np.ndarray = field(repr=False)
    radius_err: np.ndarray = field(repr=False)
    rounds: np.ndarray = field(repr=False)
    converged: bool = False
    n_unconverged: int = 0
    evaluations: int = 0
    inputs: np.ndarray = field(default=None, repr=False)
    tol: float = 0.0
    per_joint: int = 0
    seconds: float = 0.0
    defined: int = 0
    reached: int = 0
    all_reach: int = 0
    checked: int = 0
    jumps: int = 0
    undefined: int = 0

    def to_dict(self) -> dict:
        """JSON-ready summary (without the per-pose arrays)."""
        return {"object": self.object, "poses": self.Q, "M_avg": self.m_avg, "M_avg_err": self.m_avg_err,
                "M_avg_uniform": self.m_avg_uniform, "converged": self.converged,
                "unconverged_poses": self.n_unconverged, "tol": self.tol, "start_per_joint": self.per_joint,
                "engine_evaluations": self.evaluations, "checked_inputs": self.checked, "jump_inputs": self.jumps,
                "undefined_inputs": self.undefined, "seconds": round(self.seconds, 3)}


def refined_object(hand, solid, workspace, *, tol: float = 0.02, per_joint: int = 3, h: float = 0.025, sizes=None,
                   max_rounds: int = 16, min_rounds: int = WINDOW, floor: float = 0.1, facets: int = FACETS,
                   top: int = 2, explore: int = 8, max_level: int = 10, check: bool = True,
                   forces: str = "envelope", restarts: int | None = None, progress=None,
                   keep_refiners: list | None = None) -> RefinedObject:
    """M_avg of ``hand`` and ``solid`` over ``workspace``, refined per pose to ``tol`` (module docstring).

    Parameters
    ----------
    hand : SpatialHand
    solid : Solid
    workspace : Workspace
    tol : float
        Relative tolerance of each pose's radius (> 0).
    per_joint : int
        Round 0's uniform inputs per actuator (a tendon's input too), >= 2.
    h : float
        Translational stencil step (normalised length), as :func:`~cagekit.spatial.metric.hand_m_avg`.
    sizes : per-finger engine joint-grid sizes, optional (the engine's default).
    max_rounds, min_rounds, floor, facets, top, explore, max_level
        The refinement and its stopping rule (module docstring); ``max_level`` the finest lattice level
        (spacing h0 / 2**max_level).
    forces : "envelope" or "stencil"
        The inputs' forces (module docstring, "Exact forces"): exact at the pose (the default) or stencil
        differences with the step check (``check``; tendon-coupled fingers always).
    restarts : int, optional
        Further refinements from the nested finer start grids 2 per_joint - 1, ... (module docstring, "Restarts");
        default 1 with exact forces on every finger, else 0.
    progress : callable(done, total), optional
    keep_refiners : list, optional
        Each refined pose's :class:`PoseRefiner6` is appended to it (for checks).
    """
    from cagekit.errors import UserError
    from cagekit.spatial.field import compute_spatial_field
    from cagekit.spatial.minkowski import field_radii

    t0 = time.perf_counter()
    if not tol > 0:
        raise UserError(f"the tolerance must be > 0, got {tol!r}", source="--tol")
    if int(per_joint) != per_joint or per_joint < 2:
        raise UserError(f"inputs per actuator must be an integer >= 2, got {per_joint!r}", source="per_joint")
    fld = compute_spatial_field(hand, solid, workspace, per_joint=int(per_joint), tendon_inputs=int(per_joint), h=h,
                                sizes=sizes, independent=True)
    r0 = field_radii(fld)
    P = workspace.size
    ok = fld.palm_ok[:, 0]
    Q = int(ok.sum())
    valid = np.flatnonzero(fld.valid)
    grads = fld.finger_gradients
    live = [int(p) for p in valid if all(np.all(np.isfinite(g[:, p])) for g in grads)]
    mean0 = float(np.mean(r0[valid])) if len(valid) else 0.0
    opts = {"per_joint": int(per_joint), "sizes": sizes, "facets": int(facets), "top": int(top),
            "explore": int(explore), "max_level": int(max_level), "check": bool(check), "band": float(tol),
            "forces": str(forces)}
    exact = forces == "envelope" and all(getattr(f, "coupling", None) is None for f in hand.fingers)
    if restarts is None:
        restarts = 1 if exact else 0
    if restarts and not exact:
        raise UserError("restarts need exact forces on every finger (forces='envelope', no tendon-coupled finger)",
                        source="restarts")
    run = dict(tol=tol, live=live, fld=fld, P=P, mean0=mean0, max_rounds=max_rounds, min_rounds=min_rounds,
               floor=floor, hand=hand, progress=progress, keep_refiners=keep_refiners)
    r, err, rounds, inputs, bad, counts, r0 = _refine_all(r0, opts, **run)
    pj = int(per_joint)
    for _ in range(int(restarts)):  # the nested start grids (module docstring, "Restarts")
        pj = 2 * pj - 1
        r2, err2, rounds2, inputs2, bad2, counts2, _ = _refine_all(r0, dict(opts, per_joint=pj), **run)
        with np.errstate(invalid="ignore"):
            gap = np.abs(r2 - r)
            take = r2 > r
        r = np.where(take, r2, r)
        err = np.fmax(np.fmax(err, err2), gap)
        rounds = rounds + rounds2
        inputs = inputs + inputs2
        bad = bad | bad2 | (gap > tol * np.maximum(r, floor * mean0))
        counts = {key: counts[key] + counts2[key] for key in counts}
    m0 = float(np.nansum(r0[ok]) / Q) if Q else 0.0
    m = float(np.nansum(r[ok]) / Q) if Q else 0.0
    me = float(np.nansum(err[ok]) / Q) if Q else 0.0
    return RefinedObject(solid.spec, Q, m, me, m0, r, err, rounds, not bad.any(), int(bad.sum()), counts["evaluated"],
                         inputs, float(tol), int(per_joint), time.perf_counter() - t0, int(fld.defined[:, 0].sum()),
                         int(fld.valid.sum()), int(fld.all_reach.sum()), counts["checked"], counts["jumps"],
                         counts["undefined"])


def _refine_all(r0, opts, *, tol, live, fld, P, mean0, max_rounds, min_rounds, floor, hand, progress, keep_refiners):
    """The refinement of every live pose from one start (``opts["per_joint"]``): (radius, err, rounds, inputs, bad,
    counts, round-0 radii), arrays per workspace pose."""
    r0 = r0.copy()
    prs = {p: PoseRefiner6(fld, p, r0[p], opts) for p in live}
    for p, pr in prs.items():  # round 0 with the refinement's own forces (exact ones differ from the stencil's)
        r0[p] = pr.r[0]
    r, err = r0.copy(), np.where(np.isnan(r0), np.nan, 0.0)
    err[live] = np.inf  # until a pose's window of rounds is full (max_rounds < min_rounds: unknown)
    rounds = np.zeros(P, dtype=np.int64)
    inputs = np.tile(np.array([int(opts["per_joint"]) ** len(sm.lo) for sm in summands(hand)], dtype=np.int64),
                     (P, 1))
    counts = {"evaluated": 0, "checked": 0, "jumps": 0, "undefined": 0}
    bad = np.zeros(P, dtype=bool)
    bad[live] = True
    rates: list[float] = []
    total, done, k = len(live), 0, 0
    todo = list(live)
    while todo and k < max_rounds:
        k += 1
        before = sum(prs[p].r[-1] for p in todo)
        for p in todo:
            prs[p].refine()
        after = sum(prs[p].r[-1] for p in todo)
        rates.append(abs(after - before) / after if after > 0 else 0.0)
        pooled = max(rates[-WINDOW:]) if len(rates) >= min_rounds else np.inf
        still = []
        for p in todo:
            pr = prs[p]
            e = GROWTH * max(_changes(pr.r, WINDOW) if len(pr.r) > min_rounds else np.inf, pooled * pr.r[-1])
            r[p], err[p], rounds[p] = pr.r[-1], e, k
            inputs[p] = [len(s) for s in pr.sets]
            if e <= tol * max(pr.r[-1], floor * mean0) and not pr.incomplete:
                bad[p] = False
                done += 1
                if keep_refiners is None:  # a stopped pose's inputs are not needed again
                    for key in counts:
                        counts[key] += getattr(pr, key)
                    del prs[p]
            else:
                bad[p] = True
                still.append(p)
        todo = still
        if progress is not None:
            progress(done, total)
    for pr in prs.values():
        for key in counts:
            counts[key] += getattr(pr, key)
    if keep_refiners is not None:
        keep_refiners.extend(prs.values())
    return r, err, rounds, inputs, bad, counts, r0
