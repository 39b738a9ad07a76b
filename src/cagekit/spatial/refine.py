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
   spread over the whole range (a scrambled Sobol' sequence, the search's global part).  New inputs get exact
   forces at the pose (below), or with ``forces="stencil"`` central differences on the pose's 13-point stencil
   (:func:`~cagekit.spatial.field.stencil_poses`, :func:`~cagekit.energy.gradients.gradient6`), exactly as a whole
   field of them would.
3. The error estimate and the stopping rule (**the estimate**): after round k >= ``min_rounds``,
   err = GROWTH x max(c_k, c_pool x r_k), c_k the pose's radius's total rise over the last WINDOW rounds, c_pool
   the summed relative changes over those rounds of the sum of the radii of the poses still refined; a pose
   stops when err <= tol x max(r, floor x mean_0), or after ``max_rounds`` (unconverged).
   M_avg_err = sum of the poses' errors / Q.  The planar rule (:mod:`cagekit.metrics.adaptive`) takes the
   largest single change instead of the total; on 4-joint fingers the lattice search climbs a ridge in many
   small steps (an Allegro pose, 0.3 cube, test pose 26: +0.001 to +0.04 per round over 25 rounds, from 1.00 to
   1.38), where the largest single change of 3 rounds stopped it 5% low, and 16 rounds (the cap until session
   15) did not reach the top.

**Exact forces (the default, ``forces="envelope"``).**  Each input's force is -grad U* at the pose itself, from the
contact multipliers of the engine's configuration polished to the continuous optimum (the envelope theorem,
:mod:`cagekit.spatial.envelope`; it equals the reference solver's central differences to 1e-5, tested), one engine
evaluation per input instead of the stencil's 13; round 0's uniform inputs get exact forces too, so round 0's
radius (``m_avg_uniform``) is that of the exact forces.  Every force is one the hand applies at the pose, so a
refined radius is a radius of a subset of the continuous force set: a lower bound of the continuous one, up to the
engine's contact basins (a local polish; :mod:`cagekit.spatial.envelope`).  An input whose polish fails (measured
2-4% of the Allegro's inputs in contact) gets force 0 (``undefined``), which can only lower the radius.

**Restarts.**  The local search climbs the branches its start grid touches: on model_qf (0.3 cube, test pose 14)
refinements from 3 and from 5 inputs per actuator stopped as "converged" at 0.163 and 0.231, the 3-start missing a
branch of finger 2 that pushes along -z (the uniform 33-per-actuator grid: 0.2415; tests/spatial/test_refine.py).
So with exact forces the refinement runs ``restarts`` more times (default 2) from the nested finer start grids
(2 per_joint - 1 per actuator: 3, then 5, then 9), keeps the radius of the union of the runs' inputs, and its error
estimate is the largest of: the last run's window estimate, what the last run added to the union, and the highest
upper end r + err any run reached less the union's radius (a run left unconverged still rising keeps its estimate
after a later run converges lower, in another basin); a pose whose estimate is above ``tol`` is unconverged.  This
detects a missed branch only when a finer start finds it.  Every restart runs at every live pose: until session 15
a pose restarted again only where the last restart had raised its radius by more than ``tol``, so an Allegro pose
(0.8 cube, test pose 30) whose 5-start found nothing new (0.152, as the 3-start) never got the 9-start, which
reaches 0.483 where the 17-grid gives 0.398 (the thumb's push along -z lies at joint 2's lower limit, in a window
0.5-0.8 of a 17-grid cell wide in two other joints; neither the lattice search nor the Sobol' points reach it
from the coarser starts).  Measured on the dissertation's
Allegro with the 0.8 cube (test pose 31): refined 0.2311 +- 0.0002, converged, in 20 s; uniform grids with exact
forces 0.160 (5 per joint), 0.203 (9), 0.2320 (17: 83,521 inputs per finger, 166 s). The refined radius is within
0.4% of the 17-grid's, which lies 0.0009 above it: 4.5 times the estimate, within the tolerance of 2%.

**Stencil forces (``forces="stencil"``; tendon-coupled fingers always) and energy jumps.**  U*(theta, q) of a
spatial finger is not continuous in q everywhere: where the object enters the sweep of a closing finger, the finger
stops behind it instead of at its set point, and U* jumps by up to a quarter of the finger's U_max between
neighbouring stencil poses (measured on the Allegro: 1% of the stencil differences above 0.14 U_f).  A central
difference across such a jump is no force the hand can apply at q, but it is a large vector, and a search for the
largest supports finds exactly those: without a check the refined M_avg of the Allegro on the test workspace rose
29-fold over round 0's in 16 rounds, and kept rising.  So with stencil forces every input that decides a radius
(the supporters within ``tol`` x r of the largest along the normals of the ``facets`` nearest facets,
:meth:`PoseRefiner6.check_deciding`) is **step-checked** each round: its forces are recomputed at step h / 2, and
where some component differs by more than :data:`STEP_REL` (25%) of the larger of the two, the input's force is
set to 0, until only checked inputs decide the radius.  The check changes the metric's definition, and a uniform
field's M_avg (:func:`~cagekit.spatial.metric.hand_m_avg` without ``tol``) is not checked.  With stencil forces the
estimate was measured not honest on 4-joint fingers (an Allegro pose: 0.209 +- 0.004 "converged", where uniform
grids gave 0.225-0.236 and more search 0.236-0.324; docs/design.md).

**What is not covered.**  The exact forces polish the engine's configuration locally: a contact basin the engine's
closing moves miss is not searched for (the planar polish's coarse component seeds are not ported), and the
path check is sampled.  A pose that has not met its rule after ``max_rounds`` keeps the window estimate, which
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

from cagekit.spatial.refine_pose import FACETS, STEP_REL, PoseRefiner6, resolved, summands

__all__ = ["RefinedObject", "refined_object", "PoseRefiner6", "resolved", "FACETS", "GROWTH", "WINDOW",
           "STEP_REL"]

#: The estimate: GROWTH x the radius's rise over the last WINDOW rounds (module docstring, "The estimate").
GROWTH = 2.0
WINDOW = 3
#: Rounds per start before a pose is left unconverged (module docstring, "The estimate").
MAX_ROUNDS = 32


def _rise(h, window: int) -> float:
    """The radius's total change, either way, over the last ``window`` rounds (inf before the window is full)."""
    d = np.abs(np.diff(np.asarray(h, dtype=float)[-(window + 1):]))
    return float(d.sum()) if len(d) == window else float("inf")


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
                   max_rounds: int = MAX_ROUNDS, min_rounds: int = WINDOW, floor: float = 0.1, facets: int = FACETS,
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
        At most this many further refinements from the nested finer start grids 2 per_joint - 1, ... (module
        docstring, "Restarts"), each at every live pose; default 2 with exact forces on every finger, else 0.
    progress : callable(done, total), optional
    keep_refiners : list, optional
        Each refined pose's :class:`PoseRefiner6` is appended to it (for checks).
    """
    from cagekit.errors import UserError
    from cagekit.spatial.field import compute_spatial_field
    from cagekit.spatial.minkowski import field_radii, minkowski_radius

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
        restarts = 2 if exact else 0
    if restarts and not exact:
        raise UserError("restarts need exact forces on every finger (forces='envelope', no tendon-coupled finger)",
                        source="restarts")
    run = dict(tol=tol, live=live, fld=fld, P=P, mean0=mean0, max_rounds=max_rounds, min_rounds=min_rounds,
               floor=floor, hand=hand, progress=progress, keep_refiners=keep_refiners)
    r, err, rounds, inputs, bad, counts, r0, union = _refine_all(r0, opts, **run)
    upper = r + err  # the largest radius any run's estimate allows (module docstring, "Restarts")
    pj = int(per_joint)
    for _ in range(int(restarts)):  # the nested start grids, at every live pose (module docstring, "Restarts")
        if not live:
            break
        pj = 2 * pj - 1
        r2, err2, rounds2, inputs2, bad2, counts2, _, sets2 = _refine_all(r0, dict(opts, per_joint=pj), **run)
        for p in live:  # the union of the runs' inputs, and what this run added to it
            union[p] = [np.vstack([a, b]) for a, b in zip(union[p], sets2[p])]
            ru = max(float(minkowski_radius(union[p], batch=int(facets))), float(r[p]))
            gap = ru - float(r[p])
            upper[p] = max(float(upper[p]), float(r2[p] + err2[p]))
            r[p], err[p] = ru, max(float(err2[p]), gap, float(upper[p]) - ru)
            bad[p] = bool(bad2[p]) or err[p] > tol * max(ru, floor * mean0)
        rounds = rounds + rounds2
        inputs = inputs + inputs2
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
    counts, round-0 radii), arrays per workspace pose, and each live pose's final forces per summand."""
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
    final: dict = {}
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
        pooled = sum(rates[-WINDOW:]) if len(rates) >= max(min_rounds, WINDOW) else np.inf
        still = []
        for p in todo:
            pr = prs[p]
            e = GROWTH * max(_rise(pr.r, WINDOW) if len(pr.r) > min_rounds else np.inf, pooled * pr.r[-1])
            r[p], err[p], rounds[p] = pr.r[-1], e, k
            inputs[p] = [len(s) for s in pr.sets]
            if e <= tol * max(pr.r[-1], floor * mean0) and not pr.incomplete:
                bad[p] = False
                done += 1
                if keep_refiners is None:  # a stopped pose's inputs are not needed again
                    for key in counts:
                        counts[key] += getattr(pr, key)
                    final[p] = [S.forces for S in pr.sets]
                    del prs[p]
            else:
                bad[p] = True
                still.append(p)
        todo = still
        if progress is not None:
            progress(done, total)
    for p, pr in prs.items():
        for key in counts:
            counts[key] += getattr(pr, key)
        final[p] = [S.forces for S in pr.sets]
    if keep_refiners is not None:
        keep_refiners.extend(prs.values())
    return r, err, rounds, inputs, bad, counts, r0, final
