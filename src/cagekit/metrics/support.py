"""Compiled (Numba) support function of a Minkowski sum of point sets, the oracle of the radius kernels.

For sets S[k, :counts[k]] (S of shape (m, N, d), d = 2 or 3) the support point in direction u is the
sum over k of each set's point of largest u . p, so a sum of n_1 * ... * n_m points is never formed.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: Status of the radius kernels: converged, or gave up (the caller falls back to qhull).
OK = 0
FAIL = 1


@nb.njit(cache=True)
def support(S, counts, ux, uy, uz, out):
    """Support point of the Minkowski sum of the sets S[k, :counts[k]] in direction u, into ``out``."""
    d = S.shape[2]
    for c in range(d):
        out[c] = 0.0
    for k in range(S.shape[0]):
        best = -np.inf
        bi = 0
        if d == 2:
            for i in range(counts[k]):
                v = S[k, i, 0] * ux + S[k, i, 1] * uy
                if v > best:
                    best = v
                    bi = i
        else:
            for i in range(counts[k]):
                v = S[k, i, 0] * ux + S[k, i, 1] * uy + S[k, i, 2] * uz
                if v > best:
                    best = v
                    bi = i
        for c in range(d):
            out[c] += S[k, bi, c]


@nb.njit(cache=True)
def support_scale(S, counts):
    """Sum over the sets of the largest point norm: an upper bound of |h(u)|."""
    total = 0.0
    for k in range(S.shape[0]):
        m = 0.0
        for i in range(counts[k]):
            q = 0.0
            for c in range(S.shape[2]):
                q += S[k, i, c] * S[k, i, c]
            m = max(m, q)
        total += math.sqrt(m)
    return total
