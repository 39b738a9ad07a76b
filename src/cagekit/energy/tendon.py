r"""Energy model and fast engine of tendon-driven, under-actuated planar fingers (docs: The model, The energy
forward model; Under-actuated fingers and passive caging).

**Derivation.**  A coupled finger (:class:`~cagekit.kinematics.model.Coupling`) has joint closings
x = (x_p, x_d) from its open stops, one tendon of excursion e(x) = r_p x_p + r_d x_d, torsion
springs Q(x) = k_p x_p^2 / 2 + k_d x_d^2 / 2 and one motor.  As in the documentation (The model, The energy forward model) the motor is
position controlled and back-drivable: commanded to reel in the tendon to the excursion
S = u e_max (u in [0, 1] the normalised input, e_max = r_p span_p + r_d span_d the full travel,
:func:`~cagekit.kinematics.tendon.tendon_range`), a load can push it back to a position a <= S,
and it then stores T (S - a) like a constant-torque spring, T = ``coupling.tension`` (tau K, the
largest tendon tension).  The tendon is inextensible but can go slack: the finger is at least as
closed as the reeled tendon allows, e(x) >= a.  For a fixed object the finger settles where

    U(x, a) = T (S - a) + Q(x),   a <= S,  a <= e(x)

is smallest over admissible x (within the joint stops, no link overlapping the object, in the
connected collision-free component of the open configuration: the definitions of the documentation (The model, The energy forward model)
and :mod:`cagekit.energy.cspace`).  For given x the best motor position is a = min(S, e(x)), so

    f_S(x) = T max(0, S - e(x)) + Q(x)

and U*(u, q) = min over admissible x of f_S(x) - min over the joint box of f_S.  The subtraction
makes the energy the work the *object* makes the hand store: zero when the finger reaches its
unobstructed rest without touching (docs: The model, The energy forward model), positive otherwise.

**Free swing is the unobstructed minimum.**  f_S is convex (a convex hinge of a linear function
plus a convex quadratic).  On the taut branch e = S, minimising Q gives, with multiplier lambda
(the tendon tension), k_p x_p = lambda r_p and k_d x_d = lambda r_d: the free-swing relation
x_d = (k_p r_d) / (k_d r_p) x_p of the documentation (The model, Under-actuated fingers and passive caging), with the stops entering as KKT bounds exactly
as in :mod:`cagekit.kinematics.tendon`.  It is the minimum as long as the tension needed does
not exceed T; otherwise the motor stalls where the springs balance T
(:func:`~cagekit.kinematics.tendon.unobstructed`, tested against a brute-force minimisation).
A blocked proximal link lets the tendon close the distal joint further (the finger wraps); the
object pushing the finger open back-drives the motor (energy T per unit of excursion lost) and
winds the springs.

*A caveat of the admissible set.*  Membership of the open component (docs: The model, The energy forward model) ignores the
order in which the joints close.  A fully actuated finger can choose that order; a tendon finger
cannot, so at high inputs a configuration that the free swing would only reach by passing through
the object, but that the component joins to the open one another way (the distal link curled
first, the finger passing under the object), counts as reachable.  This is the documented model, kept as
is; a history-dependent variant (following the minimum as u grows) would be a different model.

**Solvers.**  The admissible set does not depend on the input, so per pose the fast engine
(:func:`finger_energy`) labels the free joint grid and its open component once (a flood fill,
as :mod:`cagekit.energy.fast`, with the same ``free_grid`` hook of :mod:`cagekit.energy.planar`) and,
per input, (1) takes the exact unobstructed rest when it is admissible (energy 0), else (2) the
best component cell and (3) refines it continuously.  The minimum of a convex function over a
set that excludes its global minimiser lies on the set's boundary, i.e. at a contact or a stop;
the refinement alternates two one-dimensional searches: Brent's method over one joint, within the
free interval reached from the current configuration, with the other joint moved from the current
value toward its closed-form best value until it touches (regula falsi on the signed gap kernels).  Every
configuration it visits is joined to the grid cell by collision-free axis-aligned moves, so it stays
in the open component.  The reference (:func:`cagekit.energy.tendon_reference.solve_finger`) solves the
smooth program in (x, a) above directly with SLSQP, one non-penetration constraint per link, from the
best coarse cells of the labelled component (as :mod:`cagekit.energy.reference`).  Tests hold the two together.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.energy.closing import grid_strides, trivial_pose
from cagekit.energy.coupled_search import component, free_cells, keep_better, next_seed, path_free
from cagekit.energy.cspace import joint_grids
from cagekit.energy.hooks import borrow, config_free, pose_context
from cagekit.energy.planar import default_sizes, planar_chain
from cagekit.energy.tendon_search import line_min, tendon_f
from cagekit.kinematics.model import Finger
from cagekit.kinematics.tendon import tendon_range, unobstructed

__all__ = ["tendon_energy", "rest_energy", "finger_energy", "FAST_TOL"]

#: Stated accuracy of the fast engine against the reference solver, as a fraction of the finger's
#: U_max (largest difference over random poses and inputs of circles, squares and eggs; measured
#: about 3e-9, tests/underactuated/test_energy.py).
FAST_TOL = 1e-6


def tendon_energy(finger: Finger, alpha, u) -> np.ndarray:
    """f_S(x) = T max(0, S - e(x)) + Q(x) for configurations (..., 2) and inputs u (broadcast).

    The absolute potential (module docstring); U* subtracts :func:`rest_energy`.
    """
    cp = finger.coupling
    (rp, rd), (kp, kd) = cp.pulley_radii, cp.stiffness
    lo = finger.lo
    a = np.asarray(alpha, dtype=float)
    x1 = a[..., 0] - lo[0]
    x2 = a[..., 1] - lo[1]
    S = np.asarray(u, dtype=float) * tendon_range(finger)
    return cp.tension * np.maximum(0.0, S - rp * x1 - rd * x2) + 0.5 * kp * x1 ** 2 + 0.5 * kd * x2 ** 2


def rest_energy(finger: Finger, u) -> np.ndarray:
    """min over the joint box of f_S: the energy of the unobstructed rest at inputs ``u``."""
    return tendon_energy(finger, unobstructed(finger, u), u)


# --- compiled fast engine ----------------------------------------------------------------------------
@nb.njit(cache=True, parallel=True)
def _tendon_kernel(G, sizes, steps, lo, hi, coup, model, scene, poses, S_arr, rest, f_rest, iters, rounds, seeds,
                   energy, displaced):
    for p in nb.prange(poses.shape[0]):
        _tendon_pose(p, G, sizes, steps, lo, hi, coup, model, scene, poses, S_arr, rest, f_rest, iters, rounds, seeds,
                     energy, displaced)


@nb.njit(cache=True)
def _tendon_pose(p, G, sizes, steps, lo, hi, coup, model, scene, poses, S_arr, rest, f_rest, iters, rounds, seeds,
                 energy, displaced):
    """Every input at pose p (steps (1)-(3) of the module docstring)."""
    model = borrow(model)
    scene = borrow(scene)
    rp, rd, kp, kd, T = coup[0], coup[1], coup[2], coup[3], coup[4]
    n1 = sizes[0]
    n2 = sizes[1]
    total, strides = grid_strides(sizes)
    NS = S_arr.shape[0]
    ctx = pose_context(model, scene, poses[p])
    # The open finger overlaps (NaN), or the object is out of reach (every rest reached).
    if trivial_pose(p, lo, G, sizes, model, scene, ctx, rest, energy, displaced):
        return
    free, comp, queue = free_cells(G, sizes, total, model, scene, ctx)
    component(free, comp, queue, sizes, strides, np.empty(1, dtype=np.int64), 0)
    alpha = np.empty(2)
    cand = np.empty(2)
    work = np.empty(2)
    corner = np.empty(2)
    q = np.empty(2)
    vals = np.empty(total)
    seed = np.empty(max(seeds, 1), dtype=np.int64)
    for i in range(NS):
        S = S_arr[i]
        # (1) The unobstructed rest, when admissible, is the minimum (energy 0).
        k1 = min(max(int(math.floor((rest[i, 0] - lo[0]) / steps[0] + 1e-9)), 0), n1 - 1)
        k2 = min(max(int(math.floor((rest[i, 1] - lo[1]) / steps[1] + 1e-9)), 0), n2 - 1)
        reached = False
        if config_free(rest[i], model, scene, ctx):
            for m in range(4):
                q1 = min(k1 + (m & 1), n1 - 1)
                q2 = min(k2 + (m >> 1), n2 - 1)
                if comp[q1 * n2 + q2]:
                    corner[0] = G[0, q1]
                    corner[1] = G[1, q2]
                    if path_free(corner, rest[i], q, model, scene, ctx):
                        reached = True
                        break
        if reached:
            energy[i, p] = 0.0
            displaced[i, p, 0] = rest[i, 0]
            displaced[i, p, 1] = rest[i, 1]
            continue
        # (2) The best cells of the open component, a few grid steps apart (separate basins can
        # hold minima of nearly equal energy), each (3) refined along the contact boundary.
        for idx in range(total):
            if comp[idx]:
                vals[idx] = tendon_f(G[0, idx // n2] - lo[0], G[1, idx % n2] - lo[1], S, T, rp, rd, kp, kd)
            else:
                vals[idx] = np.inf
        best = np.inf
        # Refinement moves at most 1.5 cells per joint per round: a seed whose cell value exceeds
        # the best refined value by more than f can change over that reach cannot win.
        reach_f = rounds * 1.5 * ((T * rp + kp * (hi[0] - lo[0])) * steps[0]
                                  + (T * rd + kd * (hi[1] - lo[1])) * steps[1])
        for k in range(seeds):
            sv, arg = next_seed(vals, seed, k, sizes, strides)
            if arg < 0 or sv > best + reach_f:
                break
            seed[k] = arg
            cand[0] = G[0, arg // n2]
            cand[1] = G[1, arg % n2]
            fc = sv
            for _ in range(rounds):
                prev = fc
                fc = line_min(cand, 0, 1.5 * steps[0], 1.5 * steps[1], lo, hi, S, T, rp, rd, kp, kd, model, scene,
                              ctx, iters, work)
                fc = line_min(cand, 1, 1.5 * steps[1], 1.5 * steps[0], lo, hi, S, T, rp, rd, kp, kd, model, scene,
                              ctx, iters, work)
                if prev - fc < 1e-13:
                    break
            best = keep_better(fc, best, alpha, cand)
        energy[i, p] = max(best - f_rest[i], 0.0)
        displaced[i, p, 0] = alpha[0]
        displaced[i, p, 1] = alpha[1]


def _coupling_array(finger: Finger) -> np.ndarray:
    cp = finger.coupling
    return np.array([cp.pulley_radii[0], cp.pulley_radii[1], cp.stiffness[0], cp.stiffness[1], cp.tension])


def finger_energy(finger: Finger, shape, poses, setpoints, *, sizes=None, iters: int = 20, rounds: int = 3,
                  seeds: int = 3, independent: bool = False):
    """Energy and displaced configuration of a coupled finger for every (input, pose) pair.

    The fast engine of the module docstring; same contract as :func:`cagekit.energy.fast.finger_energy`.

    Parameters
    ----------
    finger : Finger
        A finger with a :class:`~cagekit.kinematics.model.Coupling`.
    shape : Shape
    poses : (P, 3) float
    setpoints : (S, 1) float
        Normalised tendon inputs u in [0, 1].
    sizes : (int, int), optional
        Joint-grid resolution (default that of :func:`cagekit.energy.fast.default_sizes`).
    iters : int
        Bisection steps of each contact search.
    rounds : int
        Alternations of the two one-dimensional refinements.
    seeds : int
        Refinement starts: the best component cells at least 3 grid steps apart.
    independent : bool
        Accepted for the contract of :func:`cagekit.energy.fast.finger_energy`; this engine is always
        independent of the batch: its joint grid is the uniform one of ``sizes`` (no input is inserted)
        and every input is solved on its own from the same per-pose component, so U*(u, q) is a function
        of u and q alone either way (tests/energy/test_setpoint_independence.py).

    Returns
    -------
    energy : (S, P) float
        U* (NaN where the open finger overlaps the object).
    displaced : (S, P, 2) float
    """
    if finger.coupling is None:
        raise ValueError("this finger is not coupled; use cagekit.energy.fast.finger_energy")
    poses = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, 3))
    u = np.asarray(setpoints, dtype=float).reshape(-1)
    sizes = default_sizes(finger) if sizes is None else tuple(int(v) for v in sizes)
    lo, hi = finger.lo, finger.hi
    G, sz = joint_grids(lo, hi, sizes)
    steps = (hi - lo) / (sz - 1)
    rest = np.ascontiguousarray(unobstructed(finger, u).reshape(-1, 2))
    f_rest = tendon_energy(finger, rest, u)
    S_arr = u * tendon_range(finger)
    energy = np.empty((len(u), len(poses)))
    displaced = np.empty((len(u), len(poses), 2))
    _tendon_kernel(G, sz, steps, lo, hi, _coupling_array(finger), planar_chain(finger), shape.kernel_arrays, poses,
                   S_arr, rest, f_rest, int(iters), int(rounds), int(seeds), energy, displaced)
    return energy, displaced
