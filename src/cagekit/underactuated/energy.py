r"""Energy model of tendon-driven, under-actuated fingers (docs: The model, The energy forward model; Under-actuated fingers and passive caging).

**Derivation.**  A coupled finger (:class:`~cagekit.kinematics.model.Coupling`) has joint closings
x = (x_p, x_d) from its open stops, one tendon of excursion e(x) = r_p x_p + r_d x_d, torsion
springs Q(x) = k_p x_p^2 / 2 + k_d x_d^2 / 2 and one motor.  As in the documentation (The model, The energy forward model) the motor is
position controlled and back-drivable: commanded to reel in the tendon to the excursion
S = u e_max (u in [0, 1] the normalised input, e_max = r_p span_p + r_d span_d the full travel,
:func:`~cagekit.underactuated.tendon.tendon_range`), a load can push it back to a position a <= S,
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
as in :mod:`cagekit.underactuated.tendon`.  It is the minimum as long as the tension needed does
not exceed T; otherwise the motor stalls where the springs balance T
(:func:`~cagekit.underactuated.tendon.unobstructed`, tested against a brute-force minimisation).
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
as :mod:`cagekit.energy.fast`, with the same :func:`cagekit.energy.cspace.free_grid` kernel) and,
per input, (1) takes the exact unobstructed rest when it is admissible (energy 0), else (2) the
best component cell and (3) refines it continuously.  The minimum of a convex function over a
set that excludes its global minimiser lies on the set's boundary, i.e. at a contact or a stop;
the refinement alternates two one-dimensional searches: Brent's method over one joint, within the
free interval reached from the current configuration, with the other joint moved from the current
value toward its closed-form best value until it touches (regula falsi on the signed gap kernels).  Every
configuration it visits is joined to the grid cell by collision-free axis-aligned moves, so it stays
in the open component.  The reference (:func:`solve_finger`) solves the smooth program in (x, a)
above directly with SLSQP, one non-penetration constraint per link, from the best coarse cells of
the labelled component (as :mod:`cagekit.energy.reference`).  Tests hold the two together.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.constants import TOL_CONTACT
from cagekit.energy.cspace import config_free, config_gap, free_grid, joint_grids
from cagekit.kinematics.model import Finger
from cagekit.underactuated.tendon import tendon_range, unobstructed

__all__ = ["tendon_energy", "rest_energy", "finger_energy", "solve_finger", "FAST_TOL"]

_GOLDEN = 0.5 * (math.sqrt(5.0) - 1.0)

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
@nb.njit(cache=True, inline="always")
def _f(x1, x2, S, T, rp, rd, kp, kd):
    return T * max(0.0, S - rp * x1 - rd * x2) + 0.5 * kp * x1 * x1 + 0.5 * kd * x2 * x2


@nb.njit(cache=True, inline="always")
def _best_other(xo, S, T, r_this, r_other, k_this, span):
    """Closed-form minimiser of f over one joint's closing with the other fixed at xo (convex, 1-D)."""
    kink = (S - r_other * xo) / r_this
    if kink <= 0.0:
        v = 0.0
    else:
        v = min(T * r_this / k_this, kink)
    return min(max(v, 0.0), span)


@nb.njit(cache=True)
def _move(alpha, j, target, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s, iters):
    """Move alpha[j] toward ``target`` until first contact (alpha stays collision-free).

    Four sub-steps find the first blocked one; regula falsi (Illinois) on the signed gap then finds
    the contact to |gap| < 1e-11 (``iters`` iterations at most).
    """
    a0 = alpha[j]
    if target == a0:
        return
    g_prev = config_gap(alpha, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s)
    prev = a0
    blocked = np.nan
    g_blk = 0.0
    nsub = 4
    for i in range(1, nsub + 1):
        t = a0 + (target - a0) * i / nsub
        alpha[j] = t
        g = config_gap(alpha, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s)
        if g >= -TOL_CONTACT:
            prev = t
            g_prev = g
        else:
            blocked = t
            g_blk = g
            break
    if not math.isfinite(blocked):
        alpha[j] = target
        return
    # Root of the gap between prev (free) and blocked; keep the free end.
    fa = g_prev
    fb = g_blk
    xa = prev
    xb = blocked
    side = 0
    for _ in range(iters):
        m = xb - fb * (xb - xa) / (fb - fa)
        if not ((xa < m < xb) or (xb < m < xa)):
            m = 0.5 * (xa + xb)
        alpha[j] = m
        gm = config_gap(alpha, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s)
        if gm >= -TOL_CONTACT:
            xa = m
            fa = gm
            if side == -1:
                fb *= 0.5
            side = -1
            if gm < 1e-11:
                break
        else:
            xb = m
            fb = gm
            if side == 1:
                fa *= 0.5
            side = 1
        if abs(xb - xa) < 1e-13:
            break
    alpha[j] = xa


@nb.njit(cache=True)
def _phi(v, j, oc, reach, out, lo, hi, S, T, rp, rd, kp, kd, types, lengths, angles, base_r, sign, discs, verts,
         starts, px, py, c, s, iters):
    """f after setting joint j to v (other joint at oc) and moving the other joint toward its
    closed-form best value, at most ``reach`` (short moves cannot tunnel through the object), until
    contact; the configuration is left in ``out``."""
    o = 1 - j
    out[j] = v
    out[o] = oc
    if j == 0:
        xo = _best_other(v - lo[0], S, T, rd, rp, kd, hi[1] - lo[1]) + lo[1]
    else:
        xo = _best_other(v - lo[1], S, T, rp, rd, kp, hi[0] - lo[0]) + lo[0]
    xo = min(max(xo, oc - reach), oc + reach)
    _move(out, o, xo, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s, iters)
    return _f(out[0] - lo[0], out[1] - lo[1], S, T, rp, rd, kp, kd)


@nb.njit(cache=True)
def _line_min(alpha, j, radius, reach, lo, hi, S, T, rp, rd, kp, kd, types, lengths, angles, base_r, sign, discs,
              verts, starts, px, py, c, s, iters, work):
    """One refinement step: Brent's minimisation over joint j (within its free interval around
    alpha[j], at most ``radius`` away), the other joint moved toward its closed-form best value (at
    most ``reach``) until contact (:func:`_phi`).

    Updates ``alpha`` when that lowers f; returns f at alpha.
    """
    o = 1 - j
    x0 = alpha[j]
    oc = alpha[o]
    # The free interval of joint j along the current value of the other joint.
    work[0] = alpha[0]
    work[1] = alpha[1]
    _move(work, j, max(lo[j], x0 - radius), types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s,
          iters)
    a = work[j]
    work[j] = x0
    _move(work, j, min(hi[j], x0 + radius), types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s,
          iters)
    b = work[j]
    cand = work
    best = _f(alpha[0] - lo[0], alpha[1] - lo[1], S, T, rp, rd, kp, kd)
    # Brent's method (golden section with parabolic steps), started at x0.
    x = x0
    fx = _phi(x, j, oc, reach, cand, lo, hi, S, T, rp, rd, kp, kd, types, lengths, angles, base_r, sign, discs,
              verts, starts, px, py, c, s, iters)
    if fx < best:
        best = fx
        alpha[0] = cand[0]
        alpha[1] = cand[1]
    w = x
    v = x
    fw = fx
    fv = fx
    d = 0.0
    e = 0.0
    cg = 1.0 - _GOLDEN
    for _ in range(40):
        xm = 0.5 * (a + b)
        tol1 = 1e-8 + 1e-10 * abs(x)
        tol2 = 2.0 * tol1
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            break
        use_golden = True
        if abs(e) > tol1:
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            pp = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                pp = -pp
            q = abs(q)
            if abs(pp) < abs(0.5 * q * e) and pp > q * (a - x) and pp < q * (b - x):
                e = d
                d = pp / q
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = tol1 if xm >= x else -tol1
                use_golden = False
        if use_golden:
            e = (a - x) if x >= xm else (b - x)
            d = cg * e
        u = x + d if abs(d) >= tol1 else x + (tol1 if d > 0 else -tol1)
        fu = _phi(u, j, oc, reach, cand, lo, hi, S, T, rp, rd, kp, kd, types, lengths, angles, base_r, sign, discs,
                  verts, starts, px, py, c, s, iters)
        if fu < best:
            best = fu
            alpha[0] = cand[0]
            alpha[1] = cand[1]
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v = w
            fv = fw
            w = x
            fw = fx
            x = u
            fx = fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v = w
                fv = fw
                w = u
                fw = fu
            elif fu <= fv or v == x or v == w:
                v = u
                fv = fu
    return best


@nb.njit(cache=True)
def _path_free(a, b, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s):
    q = np.empty(2)
    for k in range(1, 9):
        t = k / 8.0
        q[0] = a[0] + t * (b[0] - a[0])
        q[1] = a[1] + t * (b[1] - a[1])
        if not config_free(q, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s):
            return False
    return True


@nb.njit(cache=True, parallel=True)
def _coupled_kernel(G, sizes, steps, lo, hi, coup, types, lengths, angles, base_r, sign, discs, verts, starts, poses,
                    S_arr, rest, f_rest, iters, rounds, seeds, energy, displaced):
    rp, rd, kp, kd, T = coup[0], coup[1], coup[2], coup[3], coup[4]
    n1 = sizes[0]
    n2 = sizes[1]
    total = n1 * n2
    P = poses.shape[0]
    NS = S_arr.shape[0]
    for p in nb.prange(P):
        px = poses[p, 0]
        py = poses[p, 1]
        c = math.cos(poses[p, 2])
        s = math.sin(poses[p, 2])
        if not config_free(lo, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s):
            for i in range(NS):
                energy[i, p] = np.nan
                displaced[i, p, 0] = np.nan
                displaced[i, p, 1] = np.nan
            continue
        free = np.empty(total, dtype=np.bool_)
        b0 = np.empty(total)
        b1 = np.empty(total)
        b2 = np.empty(total)
        b3 = np.empty(total)
        b4 = np.empty(total)
        b5 = np.empty(total)
        ok = np.empty(total, dtype=np.bool_)
        free_grid(G, sizes, types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s,
                  free, b0, b1, b2, b3, b4, b5, ok)
        comp = np.zeros(total, dtype=np.bool_)
        queue = np.empty(total, dtype=np.int64)
        head = 0
        tail = 0
        if free[0]:
            comp[0] = True
            queue[0] = 0
            tail = 1
        while head < tail:
            idx = queue[head]
            head += 1
            i1 = idx // n2
            i2 = idx % n2
            if i1 > 0 and free[idx - n2] and not comp[idx - n2]:
                comp[idx - n2] = True
                queue[tail] = idx - n2
                tail += 1
            if i1 < n1 - 1 and free[idx + n2] and not comp[idx + n2]:
                comp[idx + n2] = True
                queue[tail] = idx + n2
                tail += 1
            if i2 > 0 and free[idx - 1] and not comp[idx - 1]:
                comp[idx - 1] = True
                queue[tail] = idx - 1
                tail += 1
            if i2 < n2 - 1 and free[idx + 1] and not comp[idx + 1]:
                comp[idx + 1] = True
                queue[tail] = idx + 1
                tail += 1
        alpha = np.empty(2)
        cand = np.empty(2)
        work = np.empty(2)
        corner = np.empty(2)
        vals = np.empty(total)
        seed = np.empty(max(seeds, 1), dtype=np.int64)
        for i in range(NS):
            S = S_arr[i]
            # (1) The unobstructed rest, when admissible, is the minimum (energy 0).
            k1 = min(max(int(math.floor((rest[i, 0] - lo[0]) / steps[0] + 1e-9)), 0), n1 - 1)
            k2 = min(max(int(math.floor((rest[i, 1] - lo[1]) / steps[1] + 1e-9)), 0), n2 - 1)
            reached = False
            if config_free(rest[i], types, lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s):
                for m in range(4):
                    q1 = min(k1 + (m & 1), n1 - 1)
                    q2 = min(k2 + (m >> 1), n2 - 1)
                    if comp[q1 * n2 + q2]:
                        corner[0] = G[0, q1]
                        corner[1] = G[1, q2]
                        if _path_free(corner, rest[i], types, lengths, angles, base_r, sign, discs, verts, starts, px,
                                      py, c, s):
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
                    vals[idx] = _f(G[0, idx // n2] - lo[0], G[1, idx % n2] - lo[1], S, T, rp, rd, kp, kd)
                else:
                    vals[idx] = np.inf
            best = np.inf
            # Refinement moves at most 1.5 cells per joint per round: a seed whose cell value exceeds
            # the best refined value by more than f can change over that reach cannot win.
            reach_f = rounds * 1.5 * ((T * rp + kp * (hi[0] - lo[0])) * steps[0]
                                      + (T * rd + kd * (hi[1] - lo[1])) * steps[1])
            for k in range(seeds):
                sv = np.inf
                arg = -1
                for idx in range(total):
                    v = vals[idx]
                    if v < sv:
                        far = True
                        for q in range(k):
                            if abs(idx // n2 - seed[q] // n2) < 3 and abs(idx % n2 - seed[q] % n2) < 3:
                                far = False
                                break
                        if far:
                            sv = v
                            arg = idx
                if arg < 0 or sv > best + reach_f:
                    break
                seed[k] = arg
                cand[0] = G[0, arg // n2]
                cand[1] = G[1, arg % n2]
                fc = sv
                for _ in range(rounds):
                    prev = fc
                    fc = _line_min(cand, 0, 1.5 * steps[0], 1.5 * steps[1], lo, hi, S, T, rp, rd, kp, kd, types,
                                   lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s, iters, work)
                    fc = _line_min(cand, 1, 1.5 * steps[1], 1.5 * steps[0], lo, hi, S, T, rp, rd, kp, kd, types,
                                   lengths, angles, base_r, sign, discs, verts, starts, px, py, c, s, iters, work)
                    if prev - fc < 1e-13:
                        break
                if fc < best:
                    best = fc
                    alpha[0] = cand[0]
                    alpha[1] = cand[1]
            energy[i, p] = max(best - f_rest[i], 0.0)
            displaced[i, p, 0] = alpha[0]
            displaced[i, p, 1] = alpha[1]


def _coupling_array(finger: Finger) -> np.ndarray:
    cp = finger.coupling
    return np.array([cp.pulley_radii[0], cp.pulley_radii[1], cp.stiffness[0], cp.stiffness[1], cp.tension])


def finger_energy(finger: Finger, shape, poses, setpoints, *, sizes=None, iters: int = 20, rounds: int = 3,
                  seeds: int = 3):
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

    Returns
    -------
    energy : (S, P) float
        U* (NaN where the open finger overlaps the object).
    displaced : (S, P, 2) float
    """
    from cagekit.energy.fast import default_sizes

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
    _coupled_kernel(G, sz, steps, lo, hi, _coupling_array(finger), *finger.kernel_arrays(), *shape.kernel_arrays,
                    poses, S_arr, rest, f_rest, int(iters), int(rounds), int(seeds), energy, displaced)
    return energy, displaced


# --- reference solver ---------------------------------------------------------------------------------
def solve_finger(finger: Finger, shape, pose, setpoint, *, starts: int = 6):
    """Reference solution for one coupled finger, pose and input (module docstring).

    SLSQP on (x_p, x_d, a): minimise T (S - a) + Q(x) subject to a <= S, a <= e(x), the joint stops
    and one non-penetration constraint per link, from the best cells of the open component of a
    labelled coarse grid; an optimum counts only when collision-free and joined to its seed by a
    collision-free straight path.

    Returns
    -------
    cagekit.energy.reference.FingerSolution
    """
    from scipy import ndimage, optimize

    from cagekit.energy.cspace import free_mask, link_gaps
    from cagekit.energy.reference import FingerSolution, coarse_sizes

    cp = finger.coupling
    (rp, rd), (kp, kd) = cp.pulley_radii, cp.stiffness
    T = cp.tension
    u = float(np.asarray(setpoint, dtype=float).reshape(-1)[0])
    S = u * tendon_range(finger)
    lo, hi = finger.lo, finger.hi
    k = finger.kernel_arrays()
    sk = shape.kernel_arrays
    px, py = float(pose[0]), float(pose[1])
    cb, sb = math.cos(pose[2]), math.sin(pose[2])
    buf = np.empty(2)

    def gap(a):
        return config_gap(np.asarray(a, dtype=float), *k, *sk, px, py, cb, sb)

    def gaps(a):
        link_gaps(np.asarray(a, dtype=float), *k, *sk, px, py, cb, sb, buf)
        return buf.copy()

    def path_free(a, b, n=64):
        return all(gap(a + (b - a) * t) >= -TOL_CONTACT for t in np.linspace(0.0, 1.0, n))

    def f(x):
        return float(tendon_energy(finger, x, u))

    nan = np.full(2, np.nan)
    if gap(lo) < -TOL_CONTACT:
        return FingerSolution(False, math.nan, nan, False)
    rest = unobstructed(finger, u)
    f_rest = f(rest)
    free, G = free_mask(finger, shape, pose, coarse_sizes(finger))
    labels, _ = ndimage.label(free, structure=ndimage.generate_binary_structure(2, 1))
    comp = labels == labels[0, 0]
    grids = [G[j, : free.shape[j]] for j in range(2)]
    mesh = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1)
    if gap(rest) >= -TOL_CONTACT:
        i1 = np.clip(np.searchsorted(grids[0], rest[0]) - 1, 0, free.shape[0] - 1)
        i2 = np.clip(np.searchsorted(grids[1], rest[1]) - 1, 0, free.shape[1] - 1)
        for d1 in (0, 1):
            for d2 in (0, 1):
                q = (min(i1 + d1, free.shape[0] - 1), min(i2 + d2, free.shape[1] - 1))
                if comp[q] and path_free(mesh[q], rest):
                    return FingerSolution(True, 0.0, rest.copy(), False)
    cand = np.argwhere(comp)
    vals = tendon_energy(finger, mesh[tuple(cand.T)], u)
    order = np.argsort(vals, kind="stable")
    best_x = mesh[tuple(cand[order[0]])].copy()
    best_v = float(vals[order[0]])
    seeds: list[np.ndarray] = []
    for i in order:
        cc = cand[i]
        if all(np.max(np.abs(cc - s0)) >= 3 for s0 in seeds):
            seeds.append(cc)
        if len(seeds) >= starts:
            break
    ex = np.array([rp, rd, -1.0])
    cons = [{"type": "ineq", "fun": lambda z: float(ex[0] * (z[0] - lo[0]) + ex[1] * (z[1] - lo[1]) - z[2]),
             "jac": lambda z: ex.copy()}]
    cons += [{"type": "ineq", "fun": lambda z, j=j: gaps(z[:2])[j]} for j in range(2)]
    bounds = [(lo[0], hi[0]), (lo[1], hi[1]), (0.0, S)]

    def obj(z):
        x1, x2 = z[0] - lo[0], z[1] - lo[1]
        return T * (S - z[2]) + 0.5 * kp * x1 ** 2 + 0.5 * kd * x2 ** 2

    def jac(z):
        return np.array([kp * (z[0] - lo[0]), kd * (z[1] - lo[1]), -T])

    for cc in seeds:
        x0 = mesh[tuple(cc)]
        a0 = min(S, rp * (x0[0] - lo[0]) + rd * (x0[1] - lo[1]))
        res = optimize.minimize(obj, np.array([x0[0], x0[1], a0]), jac=jac, method="SLSQP", bounds=bounds,
                                constraints=cons, options={"ftol": 1e-13, "maxiter": 300})
        x = np.clip(res.x[:2], lo, hi)
        if gap(x) < -1e-7 or not path_free(x0, x):
            continue
        v = f(x)
        if v < best_v:
            best_v, best_x = v, x
    energy = max(0.0, best_v - f_rest)
    return FingerSolution(True, energy, best_x, energy > 0.0)
