"""Graph analyses: strongly connected components and summed shortest-path distances (docs: The model, Planning).

Within a strongly connected component every node can be reached from every other, so the object can
be moved between any two of its positions; the sizes and locations of the largest components say
how much of the workspace is truly manipulable.  The summed distance of a node is the total length,
in edges, of its shortest paths to all the nodes it can reach: small where the node is close to
everything, large where far regions take long detours.  Both use ``scipy.sparse.csgraph``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csgraph

from cagekit.planning.graph import EnergyGraph

__all__ = ["Components", "strong_components", "summed_distances", "component_distances", "graph_summary"]


@dataclass(frozen=True, eq=False)
class Components:
    """Strongly connected components, largest first.

    Attributes
    ----------
    labels : (N,) int
        Component of each node: 0 is the largest (ties: the one holding the lowest node id first).
    sizes : (C,) int
        Nodes per component, non-increasing.
    mean_x, mean_y : (C,) float
        Mean node position of each component.
    """

    labels: np.ndarray
    sizes: np.ndarray
    mean_x: np.ndarray
    mean_y: np.ndarray

    @property
    def count(self) -> int:
        return len(self.sizes)


def strong_components(graph: EnergyGraph) -> Components:
    """Strongly connected components of ``graph`` (every node is in exactly one; singletons too)."""
    if graph.n_nodes == 0:
        e = np.zeros(0)
        return Components(np.zeros(0, dtype=np.int64), e.astype(np.int64), e, e)
    n, raw = csgraph.connected_components(graph.adjacency, directed=True, connection="strong")
    sizes = np.bincount(raw, minlength=n)
    first = np.full(n, graph.n_nodes, dtype=np.int64)
    np.minimum.at(first, raw, np.arange(graph.n_nodes))
    order = np.lexsort((first, -sizes))            # by size descending, then by first node
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    labels = rank[raw]
    pos = graph.positions
    cnt = sizes[order]
    mx = np.bincount(labels, weights=pos[:, 0], minlength=n) / cnt
    my = np.bincount(labels, weights=pos[:, 1], minlength=n) / cnt
    return Components(labels, cnt.astype(np.int64), mx, my)


def summed_distances(graph: EnergyGraph, weight: str = "edges") -> tuple[np.ndarray, np.ndarray]:
    """For each node, the summed shortest-path distance to all the nodes it can reach.

    Parameters
    ----------
    weight : {"edges", "length"}
        Distance of a path: its number of edges (breadth-first search), or the summed Euclidean
        length of its edges (Dijkstra).

    Returns
    -------
    total : (N,) float
        Sum over the other nodes reachable from the node (unreachable ones are left out; see
        ``reached``).
    reached : (N,) int
        How many other nodes the node can reach.
    """
    if graph.n_nodes == 0:
        return np.zeros(0), np.zeros(0, dtype=np.int64)
    if weight == "edges":
        d = csgraph.shortest_path(graph.adjacency, method="D", directed=True, unweighted=True)
    elif weight == "length":
        a = graph.adjacency.copy().tocoo()
        p = graph.positions
        a.data = np.linalg.norm(p[a.row] - p[a.col], axis=1)
        d = csgraph.shortest_path(a.tocsr(), method="D", directed=True)
    else:
        raise ValueError(f"weight must be 'edges' or 'length', got {weight!r}")
    finite = np.isfinite(d)
    np.fill_diagonal(finite, False)
    total = np.where(finite, d, 0.0).sum(axis=1)
    return total, finite.sum(axis=1)


def component_distances(graph: EnergyGraph, components: Components | None = None, k: int = 0) -> tuple[np.ndarray,
                                                                                                   np.ndarray]:
    """Summed shortest-path edge distance of each node of strongly connected component ``k`` to the
    other nodes of that component, along edges inside it (every node of a component reaches every
    other, so these sums always compare; the dissertation's per-node summed distance, Fig. 3.4, on
    the part of the graph where it is defined).

    Returns
    -------
    nodes : (n_k,) int
        The component's node ids.
    total : (n_k,) float
    """
    comp = strong_components(graph) if components is None else components
    if graph.n_nodes == 0 or k >= comp.count:
        return np.zeros(0, dtype=np.int64), np.zeros(0)
    nodes = np.flatnonzero(comp.labels == k)
    sub = graph.adjacency[nodes][:, nodes]
    d = csgraph.shortest_path(sub, method="D", directed=True, unweighted=True)
    return nodes, d.sum(axis=1)


def graph_summary(graph: EnergyGraph) -> dict:
    """``{"nodes", "edges", "scc_sizes", "scc_mean_y"}`` (largest component first), as plain data."""
    c = strong_components(graph)
    return {"nodes": int(graph.n_nodes), "edges": int(graph.n_edges),
            "scc_sizes": [int(s) for s in c.sizes], "scc_mean_y": [float(v) for v in c.mean_y]}
