"""The graphs of a library (docs: The model, Planning): gradient edges and settle edges.

Nodes are the grid positions of the reachable workspace: the library's valid poses (the object
overlaps neither the palm nor an open finger, and every finger can reach it).  Each (node, map)
gives at most one directed edge, labelled with the map's input.  Two edge models:

``gradient`` (the dissertation's graph, Algorithm 1)
    The edge goes to the neighbour the map's generalised force ``w = -grad U`` at the node points
    to: of the eight grid neighbours, the one whose direction makes the smallest angle with ``w``
    (the grid spacing is taken into account, so on a non-square grid the diagonals are not at 45
    degrees).  Forces too small to move the object give no edge, nor does a target that is not a
    node (outside the grid or outside the reachable workspace: that input would push the object
    out of the workspace).  The model assumes the object moves about one grid step per input.
``settle`` (the default)
    The edge goes to where the ``model`` plant, noise off, takes the object from the node: it
    follows the map's forces downhill until it rests (:func:`cagekit.planning.interp.descend`;
    or until it has moved ``step_length``, for a plant observed after a fixed path length), and
    the edge joins the node to the node of the grid cell where it stops; the exact stop position
    is kept with the edge (:attr:`EnergyGraph.rest`).  Dropped: inputs that do not move the
    object out of its cell (it stays put), that push it out through the outer edge of the grid
    (ejected), and that leave it on a grid cell that is not a node (out of the reachable
    workspace).  A settle edge can be many grid steps long: settling often carries the object far
    past the neighbour a gradient edge would name.  Construction runs one descent per (node, map)
    (Numba, in parallel), about a second for 100 maps over 40 x 25 positions; it is part of the
    graph's build time (``benchmarks/bench_planning.py`` reports it).

Why ``settle`` is the default: on real hand libraries a gradient edge rarely describes what the
plant does (with the plant that lets the object settle, Algorithm 1 reaches 2-6 % of the goals it
has a path to on builtin:t42f and the T42 example), while the settle graph, searched with the
model's own predictions (:mod:`cagekit.planning.planner`), reaches every goal it finds a plan for
when the noise is off (about half of random goals; README, section Planning).

**Threshold** (forces "too small to move the object").  A force below
``min_force = MIN_FORCE_FRACTION * U_max / L`` is ignored, with ``U_max`` the largest energy the
hand can store (:attr:`Hand.u_max`) and ``L`` the longest finger: 1 % of the force that releases
all of the hand's stored energy over one finger length.  The fields separate cleanly at this
level: a force is either exactly zero (no finger touches the object: the energy is flat) or, where
a finger presses, much larger (on the built-in T42-like hands with circles, under 1 % of the
non-zero forces are below the threshold and their median is 20 to 30 times it), so the exact value
matters little.  It is also the rest criterion of the ``model`` plant, so the plant and the graph
agree on when the object moves.  Pass ``min_force`` to use another value.

The graph is a multigraph: two maps that take the object from a node to the same node give two
edges.  :attr:`EnergyGraph.adjacency` is the ``scipy.sparse`` adjacency of distinct node pairs
(its values count the parallel edges), which the graph algorithms (``scipy.sparse.csgraph``) use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field as dc_field
from functools import cached_property

import numpy as np
from scipy import sparse

from cagekit.energy.field import EnergyField

__all__ = ["MIN_FORCE_FRACTION", "NEIGHBOURS", "EDGE_KINDS", "DEFAULT_EDGES", "EnergyGraph", "build_graph",
           "default_min_force", "graph_from_gradients", "settle_graph", "check_edges"]

#: Forces below this fraction of U_max / (finger length) do not move the object (module docstring).
MIN_FORCE_FRACTION = 0.01

#: Edge models (module docstring) and the default.
EDGE_KINDS = ("gradient", "settle")
DEFAULT_EDGES = "settle"

#: The eight grid-neighbour offsets (di, dj) an edge can take.
NEIGHBOURS = np.array([(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)], dtype=np.int64)


def check_edges(edges: str) -> str:
    """``edges`` if it names an edge model, else a UserError naming the choices."""
    if edges not in EDGE_KINDS:
        from cagekit.errors import UserError

        raise UserError(f"unknown edge model {edges!r}; allowed: {', '.join(EDGE_KINDS)}", source="--edges")
    return edges


def default_min_force(hand) -> float:
    """``MIN_FORCE_FRACTION * U_max / L`` for ``hand`` (see the module docstring)."""
    from cagekit.planning.library import finger_reach

    return MIN_FORCE_FRACTION * hand.u_max / finger_reach(hand)


@dataclass(frozen=True, eq=False)
class EnergyGraph:
    """Directed multigraph over grid positions, one edge per (node, map) that moves the object.

    Attributes
    ----------
    x, y : (nx,), (ny,) float
        The grid axes.
    node_of : (nx, ny) int
        Node id of each grid cell, -1 where the cell is not a node.
    cells : (N, 2) int
        Grid indices (i, j) of each node, in node-id order (C order over the grid).
    src, dst, label : (E,) int
        Edge tail and head node ids and the input (map) index of each edge.
    min_force : float
        The force threshold used.
    n_inputs : int
        Number of maps of the library.
    kind : {"gradient", "settle"}
        The edge model (module docstring).
    rest : (E, 2) float or None
        ``settle``: where the object stops, exactly, along each edge (from the tail node).
    step_length : float
        ``settle``: the longest path the object moves per input (inf: until it rests).
    dropped : dict
        ``settle``: how many (node, map) pairs gave no edge, by reason (``stays``, ``ejected``,
        ``leaves``: stops on a cell that is not a node, ``undefined``).
    """

    x: np.ndarray
    y: np.ndarray
    node_of: np.ndarray
    cells: np.ndarray
    src: np.ndarray
    dst: np.ndarray
    label: np.ndarray
    min_force: float
    n_inputs: int
    kind: str = "gradient"
    rest: np.ndarray | None = None
    step_length: float = math.inf
    dropped: dict = dc_field(default_factory=dict)

    def __repr__(self) -> str:
        step = "" if self.kind != "settle" else f", step_length={self.step_length:.4g}"
        return (f"EnergyGraph(kind={self.kind!r}, grid=({len(self.x)}, {len(self.y)}), n_nodes={self.n_nodes}, "
                f"n_edges={self.n_edges}, n_inputs={self.n_inputs}, min_force={self.min_force:.4g}{step})")

    @property
    def n_nodes(self) -> int:
        """Number of nodes (grid cells in the graph)."""
        return len(self.cells)

    @property
    def n_edges(self) -> int:
        """Number of edges."""
        return len(self.src)

    @cached_property
    def positions(self) -> np.ndarray:
        """(N, 2) node positions (x, y)."""
        return np.stack([self.x[self.cells[:, 0]], self.y[self.cells[:, 1]]], axis=-1)

    @cached_property
    def adjacency(self) -> sparse.csr_matrix:
        """(N, N) CSR adjacency of distinct node pairs; values count parallel edges."""
        n = self.n_nodes
        a = sparse.coo_matrix((np.ones(self.n_edges), (self.src, self.dst)), shape=(n, n)).tocsr()
        a.sum_duplicates()
        a.sort_indices()
        return a

    @cached_property
    def degree(self) -> np.ndarray:
        """(N,) int: distinct neighbours joined by an edge either way (in or out; at most 8)."""
        a = self.adjacency
        und = ((a + a.T) > 0).astype(np.int64)
        return np.asarray(und.sum(axis=1)).ravel()

    @cached_property
    def out_maps(self) -> np.ndarray:
        """(N,) int: number of maps that move the object away from each node."""
        return np.bincount(self.src, minlength=self.n_nodes)

    @cached_property
    def out_ptr(self) -> np.ndarray:
        """(N + 1,) int: the edges leaving node u are ``out_ptr[u]:out_ptr[u + 1]`` (edges are
        ordered by tail node)."""
        return np.concatenate([[0], np.cumsum(np.bincount(self.src, minlength=self.n_nodes))]).astype(np.int64)

    def edge_inputs(self, u: int, v: int) -> np.ndarray:
        """Input indices of the edges u -> v (empty when there is none)."""
        return np.sort(self.label[(self.src == u) & (self.dst == v)])

    def nearest_cell(self, p) -> tuple[int, int]:
        """Grid indices of the cell nearest to position ``p`` (x, y)."""
        return int(np.argmin(np.abs(self.x - p[0]))), int(np.argmin(np.abs(self.y - p[1])))


def _padded(c: np.ndarray) -> np.ndarray:
    # One virtual coordinate beyond each end, so that the direction to an out-of-grid neighbour is
    # defined (its edges are dropped anyway; this keeps the argmax over eight directions honest).
    if len(c) == 1:
        return np.array([c[0] - 1.0, c[0], c[0] + 1.0])
    return np.concatenate([[2 * c[0] - c[1]], c, [2 * c[-1] - c[-2]]])


def graph_from_gradients(w: np.ndarray, nodes: np.ndarray, x: np.ndarray, y: np.ndarray,
                         min_force: float) -> EnergyGraph:
    """Build the graph from per-map forces on a grid.

    Parameters
    ----------
    w : (n_inputs, nx, ny, 2) float
        Generalised forces (x, y components of -grad U) of each map; NaN where undefined.
    nodes : (nx, ny) bool
        Which grid cells are nodes.
    x, y : (nx,), (ny,) float
        Grid axes (increasing).
    min_force : float
        Forces with ``|w| < min_force`` (or NaN) give no edge.
    """
    w = np.asarray(w, dtype=float)
    nodes = np.asarray(nodes, dtype=bool)
    n_in, nx, ny = w.shape[:3]
    node_of = np.full((nx, ny), -1, dtype=np.int64)
    cells = np.argwhere(nodes)
    node_of[cells[:, 0], cells[:, 1]] = np.arange(len(cells))
    xp, yp = _padded(np.asarray(x, float)), _padded(np.asarray(y, float))
    ci, cj = cells[:, 0], cells[:, 1]
    # Unit directions (N, 8, 2) from each node to its eight neighbours.
    ni = ci[:, None] + NEIGHBOURS[None, :, 0]
    nj = cj[:, None] + NEIGHBOURS[None, :, 1]
    d = np.stack([xp[ni + 1] - xp[ci + 1][:, None], yp[nj + 1] - yp[cj + 1][:, None]], axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    g = w[:, ci, cj, :]                                              # (n_in, N, 2)
    mag = np.linalg.norm(g, axis=-1)
    with np.errstate(invalid="ignore"):
        moves = np.isfinite(mag) & (mag >= min_force)
    score = np.einsum("inc,nkc->ink", np.nan_to_num(g), d)            # |w| cos(angle), (n_in, N, 8)
    k = np.argmax(score, axis=-1)                                      # (n_in, N)
    ti = ni[np.arange(len(cells))[None, :], k]
    tj = nj[np.arange(len(cells))[None, :], k]
    inside = (ti >= 0) & (ti < nx) & (tj >= 0) & (tj < ny)
    target = np.full(k.shape, -1, dtype=np.int64)
    target[inside] = node_of[ti[inside], tj[inside]]
    keep = moves & (target >= 0)
    lab, src = np.nonzero(keep)
    # Edges ordered by tail node, then input.
    order = np.lexsort((lab, src))
    lab, src = lab[order], src[order]
    dst = target[lab, src]
    return EnergyGraph(np.asarray(x, float), np.asarray(y, float), node_of, cells, src.astype(np.int64),
                       dst.astype(np.int64), lab.astype(np.int64), float(min_force), int(n_in))


def _nearest_index(c: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Index of the grid coordinate in ``c`` (increasing) nearest to each value of ``v``."""
    k = np.clip(np.searchsorted(c, v), 1, len(c) - 1)
    return np.where(np.abs(c[k - 1] - v) <= np.abs(c[k] - v), k - 1, k)


def settle_graph(w: np.ndarray, nodes: np.ndarray, x: np.ndarray, y: np.ndarray, min_force: float, *,
                 step_length: float = math.inf) -> EnergyGraph:
    """The settle graph (module docstring) from per-map forces on a grid.

    Parameters
    ----------
    w : (n_inputs, nx, ny, 2) float
        Generalised forces of each map; NaN where undefined (walls of the descent).
    nodes : (nx, ny) bool
        Which grid cells are nodes.
    x, y : (nx,), (ny,) float
        Grid axes (increasing).
    min_force : float
        Rest threshold of the descent (the ``model`` plant's).
    step_length : float
        Longest path per input (default inf: until the object rests), as the plant's.
    """
    from cagekit.planning.interp import BOUNDARY, REST, TRAVEL, descend_many

    w = np.ascontiguousarray(w, dtype=float)
    nodes = np.asarray(nodes, dtype=bool)
    x, y = np.asarray(x, float), np.asarray(y, float)
    n_in, nx, ny = w.shape[:3]
    node_of = np.full((nx, ny), -1, dtype=np.int64)
    cells = np.argwhere(nodes)
    n = len(cells)
    node_of[cells[:, 0], cells[:, 1]] = np.arange(n)
    pos = np.stack([x[cells[:, 0]], y[cells[:, 1]]], axis=-1)
    # One descent per (node, map), node-major: row k is node k // n_in, map k % n_in.
    p, _, status = descend_many(w, x, y, np.repeat(pos, n_in, axis=0), np.tile(np.arange(n_in), n), min_force,
                                max_travel=step_length)
    src = np.repeat(np.arange(n), n_in)
    lab = np.tile(np.arange(n_in), n)
    target = node_of[_nearest_index(x, p[:, 0]), _nearest_index(y, p[:, 1])]
    stopped = (status == REST) | (status == TRAVEL)
    keep = stopped & (target >= 0) & (target != src)
    dropped = {"stays": int(np.sum(stopped & (target == src))), "ejected": int(np.sum(status == BOUNDARY)),
               "leaves": int(np.sum(stopped & (target < 0))), "undefined": int(np.sum(~stopped & (status != BOUNDARY)))}
    return EnergyGraph(x, y, node_of, cells, src[keep].astype(np.int64), target[keep].astype(np.int64),
                       lab[keep].astype(np.int64), float(min_force), int(n_in), "settle",
                       np.ascontiguousarray(p[keep]), float(step_length), dropped)


def build_graph(field: EnergyField, min_force: float | None = None, *, edges: str = DEFAULT_EDGES,
                step_length: float = math.inf) -> EnergyGraph:
    """The graph of a planning library (see the module docstring).

    Parameters
    ----------
    field : EnergyField
        A library (one orientation); see :func:`cagekit.planning.library.check_library`.
    min_force : float, optional
        Force threshold; default :func:`default_min_force`.
    edges : {"settle", "gradient"}
        The edge model (default :data:`DEFAULT_EDGES`).
    step_length : float
        ``settle`` only: the plant's longest path per input (default inf: until the object rests).
    """
    check_edges(edges)
    min_force = default_min_force(field.hand) if min_force is None else float(min_force)
    w = field.gradient()[:, :, :, 0, :2]
    if edges == "settle":
        if not (step_length > 0):
            raise ValueError(f"step_length must be > 0, got {step_length}")
        return settle_graph(w, field.valid[:, :, 0], field.grid.x, field.grid.y, min_force,
                            step_length=float(step_length))
    return graph_from_gradients(w, field.valid[:, :, 0], field.grid.x, field.grid.y, min_force)
