"""The inputs of largest support along facet normals: where the adaptive refinements search next
(:mod:`cagekit.metrics.adaptive_pose`, :mod:`cagekit.spatial.refine_pose`).

Compiled, one pass per normal keeping the ``m`` best: NumPy's ``argpartition`` of the (N, k) supports was 31% of a
3-joint refinement with a square (profiled: 443 s of 1,444 s, N ~ 10^4-10^5 caging pairs, k = 16 normals, m = 3).
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["top_supporters"]


def top_supporters(F: np.ndarray, normals: np.ndarray, m: int) -> np.ndarray:
    """Indices (ascending) of the ``m`` non-zero rows of ``F`` (N, d) of largest support ``n . F`` for each normal
    (k, d), merged; ties go to the lower index.  Zero rows are never chosen (they tie at support 0 and say nothing
    about where to refine); with fewer than ``m`` non-zero rows, all of them."""
    F = np.ascontiguousarray(F, dtype=float)
    normals = np.ascontiguousarray(np.atleast_2d(normals), dtype=float)
    if F.shape[0] == 0 or m <= 0 or normals.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    return np.flatnonzero(_mark(F, normals, int(m)))


@nb.njit(cache=True)
def _mark(F, normals, m):
    N, d = F.shape
    live = np.zeros(N, dtype=np.bool_)
    nl = 0
    for i in range(N):
        for j in range(d):
            if F[i, j] != 0.0:
                live[i] = True
                nl += 1
                break
    mark = np.zeros(N, dtype=np.bool_)
    m = min(m, nl)
    if m == 0:
        return mark
    bv = np.empty(m)
    bi = np.empty(m, dtype=np.int64)
    for t in range(normals.shape[0]):
        cnt = 0
        for i in range(N):
            if not live[i]:
                continue
            s = 0.0
            for j in range(d):
                s += F[i, j] * normals[t, j]
            if cnt < m:
                p = cnt
                cnt += 1
            elif s > bv[m - 1]:
                p = m - 1
            else:
                continue
            while p > 0 and bv[p - 1] < s:  # insertion keeps the earlier of equal supports first
                bv[p] = bv[p - 1]
                bi[p] = bi[p - 1]
                p -= 1
            bv[p] = s
            bi[p] = i
        for q in range(m):
            mark[bi[q]] = True
    return mark
