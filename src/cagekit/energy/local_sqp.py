"""A compiled local SQP for the polish's program: maximise ``w . alpha`` subject to one gap constraint per link
(``gap_i(alpha) >= 0``) and ``lo <= alpha <= theta``, from a start (:mod:`cagekit.energy.polish`).

It does what the polish asked of scipy's SLSQP, without SLSQP's Python wrapper, which cost about five times the
solver and the gaps together (profiled on a 2-joint refinement: 76 s of SLSQP calls, 8 s of them in the solver
itself and 17 s in the gaps and their Jacobian):

* the gaps' Jacobian by forward differences, step sqrt(eps) max(1, |alpha_j|), backward at the upper bound (also
  the polish's SLSQP fallback's, :func:`gap_jacobian`);
* per iteration the quadratic subproblem ``min 1/2 d'Bd - w'd`` over the linearised gaps and the bounds, solved
  exactly by active sets of at most n constraints (n <= 3 joints here: at most 130 sets), each a small linear
  system, the previous iteration's first (the subproblem is strictly convex: the first KKT point is the answer); B a damped (Powell) BFGS approximation of the Lagrangian's Hessian, from the identity;
* a backtracking line search on the l1 merit ``-w . alpha + mu sum_i max(0, -gap_i)``.

A start inside the object gets subproblems that ask only part of the way out (the violated linearised gaps
relaxed by 1/2, then 9/10, then 99/100).  It returns a status: 0 converged, 1 iteration limit, 2 a
subproblem without solution even so (linearised gaps inconsistent with the bounds), 3 a failed line search.  The polish falls back to SLSQP unless the status is 0,
and checks every answer for admissibility itself, as it did SLSQP's.
"""

from __future__ import annotations

from functools import lru_cache

import numba as nb
import numpy as np

from cagekit.energy.hooks import link_gaps

__all__ = ["active_sets", "gap_jacobian", "max_linear", "multipliers", "linearise"]

_EPS_STEP = float(np.finfo(float).eps) ** 0.5


@nb.njit(cache=True)
def _jacobian(a, theta, g0, model, scene, ctx, J, b, gb):
    n = a.shape[0]
    for j in range(n):
        h = _EPS_STEP * max(1.0, abs(a[j]))
        if a[j] + h > theta[j]:
            h = -h
        for k in range(n):
            b[k] = a[k]
        b[j] += h
        link_gaps(b, model, scene, ctx, gb)
        for i in range(n):
            J[i, j] = (gb[i] - g0[i]) / h


@nb.njit(cache=True)
def gap_jacobian(a, theta, model, scene, ctx):
    """d gaps / d alpha (n, n) at ``a`` by the SQP's forward differences (backward at the upper bound ``theta``),
    for the polish's SLSQP fallback."""
    n = a.shape[0]
    g0 = np.empty(n)
    link_gaps(a, model, scene, ctx, g0)
    J = np.empty((n, n))
    _jacobian(a, theta, g0, model, scene, ctx, J, np.empty(n), np.empty(n))
    return J


@nb.njit(cache=True)
def _solve_small(M, r, out) -> bool:
    """Gaussian elimination with partial pivoting of the square system M x = r (both overwritten); False when
    (numerically) singular."""
    m = r.shape[0]
    scale = 0.0
    for i in range(m):
        for j in range(m):
            scale = max(scale, abs(M[i, j]))
    if scale == 0.0:
        return False
    for k in range(m):
        p = k
        for i in range(k + 1, m):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if abs(M[p, k]) <= 1e-13 * scale:
            return False
        if p != k:
            for j in range(m):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            r[k], r[p] = r[p], r[k]
        for i in range(k + 1, m):
            f = M[i, k] / M[k, k]
            for j in range(k, m):
                M[i, j] -= f * M[k, j]
            r[i] -= f * r[k]
    for i in range(m - 1, -1, -1):
        v = r[i]
        for j in range(i + 1, m):
            v -= M[i, j] * out[j]
        out[i] = v / M[i, i]
    return True


@nb.njit(cache=True)
def _kkt(mask, B, w, A, bvec, d, lam, idx, M, r, sol) -> bool:
    """The KKT point of the subproblem with the constraints of ``mask`` active, if it is one: d and lam set."""
    n = w.shape[0]
    m = bvec.shape[0]
    k = 0
    for i in range(m):
        if mask >> i & 1:
            if k == n:
                return False
            idx[k] = i
            k += 1
    size = n + k
    for i in range(size):
        for j in range(size):
            M[i, j] = 0.0
        r[i] = 0.0
    for i in range(n):
        for j in range(n):
            M[i, j] = B[i, j]
        r[i] = w[i]
    for t in range(k):
        for j in range(n):
            M[j, n + t] = -A[idx[t], j]  # B d - sum lam a = w
            M[n + t, j] = A[idx[t], j]
        r[n + t] = bvec[idx[t]]
    if not _solve_small(M[:size, :size], r[:size], sol[:size]):
        return False
    for t in range(k):
        if sol[n + t] < -1e-12:
            return False
    for i in range(m):
        v = 0.0
        for j in range(n):
            v += A[i, j] * sol[j]
        if v < bvec[i] - 1e-10 * (1.0 + abs(bvec[i])):
            return False
    for i in range(n):
        d[i] = sol[i]
    for i in range(m):
        lam[i] = 0.0
    for t in range(k):
        lam[idx[t]] = sol[n + t]
    return True


@nb.njit(cache=True)
def _qp(B, w, A, bvec, d, lam, prev, masks) -> int:
    """min 1/2 d'Bd - w'd s.t. A d >= bvec (rows: constraints), d (n,) and lam (m,) out: the active set's mask,
    or -1 when no active set of at most n constraints gives a KKT point.  B is positive definite, so a KKT
    point is the unique optimum: the first found is returned, trying the previous iteration's set ``prev``
    first, then ``masks`` in order (:func:`active_sets`)."""
    n = w.shape[0]
    m = bvec.shape[0]
    idx = np.empty(n, dtype=np.int64)
    M = np.empty((2 * n, 2 * n))
    r = np.empty(2 * n)
    sol = np.empty(2 * n)
    if prev >= 0 and _kkt(prev, B, w, A, bvec, d, lam, idx, M, r, sol):
        return prev
    for mask in masks:
        if mask != prev and _kkt(mask, B, w, A, bvec, d, lam, idx, M, r, sol):
            return mask
    return -1


@lru_cache(maxsize=None)
def active_sets(n: int) -> np.ndarray:
    """The subproblem's candidate active sets for n joints (3n constraints: n gaps, n lower and n upper bounds),
    as bit masks: at most n constraints, never both bounds of a joint, fewest first (the common answers).  Cached
    per n: the callers share one (read-only) array."""
    out = []
    for mask in range(1 << 3 * n):
        k = bin(mask).count("1")
        if k <= n and not any(mask >> (n + j) & 1 and mask >> (2 * n + j) & 1 for j in range(n)):
            out.append((k, mask))
    return np.array([m for _, m in sorted(out)], dtype=np.int64)


@nb.njit(cache=True)
def _violation(g) -> float:
    v = 0.0
    for i in range(g.shape[0]):
        if g[i] < 0.0:
            v -= g[i]
    return v


@nb.njit(cache=True)
def linearise(x, g, J, lo, theta, A, bvec):
    """The subproblem's constraints A d >= bvec at ``x`` (3n rows: the gaps ``g`` with Jacobian ``J``, then the lower
    and the upper bounds)."""
    n = x.shape[0]
    for i in range(n):
        for j in range(n):
            A[i, j] = J[i, j]
        bvec[i] = -g[i]
    for j in range(n):
        for t in range(n):
            A[n + j, t] = 0.0
            A[2 * n + j, t] = 0.0
        A[n + j, j] = 1.0
        bvec[n + j] = lo[j] - x[j]
        A[2 * n + j, j] = -1.0
        bvec[2 * n + j] = x[j] - theta[j]


@nb.njit(cache=True)
def multipliers(x, w, lo, theta, model, scene, ctx, masks, lam) -> float:
    """The KKT multipliers ``lam`` (3n,: gaps, lower, upper bounds) of the program at ``x``, from its subproblem there
    with B = I; returns the subproblem's step (max norm), ~0 at a KKT point (inf when no active set solves it)."""
    n = x.shape[0]
    g = np.empty(n)
    J = np.empty((n, n))
    link_gaps(x, model, scene, ctx, g)
    _jacobian(x, theta, g, model, scene, ctx, J, np.empty(n), np.empty(n))
    A = np.zeros((3 * n, n))
    bvec = np.empty(3 * n)
    linearise(x, g, J, lo, theta, A, bvec)
    d = np.empty(n)
    if _qp(np.eye(n), w, A, bvec, d, lam, -1, masks) < 0:
        return np.inf
    return np.max(np.abs(d))


@nb.njit(cache=True)
def max_linear(x0, w, lo, theta, model, scene, ctx, maxiter, ftol, masks):
    """The local maximiser of ``w . alpha`` over the gaps and the box from ``x0`` (module docstring) for any model
    with a :func:`cagekit.energy.hooks.link_gaps` hook, ``masks`` the subproblem's active sets
    (:func:`active_sets`): (alpha (n,), status)."""
    n = x0.shape[0]
    m = 3 * n
    x = np.empty(n)
    for j in range(n):
        x[j] = min(max(x0[j], lo[j]), theta[j])
    g = np.empty(n)
    gn = np.empty(n)
    J = np.empty((n, n))
    Jn = np.empty((n, n))
    b = np.empty(n)
    gb = np.empty(n)
    B = np.eye(n)
    A = np.zeros((m, n))
    bvec = np.empty(m)
    d = np.empty(n)
    lam = np.zeros(m)
    xn = np.empty(n)
    mu = 0.0
    active = -1
    link_gaps(x, model, scene, ctx, g)
    _jacobian(x, theta, g, model, scene, ctx, J, b, gb)
    for it in range(maxiter):
        linearise(x, g, J, lo, theta, A, bvec)
        active = _qp(B, w, A, bvec, d, lam, active, masks)
        for rho in (0.5, 0.9, 0.99):
            if active >= 0:
                break
            # infeasible linearisation (a start inside the object): ask only part of the way out this step
            for i in range(n):
                if g[i] < 0.0:
                    bvec[i] = -(1.0 - rho) * g[i]
            active = _qp(B, w, A, bvec, d, lam, -1, masks)
        if active < 0:
            return x, 2
        dn = 0.0
        for j in range(n):
            dn = max(dn, abs(d[j]))
        if dn <= 1e-11 * (1.0 + np.max(np.abs(x))) and _violation(g) <= 1e-12:
            return x, 0
        for i in range(n):
            mu = max(mu, 1.5 * abs(lam[i]))
        f0 = 0.0
        wd = 0.0
        for j in range(n):
            f0 -= w[j] * x[j]
            wd -= w[j] * d[j]
        phi0 = f0 + mu * _violation(g)
        slope = wd - mu * _violation(g)
        t = 1.0
        accepted = False
        for _ in range(40):
            for j in range(n):
                xn[j] = min(max(x[j] + t * d[j], lo[j]), theta[j])
            link_gaps(xn, model, scene, ctx, gn)
            fn = 0.0
            for j in range(n):
                fn -= w[j] * xn[j]
            if fn + mu * _violation(gn) <= phi0 + 0.1 * t * min(slope, 0.0) + 1e-15 * (1.0 + abs(phi0)):
                accepted = True
                break
            t *= 0.5
        if not accepted:
            return x, 3
        _jacobian(xn, theta, gn, model, scene, ctx, Jn, b, gb)
        # damped BFGS on the Lagrangian's Hessian (the objective is linear: only the constraints' curvature)
        sv = np.empty(n)
        yv = np.zeros(n)
        for j in range(n):
            sv[j] = xn[j] - x[j]
        for i in range(n):
            for j in range(n):
                yv[j] -= lam[i] * (Jn[i, j] - J[i, j])
        Bs = B @ sv
        sBs = sv @ Bs
        sy = sv @ yv
        # below 1e-8 the finite-difference Jacobians' noise is the curvature: no update (it made B singular)
        if sBs > 1e-300 and np.max(np.abs(sv)) > 1e-8:
            if sy < 0.2 * sBs:
                th = 0.8 * sBs / (sBs - sy)
                for j in range(n):
                    yv[j] = th * yv[j] + (1.0 - th) * Bs[j]
                sy = sv @ yv
            if sy > 1e-300:
                for i in range(n):
                    for j in range(n):
                        B[i, j] += yv[i] * yv[j] / sy - Bs[i] * Bs[j] / sBs
        step = 0.0
        for j in range(n):
            step = max(step, abs(xn[j] - x[j]))
        fchange = abs(fn - f0)
        for j in range(n):
            x[j] = xn[j]
        for i in range(n):
            g[i] = gn[i]
            for j in range(n):
                J[i, j] = Jn[i, j]
        if _violation(g) <= 1e-12 and (fchange <= ftol * (1.0 + abs(fn)) or step <= 1e-15):
            return x, 0
    return x, 1
