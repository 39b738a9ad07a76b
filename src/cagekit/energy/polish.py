"""Continuous polish of the fast engine's answers: a local SLSQP solve of the reference program from the engine's
own configuration (the reference solver without its coarse global pass).

The fast engine's configurations lie on its joint grid refined by bisection along closing moves
(:mod:`cagekit.energy.engine`); near contact the continuous optimum can lie off that path, and the engine's
energy is then too high by up to ~0.3% of U_max (measured: 21 random RRP set points and poses at the study's
engine sizes, max 0.0028 U_max, against the reference solver).  A pose-to-pose difference of such an error is a
force error of several percent, and a search that maximises forces (:mod:`cagekit.metrics.adaptive`) finds and
keeps exactly those.  The polish maximises ``w . alpha`` over the reference program's feasible set (links clear
of the object, ``lo <= alpha <= theta``) by SLSQP from a few starts (:func:`_seeds`: the engine's alpha and the
engine's alpha with one joint moved to its set point, since the engine can settle in another contact basin than
the continuous optimum's; for fingers of two or more joints also :func:`_component_seeds`), and keeps a
result only when it is collision-free, joined to the engine's alpha or to the open configuration by a
collision-free straight motion (so still in the open component) and better; the energy is therefore never above the engine's, and where the engine found the right
basin it is the reference's to ~1e-13 U_max (measured, same samples: median |polish - reference| 5e-14 U_max,
max 0.0014 U_max where the engine's basin was not the reference's).  Each (set point, pose) is polished on its
own: the result depends on the engine's answer there, not on the other poses or set points polished with it.
"""

from __future__ import annotations

import numpy as np
from scipy import optimize

__all__ = ["polish_energy", "polished_finger_energy"]

#: Starts closer than this (rad or length units, max norm) to an earlier start are dropped.
SEED_GAP = 1e-3
#: The coarse component seeds (:func:`_component_seeds`): points per joint of the coarse grid by joint count (the
#: reference solver's is (721,), (181, 91), (61, 41, 41)), and the starts taken from it.  Two joints: (61, 41) since
#: session 13; on (31, 21) the polish missed a narrow basin the reference solver finds (RP-p0.250-d0.231-phi0.393
#: with the 0.55 square: the revolute joint yielding 0.036 rad instead of the prismatic one, 0.002 U_max lower;
#: tests/energy/test_polish.py), the one failing hand of the honesty check; the RR circle's recorded calls are
#: unchanged (to 5e-12 U_max) and cost 1.3x.
COARSE = {2: (61, 41), 3: (13, 11, 11)}
COARSE_STARTS = 3
#: A coarse seed whose value w . alpha lies more than this many coarse cells (sum_j w_j * step_j) below the best
#: found so far is not solved, nor are the (lower) ones after it.  Measured on the 2-joint circle's refinement
#: (RR-p0.500-d0.400, 12,571 coarse solves): solved, the seeds this skips (51%) would have raised the best by at
#: most 1.6e-8 cells (they return to the best's own optimum, to SLSQP's precision); at a margin of 5 cells none
#: would be skipped.
COARSE_MARGIN = 1.0
#: The local solver: "sqp", the compiled SQP (:mod:`cagekit.energy.local_sqp`, SLSQP where it does not converge),
#: or "slsqp", scipy's SLSQP alone (the baseline of benchmarks/bench_polish.py).
SOLVER = "sqp"


def polish_energy(finger, shape, poses, setpoints, energy, displaced, *, coarse: bool = True
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Polished energies and configurations of engine answers.

    Parameters
    ----------
    finger : Finger
        A fully actuated planar finger (tendon-coupled fingers have another program: a ``ValueError``).
    shape : Shape
    poses : (P, 3) float
        Object poses (x, y, beta).
    setpoints : (S, n) float
    energy, displaced : (S, P) and (S, P, n) float
        The engine's answers (:func:`cagekit.energy.fast.finger_energy`); NaN entries (invalid poses) and zero
        energies (no contact: already exact) are returned unchanged.
    coarse : bool
        For fingers of two or more joints, also start from the best cells of the open configuration's component on a
        coarse joint grid
        (:func:`_component_seeds`; the reference solver's global pass on a grid 6-30x coarser): the contact
        basins the engine's closing moves and their neighbours miss.  Default True.

    Returns
    -------
    energy, displaced : arrays of the input shapes, each energy at most the engine's.
    """
    from cagekit.energy.local_sqp import active_sets, max_linear
    from cagekit.energy.reference import _Problem

    if finger.coupling is not None:
        raise ValueError("polish_energy: tendon-coupled fingers are not polished (use the reference solver)")
    E = np.array(energy, dtype=float, copy=True)
    D = np.array(displaced, dtype=float, copy=True)
    engine_alpha = np.array(displaced, dtype=float, copy=True)
    lo, w, n = finger.lo, finger.weights, finger.n_joints
    poses = np.asarray(poses, dtype=float)
    probs = [None] * len(poses)
    cell = _coarse_cell(finger)
    masks = active_sets(n)
    for i in range(len(setpoints)):
        th = np.asarray(setpoints[i], dtype=float)
        bounds = [(lo[j], th[j]) for j in range(n)]
        box = None  # the coarse grid's sub-box below th, built at the first pose that needs it
        for p in range(len(poses)):
            if not (np.isfinite(E[i, p]) and E[i, p] > 0.0):
                continue
            if probs[p] is None:
                probs[p] = _Problem(finger, shape, poses[p])
            prob = probs[p]
            a0 = np.clip(engine_alpha[i, p], lo, th)
            if prob.gap(a0) < -1e-7:
                continue
            # one vector constraint (one gap pass per evaluation) with a forward-difference Jacobian: scipy's
            # approx_derivative machinery cost more than the gaps themselves
            cons = [{"type": "ineq", "fun": prob.gaps, "jac": lambda a, pr=prob, t=th: _gap_jacobian(pr, a, t)}]

            def solve(seed, in_component, best):
                x, status = (None, 1) if SOLVER != "sqp" else max_linear(
                    np.asarray(seed, dtype=float), w, lo, th, *_sqp_args(prob), 200, 1e-12, masks)
                if status == 2 and prob.gap(seed) < -1e-7:
                    # a start inside the object whose linearised way out lies beyond theta: SLSQP from such
                    # starts never gave a better admissible answer in the RR / RRP refinements' recorded calls
                    # (29,211 energies: without them none changed by more than 5.4e-13 U_max), at 2.8 ms each
                    return None
                if status != 0:  # SLSQP where the compiled SQP did not converge (and for SOLVER = "slsqp")
                    x = optimize.minimize(lambda a: -float(a @ w), seed, jac=lambda a: -w, method="SLSQP",
                                          bounds=bounds, constraints=cons,
                                          options={"ftol": 1e-12, "maxiter": 200}).x
                a = np.clip(x, lo, th)
                val = float(a @ w)
                # admissible: joined to the engine's alpha or the open configuration, or (a component seed) to its
                # seed, by a collision-free straight motion
                if val > best + 1e-15 and prob.gap(a) >= -1e-7 and (prob.path_free(a0, a) or prob.path_free(lo, a)
                                                                    or (in_component and prob.path_free(seed, a))):
                    return val, a
                return None

            best = float(a0 @ w)
            if n == 1:  # one joint: the contact below theta is a root of the gap, found exactly (no SLSQP)
                a = _first_contact(prob, a0, th)
                if a is not None and float(a @ w) > best + 1e-15:
                    best, D[i, p] = float(a @ w), a
                E[i, p] = min(E[i, p], max(0.0, float(w @ th) - best))
                continue
            starts = _seeds(a0, th)
            for seed in starts:
                if (got := solve(seed, False, best)) is not None:
                    best, D[i, p] = got
            if coarse:  # fingers of two or more joints (one joint returned above)
                if box is None:
                    box = _box(finger, th)
                for seed, value in _component_seeds(finger, shape, poses[p], th, starts, box):
                    if value < best - COARSE_MARGIN * cell:
                        break  # this seed and the lower ones after it (see COARSE_MARGIN)
                    if (got := solve(seed, True, best)) is not None:
                        best, D[i, p] = got
            E[i, p] = min(E[i, p], max(0.0, float(w @ th) - best))
    return E, D


def polished_finger_energy(finger, shape, poses, setpoints, *, sizes=None) -> tuple[np.ndarray, np.ndarray]:
    """The fast engine's answers (independent mode, joint-grid ``sizes``) of a fully actuated finger, polished:
    :func:`cagekit.energy.fast.finger_energy` then :func:`polish_energy`; (S, P) energies, (S, P, n) alphas."""
    from cagekit.energy.fast import finger_energy

    E, D = finger_energy(finger, shape, poses, setpoints, sizes=sizes, independent=True)
    return polish_energy(finger, shape, poses, setpoints, E, D)


def _first_contact(prob, a0, theta) -> np.ndarray | None:
    """One joint: the first configuration beyond the engine's ``a0`` (1-vector) toward ``theta`` at which the
    finger touches the object, to ~1e-14 rad by Brent's method on the gap, or ``theta`` when the motion there is
    free; None when ``a0`` is not strictly free or the result is not joined to ``a0`` by a free motion.

    This is the reference program's optimum in one dimension (the energy w (theta - alpha) falls as alpha rises,
    and the open component within [lo, theta] is the interval up to the first contact), which SLSQP found by
    about a hundred times more work (measured: the same energies to 1e-12 U_max, tests/energy/test_polish.py).
    The engine's alpha lies within one cell of its joint grid below the contact, so the bracket is found by
    doubling a step of 1e-3 of the joint range from ``a0``."""
    from scipy.optimize import brentq

    lo_a, th = float(a0[0]), float(theta[0])
    g = lambda x: prob.gap(np.array([x]))  # noqa: E731
    if g(lo_a) <= 0.0:
        return None  # already touching (the engine's bisection ends on the free side; nothing to gain)
    step = 1e-3 * max(th - lo_a, 1e-12)
    hi_a = lo_a
    while True:
        nxt = min(th, hi_a + step)
        if g(nxt) < 0.0:
            lo_a, hi_a = hi_a, nxt
            break
        if nxt >= th:
            a = np.array([th])
            return a if prob.path_free(a0, a) else None
        hi_a, step = nxt, 2.0 * step
    root = brentq(g, lo_a, hi_a, xtol=1e-15, rtol=4.0 * np.finfo(float).eps, maxiter=200)
    back = 1e-15 * max(1.0, abs(root))
    while g(root) < 0.0 and root - back > lo_a:  # step back to the free side of the root
        root, back = root - back, 2.0 * back
    a = np.array([root if g(root) >= 0.0 else lo_a])
    return a if prob.path_free(a0, a) else None


def _gap_jacobian(prob, a, theta) -> np.ndarray:
    """d gaps / d alpha (n, n) for SLSQP: the compiled SQP's own forward differences (backward at the upper bound
    theta; :func:`cagekit.energy.local_sqp.gap_jacobian`)."""
    from cagekit.energy.local_sqp import gap_jacobian

    return gap_jacobian(np.asarray(a, dtype=float), np.asarray(theta, dtype=float), *_sqp_args(prob))


def _sqp_args(prob) -> tuple:
    """(model, scene, ctx) of a planar reference problem for the compiled SQP's hooks (built once per problem)."""
    args = getattr(prob, "_sqp", None)
    if args is None:
        from cagekit.energy.planar import PlanarChain

        args = prob._sqp = (PlanarChain(*prob.k), prob.s, (prob.px, prob.py, prob.c, prob.sn, 0.0))
    return args


def _box(finger, theta) -> tuple:
    """The coarse axes through ``theta`` and their sub-box below it (``coarse_component.sub_box``), which depend on
    the set point only."""
    from cagekit.energy.coarse_component import sub_box
    from cagekit.energy.refprogram import coarse_axes_through

    n = finger.n_joints
    axes = coarse_axes_through(finger.lo, finger.hi, theta, COARSE.get(n, (9,) * n))
    return axes, sub_box(finger, axes, theta)


def _component_seeds(finger, shape, pose, theta, starts, box=None) -> list[tuple[np.ndarray, float]]:
    """Up to :data:`COARSE_STARTS` (start, value w . alpha) pairs, highest value first: the best cells of the open
    configuration's component among the free cells of a coarse grid inside [lo, theta]
    (:func:`cagekit.energy.reference.open_component`, the reference solver's global pass on this coarser grid, the
    set point inserted on each axis), spread 3 cells apart, each farther than :data:`SEED_GAP` from the other
    ``starts``."""
    from cagekit.energy.coarse_component import component_seed_cells

    n = finger.n_joints
    axes, sb = _box(finger, theta) if box is None else box
    sub, cells = component_seed_cells(finger, shape, pose, axes, theta, COARSE_STARTS, box=sb)
    if len(cells) == 0:
        return []
    U = np.asarray(starts, dtype=float).reshape(-1, n)
    out = []
    for c in cells:
        s = np.array([sub[j][c[j]] for j in range(n)])
        if len(U) == 0 or np.abs(U - s).max(axis=1).min() >= SEED_GAP:
            out.append((s, float(s @ finger.weights)))
    return out


def _coarse_cell(finger) -> float:
    """The value of one uniform coarse step in every joint, sum_j w_j * step_j (:data:`COARSE_MARGIN`'s unit)."""
    n = finger.n_joints
    steps = (finger.hi - finger.lo) / (np.asarray(COARSE.get(n, (9,) * n)) - 1)
    return float(np.abs(finger.weights) @ steps)


def _seeds(a0, theta):
    """SLSQP starts: the engine's alpha and the engine's alpha with each joint moved to its set point (a basin in
    which that joint stays at its command, the other joints yield).  (The same set point's engine alphas at the
    other stencil poses were starts too until the coarse component seeds existed; measured since, on the 2- and
    3-joint refinements' 29,503 polished pairs, they lowered 2 energies, by at most 5.5e-7 U_max, for 1.4x the
    time, and they made a pose's polish depend on which other poses were polished with it.)"""
    out = [a0]
    for j in range(len(a0)):
        if a0[j] < theta[j]:
            b = a0.copy()
            b[j] = theta[j]
            out.append(b)
    uniq = []
    for s in out:  # starts closer than SEED_GAP (max norm) to an earlier one end in the same optimum
        if not any(np.max(np.abs(s - u)) < SEED_GAP for u in uniq):
            uniq.append(s)
    return uniq
