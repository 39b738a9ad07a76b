"""Compiled (Numba) cage-scaled force sets of a field's poses, the input of the caging-manipulability radius.

:func:`cage_points_kernel` visits every hand input; :func:`cage_points_product_kernel`, for hands whose
inputs are every pair of the fingers' set points, merges set points of equal finger state first (the
same hull).  Both write compacted sets for :func:`cagekit.metrics.kernels.batch_radius`.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from cagekit.metrics.strength import pose_strengths


@nb.njit(cache=True, parallel=True)
def cage_points_kernel(GA, GB, PA, PB, index, poses, q0, diameter, contain, tol, out, counts):
    """Cage-scaled force sets of the poses q0 .. q0 + len(out) - 1, compacted, for :func:`cagekit.metrics.kernels.batch_radius`.

    GA (SA, Q, d), GB (SB, Q, d): per-finger generalised forces; PA (SA, Q, na + 1, 2),
    PB (SB, Q, nb + 1, 2): displaced joint points; index (n, 2): hand input -> finger set points;
    poses (Q, 3).  At pose q the set is { s_i (GA[ia, q] + GB[ib, q]) } over the inputs i, with s_i
    the cage strength of the displaced configuration (PA[ia, q], PB[ib, q]) (:func:`pose_strengths`).
    Inputs of zero strength or zero force all give the origin, which is kept once: out[k, 0, :m] holds
    the m = counts[k, 0] distinct-by-construction points of pose q0 + k.  out is (chunk, 1, n + 1, d):
    the caller sizes the chunk so that no n x Q array is formed.
    """
    n = index.shape[0]
    d = GA.shape[2]
    for k in nb.prange(out.shape[0]):
        q = q0 + k
        s = np.empty(n)
        need = np.empty(n, dtype=np.bool_)
        for i in range(n):
            nz = False
            for c in range(d):
                if GA[index[i, 0], q, c] + GB[index[i, 1], q, c] != 0.0:
                    nz = True
            need[i] = nz
        pose_strengths(PA, PB, q, index, diameter, contain, poses[q, 0], poses[q, 1], tol, need, s)
        m = 0
        zero = False
        for i in range(n):
            if s[i] > 0.0:
                for c in range(d):
                    out[k, 0, m, c] = s[i] * (GA[index[i, 0], q, c] + GB[index[i, 1], q, c])
                m += 1
            else:
                zero = True
        if zero:
            for c in range(d):
                out[k, 0, m, c] = 0.0
            m += 1
        counts[k, 0] = m


# --- caging-manipulability of product hands: merged finger states ---------------------------------------
@nb.njit(cache=True)
def _same_state(G, P, q, a, b):
    for c in range(G.shape[2]):
        if G[a, q, c] != G[b, q, c]:
            return False
    for j in range(P.shape[2]):
        for c in range(2):
            if P[a, q, j, c] != P[b, q, j, c]:
                return False
    return True


@nb.njit(cache=True)
def finger_states(G, P, q, reps, zeros):
    """Split a finger's set points at pose q into zero-force ones and classes of equal non-zero states.

    G (S, Q, d) forces, P (S, Q, n + 1, 2) displaced joint points.  Two set points are in one class when
    their force and displaced points are equal (``==``, component by component; a distal joint blocked
    at the same contact for every set point past it gives such classes): they are interchangeable in
    every pair.  Fills ``reps[:nr]`` (the smallest set point of each class, ascending) and
    ``zeros[:nz]`` (the set points of zero force, ascending); returns (nr, nz).
    """
    S = G.shape[0]
    d = G.shape[2]
    key = np.empty(S)
    live = np.empty(S, dtype=np.int64)
    nl = 0
    nz = 0
    for k in range(S):
        zero = True
        for c in range(d):
            if G[k, q, c] != 0.0:
                zero = False
        if zero:
            zeros[nz] = k
            nz += 1
            continue
        # A sort key that equal states share (a sum of their components with fixed weights); states
        # with equal keys are then compared exactly, so collisions cost time, never correctness.
        h = 0.0
        w = 1.0
        for c in range(d):
            h += w * G[k, q, c]
            w *= 1.6180339887
        for j in range(P.shape[2]):
            for c in range(2):
                h += w * P[k, q, j, c]
                w *= 1.3247179572
        key[nl] = h
        live[nl] = k
        nl += 1
    order = np.argsort(key[:nl], kind="mergesort")
    nr = 0
    i = 0
    while i < nl:
        j = i
        while j < nl and key[order[j]] == key[order[i]]:
            j += 1
        first = nr
        for t in range(i, j):
            k = live[order[t]]
            new = True
            for r in range(first, nr):
                if _same_state(G, P, q, reps[r], k):
                    new = False
                    if k < reps[r]:
                        reps[r] = k
                    break
            if new:
                reps[nr] = k
                nr += 1
        i = j
    reps[:nr] = np.sort(reps[:nr])
    return nr, nz


@nb.njit(cache=True)
def _strongest_of_blocks(s, start, nrep, nzero, G, reps, q, out, m):
    """Append max_i s[start + r * nzero + i] * G[reps[r], q] for each class r (when positive) to out from
    row m: the strongest pair of the other finger's zero-force set points with each class.  Returns
    (m, whether some pair has zero strength, i.e. gives the origin)."""
    zero = False
    for r in range(nrep):
        best = 0.0
        for i in range(nzero):
            v = s[start + r * nzero + i]
            if v > best:
                best = v
            if v <= 0.0:
                zero = True
        if best > 0.0:
            for c in range(G.shape[2]):
                out[m, c] = best * G[reps[r], q, c]
            m += 1
    return m, zero


@nb.njit(cache=True, parallel=True)
def cage_points_product_kernel(GA, GB, PA, PB, poses, q0, diameter, contain, tol, out, counts):
    """:func:`cage_points_kernel` for a hand whose inputs are every pair of the fingers' set points,
    with the pairs reduced exactly before their cage strengths are computed.

    At pose q the set is { s_ab (GA[a, q] + GB[b, q]) } over all pairs (a, b).  Per finger the set
    points fall into zero-force ones and classes of equal states (:func:`finger_states`); a pair's
    point depends only on the two classes, so one pair per class pair is evaluated.  A zero-force set
    point a gives s_ab GB[b, q], a point on the segment from the origin to GB[b, q]: of those only the
    largest s_ab over the zero-force a matters (the others lie inside the hull whenever the origin is
    strictly inside, and the radius is 0 otherwise), so one point per class of the other finger is kept.
    The origin is kept once when any pair gives it (zero strength or zero force), as in
    :func:`cage_points_kernel`; the hull, hence the radius, is the same as with every pair.
    out (chunk, 1, SA * SB + 1, d), counts (chunk, 1).
    """
    SA = GA.shape[0]
    SB = GB.shape[0]
    d = GA.shape[2]
    for k in nb.prange(out.shape[0]):
        q = q0 + k
        repA = np.empty(SA, dtype=np.int64)
        zerA = np.empty(SA, dtype=np.int64)
        repB = np.empty(SB, dtype=np.int64)
        zerB = np.empty(SB, dtype=np.int64)
        nrA, nzA = finger_states(GA, PA, q, repA, zerA)
        nrB, nzB = finger_states(GB, PB, q, repB, zerB)
        n1 = nrA * nrB
        n2 = nzA * nrB
        n3 = nrA * nzB
        index = np.empty((n1 + n2 + n3, 2), dtype=np.int64)
        t = 0
        for i in range(nrA):
            for j in range(nrB):
                index[t, 0] = repA[i]
                index[t, 1] = repB[j]
                t += 1
        for j in range(nrB):  # grouped by B's class: the max over A's zero-force set points
            for i in range(nzA):
                index[t, 0] = zerA[i]
                index[t, 1] = repB[j]
                t += 1
        for i in range(nrA):
            for j in range(nzB):
                index[t, 0] = repA[i]
                index[t, 1] = zerB[j]
                t += 1
        s = np.empty(t)
        need = np.ones(t, dtype=np.bool_)
        pose_strengths(PA, PB, q, index, diameter, contain, poses[q, 0], poses[q, 1], tol, need, s)
        m = 0
        zero = nzA > 0 and nzB > 0
        for i in range(n1):
            a = index[i, 0]
            b = index[i, 1]
            nonzero = False
            for c in range(d):
                if GA[a, q, c] + GB[b, q, c] != 0.0:
                    nonzero = True
            if s[i] > 0.0 and nonzero:
                for c in range(d):
                    out[k, 0, m, c] = s[i] * (GA[a, q, c] + GB[b, q, c])
                m += 1
            else:
                zero = True
        m, zb = _strongest_of_blocks(s, n1, nrB, nzA, GB, repB, q, out[k, 0], m)
        m, za = _strongest_of_blocks(s, n1 + n2, nrA, nzB, GA, repA, q, out[k, 0], m)
        if zero or zb or za:
            for c in range(d):
                out[k, 0, m, c] = 0.0
            m += 1
        counts[k, 0] = m
