"""Breadth-first searches over a graph's CSR adjacency (Numba): the shortest path of Algorithm 1
(gradient edges) and the cost-to-go of the settle search (:mod:`cagekit.planning.planner`).

Node ids are 0 .. N-1; ``indptr`` / ``indices`` are a ``scipy.sparse.csr_matrix``'s arrays as int64.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["bfs_path", "bfs_first_goal", "trace_path", "reverse_bfs"]


@nb.njit(cache=True)
def bfs_first_goal(indptr, indices, start, goals, parent, queue):
    """BFS from ``start``; returns the position in ``goals`` of the first goal (in goal order) that
    is reachable, or -1.  ``parent`` (N,) is filled (-2 = unvisited, -1 = the start)."""
    n = indptr.shape[0] - 1
    for v in range(n):
        parent[v] = -2
    parent[start] = -1
    head = 0
    tail = 1
    queue[0] = start
    first = goals[0]
    while head < tail:
        u = queue[head]
        head += 1
        if u == first:
            return 0  # the preferred goal candidate: no need to search further
        for k in range(indptr[u], indptr[u + 1]):
            v = indices[k]
            if parent[v] == -2:
                parent[v] = u
                queue[tail] = v
                tail += 1
    for g in range(goals.shape[0]):
        if parent[goals[g]] != -2:
            return g
    return -1


def bfs_path(adjacency, start: int, goals) -> tuple[np.ndarray | None, int]:
    """Shortest path (fewest edges) from ``start`` to the first reachable node of ``goals``.

    Parameters
    ----------
    adjacency : scipy.sparse.csr_matrix (N, N)
    start : int
    goals : sequence of int
        Goal candidates in order of preference.

    Returns
    -------
    path : (L,) int or None
        Node ids from ``start`` to the goal (``[start]`` when the start is a goal candidate).
    goal_rank : int
        Position of the reached goal in ``goals`` (-1 when none is reachable).
    """
    goals = np.asarray(goals, dtype=np.int64)
    n = adjacency.shape[0]
    parent = np.empty(n, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    r = bfs_first_goal(adjacency.indptr.astype(np.int64), adjacency.indices.astype(np.int64), int(start), goals,
                       parent, queue)
    if r < 0:
        return None, -1
    return trace_path(parent, int(goals[r])), r


def trace_path(parent: np.ndarray, v: int) -> np.ndarray:
    """(L,) int: the node path from the search's start to ``v``, read back through ``parent``."""
    out = [v]
    while parent[v] >= 0:
        v = int(parent[v])
        out.append(v)
    return np.array(out[::-1], dtype=np.int64)


@nb.njit(cache=True)
def reverse_bfs(indptr_t, indices_t, goals, dist, queue):
    """Fewest edges from every node to any of ``goals`` over the transposed adjacency: ``dist``
    (N,) float, inf where no goal is reachable."""
    n = indptr_t.shape[0] - 1
    for v in range(n):
        dist[v] = np.inf
    tail = 0
    for g in goals:
        if dist[g] == np.inf:
            dist[g] = 0.0
            queue[tail] = g
            tail += 1
    head = 0
    while head < tail:
        u = queue[head]
        head += 1
        for k in range(indptr_t[u], indptr_t[u + 1]):
            v = indices_t[k]
            if dist[v] == np.inf:
                dist[v] = dist[u] + 1.0
                queue[tail] = v
                tail += 1

