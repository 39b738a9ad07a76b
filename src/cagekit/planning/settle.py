"""The settle-graph search (Numba): best-first search over positions simulated with the library's
model, and the rollout of a plan (:mod:`cagekit.planning.planner` describes the search).

Positions are (x, y) in the library's grid units; ``w`` (n_inputs, nx, ny, 2) are the maps'
forces; one simulated input is one :func:`cagekit.planning.interp.descend` (Numba ``_descend``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from cagekit.planning.interp import REST, TRAVEL, _descend, _nearest

__all__ = ["node_at", "settle_search", "rollout"]


@nb.njit(cache=True)
def node_at(node_of, x, y, px, py):
    """Node of the grid cell nearest to (px, py) (-1: not a node)."""
    return node_of[_nearest(x, px), _nearest(y, py)]


# --- a binary min-heap of (f, seq) keys over three parallel arrays ------------------------------------
@nb.njit(cache=True)
def _before(hf, hs, a, b):
    """Entry ``a`` comes before ``b``: smaller f, or equal f and earlier seq."""
    return hf[a] < hf[b] or (hf[a] == hf[b] and hs[a] < hs[b])


@nb.njit(cache=True)
def _swap(hf, hs, hp, a, b):
    hf[a], hf[b] = hf[b], hf[a]
    hs[a], hs[b] = hs[b], hs[a]
    hp[a], hp[b] = hp[b], hp[a]


@nb.njit(cache=True)
def _heap_push(hf, hs, hp, size, f, seq, payload):
    """Push (f, seq) -> payload index on a binary min-heap; returns the new size."""
    k = size
    hf[k] = f
    hs[k] = seq
    hp[k] = payload
    while k > 0:
        par = (k - 1) // 2
        if _before(hf, hs, par, k):
            break
        _swap(hf, hs, hp, par, k)
        k = par
    return size + 1


@nb.njit(cache=True)
def _heap_pop(hf, hs, hp, size):
    """Pop the minimum; returns (payload, new size)."""
    top = hp[0]
    size -= 1
    hf[0] = hf[size]
    hs[0] = hs[size]
    hp[0] = hp[size]
    k = 0
    while True:
        a = 2 * k + 1
        if a >= size:
            break
        b = a + 1
        c = a
        if b < size and _before(hf, hs, b, a):
            c = b
        if _before(hf, hs, k, c):
            break
        _swap(hf, hs, hp, k, c)
        k = c
    return top, size


# --- the search --------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _rank(depth, cost, weight):
    """Search priority: steps so far plus ``weight`` x cost-to-go; among equals, the deeper first
    (it is nearer the goal by the cost-to-go)."""
    return depth + weight * cost - 1e-6 * depth


@nb.njit(cache=True)
def settle_search(w, x, y, min_force, step0, step_min, max_travel, node_of, out_ptr, e_dst, e_lab, cost,
                  root_lab, root_dst, ox, oy, gx, gy, eta, budget, weight, sx, sy, s_parent, s_label, s_depth,
                  p_state, p_label, p_child, p_depth, hf, hs, hp, closed, lab_seen):
    """Best-first search over simulated positions (:mod:`cagekit.planning.planner`, Settle edges).

    Returns (goal state, n_states, descents, best first state): the state index within ``eta``
    of the goal (-1: none), how many states were stored, the descents made, and the first-step
    state of lowest cost-to-go (-1: none) for a best-effort move.
    """
    for v in range(closed.shape[0]):
        closed[v] = False
    sx[0] = ox
    sy[0] = oy
    s_parent[0] = -1
    s_label[0] = -1
    s_depth[0] = 0
    n_states = 1
    u0 = node_at(node_of, x, y, ox, oy)
    if u0 >= 0:
        closed[u0] = True
    size = 0
    seq = 0
    n_prop = 0
    for r in range(root_lab.shape[0]):
        c = cost[root_dst[r]]
        if c == np.inf:
            continue
        p_state[n_prop] = 0
        p_label[n_prop] = root_lab[r]
        p_child[n_prop] = -1
        p_depth[n_prop] = 1
        size = _heap_push(hf, hs, hp, size, _rank(1, c, weight), seq, n_prop)
        seq += 1
        n_prop += 1
    descents = 0
    best = -1
    best_cost = np.inf
    best_d = np.inf
    cap = hf.shape[0]
    while size > 0:
        k, size = _heap_pop(hf, hs, hp, size)
        st = p_state[k]
        d = p_depth[k]
        child = p_child[k]
        if child >= 0:
            # Expand a simulated position: try the inputs of its node's edges.
            u = node_at(node_of, x, y, sx[child], sy[child])
            for e in range(out_ptr[u], out_ptr[u + 1]):
                c = cost[e_dst[e]]
                if c == np.inf or n_prop >= cap:
                    continue
                p_state[n_prop] = child
                p_label[n_prop] = e_lab[e]
                p_child[n_prop] = -1
                p_depth[n_prop] = d + 1
                size = _heap_push(hf, hs, hp, size, _rank(d + 1, c, weight), seq, n_prop)
                seq += 1
                n_prop += 1
            continue
        if descents >= budget or n_states >= sx.shape[0]:
            break
        lab = p_label[k]
        if st == 0:
            if lab_seen[lab]:
                continue
            lab_seen[lab] = True
        qx, qy, _, status = _descend(w, lab, x, y, sx[st], sy[st], min_force, step0, step_min, 100000,
                                     max_travel)
        descents += 1
        if status != REST and status != TRAVEL:
            continue
        if qx == sx[st] and qy == sy[st]:
            continue
        j = n_states
        sx[j] = qx
        sy[j] = qy
        s_parent[j] = st
        s_label[j] = lab
        s_depth[j] = d
        n_states += 1
        if math.hypot(qx - gx, qy - gy) <= eta:
            return j, n_states, descents, best
        v = node_at(node_of, x, y, qx, qy)
        if v < 0 or cost[v] == np.inf:
            continue
        if d == 1:
            dg = math.hypot(qx - gx, qy - gy)
            if cost[v] < best_cost or (cost[v] == best_cost and dg < best_d):
                best, best_cost, best_d = j, cost[v], dg
        if closed[v] or n_prop >= cap:
            continue
        closed[v] = True
        p_state[n_prop] = st
        p_label[n_prop] = lab
        p_child[n_prop] = j
        p_depth[n_prop] = d
        size = _heap_push(hf, hs, hp, size, _rank(d, cost[v], weight), seq, n_prop)
        seq += 1
        n_prop += 1
    return -1, n_states, descents, best


@nb.njit(cache=True)
def rollout(w, x, y, min_force, step0, step_min, max_travel, ox, oy, labels, out):
    """Simulate ``labels`` in turn from (ox, oy); ``out`` (L, 2) gets each stop.  False when a
    step does not come to a stop (ejected, undefined)."""
    px, py = ox, oy
    for k in range(labels.shape[0]):
        px, py, _, status = _descend(w, labels[k], x, y, px, py, min_force, step0, step_min, 100000, max_travel)
        if status != REST and status != TRAVEL:
            return False
        out[k, 0] = px
        out[k, 1] = py
    return True

