"""Strongly connected components and summed distances on graphs with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from cagekit.planning.analysis import graph_summary, strong_components, summed_distances
from cagekit.planning.graph import EnergyGraph

from .synthetic import conveyor_library
from cagekit.planning.graph import build_graph


def make_graph(cells, edges):
    """An EnergyGraph on explicit grid cells (i, j) with spacing 1 and the given (src, dst) edges."""
    cells = np.asarray(cells, dtype=np.int64)
    nx, ny = cells[:, 0].max() + 1, cells[:, 1].max() + 1
    node_of = np.full((nx, ny), -1, dtype=np.int64)
    node_of[cells[:, 0], cells[:, 1]] = np.arange(len(cells))
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    return EnergyGraph(np.arange(nx, dtype=float), np.arange(ny, dtype=float), node_of, cells, e[:, 0], e[:, 1],
                       np.zeros(len(e), dtype=np.int64), 0.0, 1)


def test_components_sizes_order_and_locations():
    # Nodes 0-2: a directed 3-cycle at y = 0; nodes 3-4: a 2-cycle at y = 2; node 5 alone at y = 1,
    # fed by the 3-cycle.
    cells = [(0, 0), (1, 0), (2, 0), (0, 2), (1, 2), (2, 1)]
    edges = [(0, 1), (1, 2), (2, 0), (3, 4), (4, 3), (2, 5)]
    c = strong_components(make_graph(cells, edges))
    assert c.sizes.tolist() == [3, 2, 1]
    assert c.labels.tolist() == [0, 0, 0, 1, 1, 2]
    np.testing.assert_allclose(c.mean_y, [0.0, 2.0, 1.0])
    np.testing.assert_allclose(c.mean_x, [1.0, 0.5, 2.0])
    s = graph_summary(make_graph(cells, edges))
    assert s == {"nodes": 6, "edges": 6, "scc_sizes": [3, 2, 1], "scc_mean_y": [0.0, 2.0, 1.0]}
    assert list(s) == ["nodes", "edges", "scc_sizes", "scc_mean_y"]


def test_summed_distances_on_a_cycle_and_a_path():
    # Directed 4-cycle: from every node the others are 1, 2, 3 edges away.
    cyc = make_graph([(0, 0), (1, 0), (1, 1), (0, 1)], [(0, 1), (1, 2), (2, 3), (3, 0)])
    total, reached = summed_distances(cyc)
    assert total.tolist() == [6.0] * 4 and reached.tolist() == [3] * 4
    # Directed path 0 -> 1 -> 2 -> 3: node 0 sums 1 + 2 + 3, the last reaches nothing.
    path = make_graph([(0, 0), (1, 0), (2, 0), (3, 0)], [(0, 1), (1, 2), (2, 3)])
    total, reached = summed_distances(path)
    assert total.tolist() == [6.0, 3.0, 1.0, 0.0]
    assert reached.tolist() == [3, 2, 1, 0]
    # Euclidean edge lengths (unit spacing): the same on this straight path.
    lt, _ = summed_distances(path, weight="length")
    np.testing.assert_allclose(lt, [6.0, 3.0, 1.0, 0.0])


def test_parallel_edges_do_not_change_distances():
    g = make_graph([(0, 0), (1, 0)], [(0, 1), (0, 1), (1, 0)])
    assert g.n_edges == 3 and g.adjacency.nnz == 2
    total, _ = summed_distances(g)
    assert total.tolist() == [1.0, 1.0]
    assert strong_components(g).sizes.tolist() == [2]


def test_conveyor_graph_is_one_component():
    g = build_graph(conveyor_library(), edges="gradient")
    c = strong_components(g)
    assert c.sizes.tolist() == [g.n_nodes]
    total, reached = summed_distances(g)
    assert np.all(reached == g.n_nodes - 1)
    # On a 9 x 9 king's-move graph the centre is the best connected node.
    centre = g.node_of[4, 4]
    assert total[centre] == total.min()
    with pytest.raises(ValueError):
        summed_distances(g, weight="hops")


def test_component_distances_stay_inside_the_component():
    from cagekit.planning.analysis import component_distances

    # A directed 4-cycle (nodes 0-3) and node 4, which only receives an edge from node 0.
    g = make_graph([(0, 0), (1, 0), (1, 1), (0, 1), (2, 2)], [(0, 1), (1, 2), (2, 3), (3, 0), (0, 4)])
    nodes, total = component_distances(g)
    assert nodes.tolist() == [0, 1, 2, 3]
    assert total.tolist() == [6.0] * 4  # 1 + 2 + 3 inside the cycle; node 4 (reachable from 0) left out
    full, _ = summed_distances(g)
    assert full[0] == 7.0  # the whole-graph sum of node 0 includes node 4
    assert component_distances(g, k=1)[0].tolist() == [4]
