"""Figures of planning graphs (settle or gradient edges) and closed-loop plans (docs: The model, Planning).

:func:`graph_figure` draws the graph of a library: the nodes shaded by degree with the three
largest strongly connected components outlined, and the summed shortest-path distance of every
node.  :func:`plan_figure` draws one closed-loop trial: the first plan, the re-plans, the object's
path, and at each step the chosen input's force against the desired direction.

Like :mod:`cagekit.plotting.field`, figures are :class:`matplotlib.figure.Figure` objects built
without pyplot, so they work headless.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["graph_figure", "plan_figure", "draw_nodes", "draw_component_outline", "SCC_COLORS"]

#: Outline colours of the three largest components.
SCC_COLORS = ("#d62728", "#1f77b4", "#2ca02c")

#: The fingers at the end of a plan: a colour apart from the palm's grey, joints marked, a white halo, drawn
#: above the palm, so that a finger at set point 0 -- lying flat along the palm line -- still shows.
END_FINGER_STYLE = {"color": "#7b3294", "linewidth": 2.4, "solid_capstyle": "round", "zorder": 5.5, "marker": "o",
                    "markersize": 4.5, "markerfacecolor": "white", "markeredgecolor": "#7b3294",
                    "markeredgewidth": 1.2}


def _cell_edges(c: np.ndarray) -> np.ndarray:
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def _grid_image(graph, values) -> np.ndarray:
    img = np.full(graph.node_of.shape, np.nan)
    img[graph.cells[:, 0], graph.cells[:, 1]] = values
    return img


def draw_nodes(ax, graph, values, *, cmap="viridis", vmin=None, vmax=None, label=None):
    """Shade each node's grid cell by ``values`` (N,); non-nodes stay blank.  Returns the mesh."""
    img = _grid_image(graph, values)
    return ax.pcolormesh(_cell_edges(graph.x), _cell_edges(graph.y), np.ma.masked_invalid(img).T, cmap=cmap,
                         vmin=vmin, vmax=vmax, shading="flat", zorder=1, label=label)


def draw_component_outline(ax, graph, mask, *, color, label=None, linewidth=2.2):
    """Outline the union of the grid cells of the nodes in ``mask`` (N,) bool."""
    inside = np.zeros(graph.node_of.shape, dtype=bool)
    inside[graph.cells[mask, 0], graph.cells[mask, 1]] = True
    xe, ye = _cell_edges(graph.x), _cell_edges(graph.y)
    segs = []
    nx, ny = inside.shape
    pad = np.pad(inside, 1)
    for i in range(nx):
        for j in range(ny):
            if not inside[i, j]:
                continue
            if not pad[i, j + 1]:       # left neighbour outside
                segs.append([(xe[i], ye[j]), (xe[i], ye[j + 1])])
            if not pad[i + 2, j + 1]:   # right
                segs.append([(xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])])
            if not pad[i + 1, j]:       # below
                segs.append([(xe[i], ye[j]), (xe[i + 1], ye[j])])
            if not pad[i + 1, j + 2]:   # above
                segs.append([(xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])])
    from matplotlib.collections import LineCollection

    lc = LineCollection(segs, colors=color, linewidths=linewidth, zorder=4, label=label, capstyle="round")
    ax.add_collection(lc)
    return lc


def _frame(ax, field, graph):
    from matplotlib.patches import Rectangle

    from cagekit.plotting.layers import draw_palm

    xe, ye = _cell_edges(graph.x), _cell_edges(graph.y)
    # Grid cells that are poses of the library but not nodes (outside the reachable workspace).
    ax.add_patch(Rectangle((xe[0], ye[0]), xe[-1] - xe[0], ye[-1] - ye[0], facecolor="0.93", edgecolor="0.6",
                           linewidth=0.6, zorder=0))
    draw_palm(ax, field.hand, xlim=(xe[0], xe[-1]), depth=0.04 * (ye[-1] - ye[0]))
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(-0.05 * (ye[-1] - ye[0]), ye[-1])
    ax.set_aspect("equal")
    ax.set_xlabel("object x")
    ax.set_ylabel("object y")


def _object_scale(ax, field, graph, corner="upper left"):
    """Draw the object's outline in a free corner, for scale."""
    from matplotlib.patches import Circle

    r = field.shape.radius
    xe, ye = _cell_edges(graph.x), _cell_edges(graph.y)
    cx = xe[0] + 1.15 * r if corner == "upper left" else xe[-1] - 1.15 * r
    cy = ye[-1] - 1.15 * r
    ax.add_patch(Circle((cx, cy), r, facecolor="none", edgecolor="0.35", linestyle=(0, (3, 2)), linewidth=1.0,
                        zorder=6))
    ax.text(cx, cy, "object", ha="center", va="center", fontsize=7, color="0.35", zorder=6)


#: Sizes (inches) of :func:`graph_figure` and :func:`plan_figure`.
GRAPH_FIGSIZE = (13.5, 5.6)
PLAN_FIGSIZE = (14.5, 7.0)


def graph_figure(field, graph=None, *, components=None, distances=None, figsize=GRAPH_FIGSIZE, dpi=120):
    """Two panels: nodes by degree with the three largest components, and the summed-distance map.

    Returns
    -------
    fig : matplotlib Figure
    info : dict
        nodes, edges, the sizes and mean positions of the three largest components.
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from cagekit.planning.analysis import strong_components, summed_distances
    from cagekit.planning.graph import build_graph

    graph = build_graph(field) if graph is None else graph
    comp = strong_components(graph) if components is None else components
    total, reached = summed_distances(graph) if distances is None else distances
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    for ax in (ax1, ax2):
        _frame(ax, field, graph)
    deg = graph.degree
    m1 = draw_nodes(ax1, graph, deg, cmap="Greys", vmin=0, vmax=max(8, int(deg.max()) if len(deg) else 8))
    fig.colorbar(m1, ax=ax1, shrink=0.85, label="degree (distinct neighbours joined, in or out)")
    handles = []
    for k in range(min(3, comp.count)):
        mask = comp.labels == k
        draw_component_outline(ax1, graph, mask, color=SCC_COLORS[k])
        ax1.plot([comp.mean_x[k]], [comp.mean_y[k]], marker="X", markersize=10, color=SCC_COLORS[k],
                 markeredgecolor="white", zorder=7)
        handles.append(Line2D([], [], color=SCC_COLORS[k], linewidth=2.2, marker="X", markeredgecolor="white",
                              label=f"component {k + 1}: {int(comp.sizes[k])} nodes"))
    handles.append(Line2D([], [], linestyle="none", marker="s", markersize=9, markerfacecolor="0.93",
                          markeredgecolor="0.6", label="not a node (unreachable)"))
    ax1.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.9)
    _object_scale(ax1, field, graph)
    kind = {"gradient": "energy-gradient graph", "settle": "settle-edge graph"}.get(graph.kind, f"{graph.kind} graph")
    ax1.set_title(f"{kind}: {graph.n_nodes} nodes, {graph.n_edges} edges over "
                  f"{graph.n_inputs} maps\n(X = component centre; {comp.count} strongly connected components)",
                  fontsize=10)
    full = reached == max(graph.n_nodes - 1, 0)
    handles2 = []
    if full.any():
        # A node that cannot reach every other node sums over fewer targets, so its total is not
        # comparable: those are drawn flat (blue) and only the others carry the colour scale.
        vals = np.where(full, total, np.nan)
        m2 = draw_nodes(ax2, graph, vals, cmap="magma_r", vmin=0)
        fig.colorbar(m2, ax=ax2, shrink=0.85, label="summed shortest-path distance to all other nodes (edges)")
        part = ~full
        if part.any():
            draw_nodes(ax2, graph, np.where(part, 1.0, np.nan), cmap="Blues", vmin=0, vmax=4)
            handles2.append(Patch(facecolor=colormaps["Blues"](0.25), edgecolor="none",
                                  label=f"reaches only part of the graph ({int(part.sum())} nodes)"))
        best = int(np.argmin(np.where(full, total, np.inf)))
        ax2.plot(*graph.positions[best], marker="o", markersize=9, markerfacecolor="none", markeredgecolor="#1f77b4",
                 markeredgewidth=2, zorder=7)
        handles2.append(Line2D([], [], linestyle="none", marker="o", markersize=9, markerfacecolor="none",
                               markeredgecolor="#1f77b4", markeredgewidth=2,
                               label=f"best connected node ({total[best]:.0f} edges in all)"))
        title2 = (f"summed distance to all other nodes (low = well connected to far regions)\n"
                  f"{int(full.sum())} of {graph.n_nodes} nodes reach every other node")
    else:
        # No node reaches every other one, so no summed distance compares: show how much of the graph
        # each node reaches instead (cagekit.planning.analysis.summed_distances' ``reached``).
        others = max(graph.n_nodes - 1, 1)
        m2 = draw_nodes(ax2, graph, reached.astype(float), cmap="viridis", vmin=0, vmax=others)
        fig.colorbar(m2, ax=ax2, shrink=0.85, label=f"other nodes reachable along edges (of {others})")
        if graph.n_nodes:
            best = int(np.argmax(reached))
            ax2.plot(*graph.positions[best], marker="o", markersize=9, markerfacecolor="none",
                     markeredgecolor="#d62728", markeredgewidth=2, zorder=7)
            handles2.append(Line2D([], [], linestyle="none", marker="o", markersize=9, markerfacecolor="none",
                                   markeredgecolor="#d62728", markeredgewidth=2,
                                   label=f"reaches the most ({int(reached[best])} nodes)"))
        med = float(np.median(reached)) if len(reached) else 0.0
        title2 = (f"other nodes each node can reach (median {med:.0f} of {others})\n"
                  f"no node reaches all the others, so summed distances would not compare")
    if handles2:
        ax2.legend(handles=handles2, loc="upper right", fontsize=8, framealpha=0.9)
    ax2.set_title(title2, fontsize=10)
    info = {"nodes": int(graph.n_nodes), "edges": int(graph.n_edges),
            "largest_components": [{"size": int(comp.sizes[k]), "mean_x": float(comp.mean_x[k]),
                                    "mean_y": float(comp.mean_y[k])} for k in range(min(3, comp.count))]}
    return fig, info


def plan_figure(field, trial, planner, *, figsize=PLAN_FIGSIZE, dpi=120, input_map: int | None = None):
    """One closed-loop trial over the graph.

    Left: the graph nodes (light), the first plan (thick; settle edges: the positions the plan
    predicts, gradient edges: the node path), each re-plan (thin, darker as the run goes on; a
    kept plan is drawn again from where the object is), the object's true path with a dot per
    step, the waypoints, and at each step the desired direction (dashed arrow) against the chosen
    input's force direction (solid arrow).  Right: per step, the angle between the two and the
    distance to the goal.
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    graph = planner.graph
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=[2.1, 1.0])
    ax = fig.add_subplot(gs[:, 0])
    axa = fig.add_subplot(gs[0, 1])
    axd = fig.add_subplot(gs[1, 1])
    _frame(ax, field, graph)
    if input_map is not None:
        from cagekit.plotting.layers import draw_energy

        draw_energy(ax, field, input_map)
    pos = graph.positions
    ax.scatter(pos[:, 0], pos[:, 1], s=4, c="0.62", linewidths=0, zorder=2)
    steps = trial.steps
    cmap = colormaps["viridis"]
    n = max(len(steps), 1)
    plans = [s.plan for s in steps] + ([trial.last_plan] if trial.last_plan is not None and
                                        (not steps or trial.last_plan is not steps[-1].plan) else [])
    for k, p in enumerate(plans):
        if p.path is None or len(p.path) < 1:
            continue
        # Settle edges: the positions the plan predicts; gradient edges: the node path.
        pts = np.vstack([p.observed, p.predicted]) if p.predicted is not None else pos[p.path]
        if k == 0:
            ax.plot(pts[:, 0], pts[:, 1], color="#ff7f0e", linewidth=4.5, alpha=0.55, zorder=3,
                    solid_capstyle="round")
        else:
            ax.plot(pts[:, 0], pts[:, 1], color=cmap(k / n), linewidth=1.0, alpha=0.7, zorder=3)
    traj = np.array([trial.start] + [s.after for s in steps])
    ax.plot(traj[:, 0], traj[:, 1], color="black", linewidth=1.6, zorder=6)
    ax.scatter(traj[1:, 0], traj[1:, 1], s=16, c=[cmap(k / n) for k in range(len(steps))], edgecolors="black",
               linewidths=0.5, zorder=7)
    span = float(min(graph.x[-1] - graph.x[0], graph.y[-1] - graph.y[0]))
    alen = 0.12 * span   # direction arrows: unit directions drawn at a visible length
    for k, s in enumerate(steps):
        p = s.plan
        if p.waypoint is not None:
            ax.plot([p.waypoint[0]], [p.waypoint[1]], marker="D", markersize=4, color=cmap(k / n),
                    markeredgecolor="black", markeredgewidth=0.4, zorder=6)
        d = p.desired
        if d is not None and np.all(np.isfinite(d)):
            ax.annotate("", xy=p.observed + alen * d, xytext=p.observed, zorder=8,
                        arrowprops=dict(arrowstyle="->", color="#1f77b4", linestyle="--", linewidth=1.2,
                                        shrinkA=0, shrinkB=0))
        f = p.force
        if np.all(np.isfinite(f)) and np.hypot(*f) > 0:
            u = f / np.hypot(*f)
            ax.annotate("", xy=p.observed + alen * u, xytext=p.observed, zorder=8,
                        arrowprops=dict(arrowstyle="-|>", color="#d62728", linewidth=1.4, shrinkA=0, shrinkB=0))
    ax.plot(*trial.start, marker="o", markersize=10, color="white", markeredgecolor="black", zorder=9)
    ax.plot(*trial.goal, marker="*", markersize=17, color="gold", markeredgecolor="black", zorder=9)
    eta = getattr(trial, "eta", None)
    if eta:
        ax.add_patch(Circle(trial.goal, eta, facecolor="none", edgecolor="goldenrod", linewidth=1.2,
                            linestyle=(0, (2, 2)), zorder=9))
    ax.add_patch(Circle(trial.final, field.shape.radius, facecolor="none", edgecolor="0.35", linewidth=1.0,
                        linestyle=(0, (4, 2)), zorder=6))
    if steps and field.finger_displaced is not None:
        # The fingers holding the object at the end (displaced configuration of the last input at
        # the grid position nearest to the object).
        from cagekit.plotting.layers import draw_hand

        i, j = graph.nearest_cell(trial.final)
        cfg = field.displaced(steps[-1].plan.input)[0, i, j, 0]
        from matplotlib import patheffects

        for line in draw_hand(ax, field.hand, cfg, style=END_FINGER_STYLE):
            line.set_gid("end finger")
            line.set_path_effects([patheffects.Stroke(linewidth=5.0, foreground="white"), patheffects.Normal()])
    handles = [
        Line2D([], [], color="#ff7f0e", linewidth=4.5, alpha=0.55, label="first plan"),
        Line2D([], [], color=cmap(0.5), linewidth=1.0, label="re-plans (colour = step)"),
        Line2D([], [], color="black", linewidth=1.6, marker="o", markersize=4, label="object (true position)"),
        Line2D([], [], linestyle="none", marker="D", markersize=5, color=cmap(0.5), markeredgecolor="black",
               label="waypoint of each step"),
        Line2D([], [], color="#1f77b4", linestyle="--", label="desired direction"),
        Line2D([], [], color="#d62728", label="chosen input's force"),
        Line2D([], [], linestyle="none", marker="o", markersize=9, color="white", markeredgecolor="black",
               label="start"),
        Line2D([], [], linestyle="none", marker="*", markersize=13, color="gold", markeredgecolor="black",
               label="goal" + (" (circle: eta)" if eta else "")),
        Line2D([], [], color="0.35", linestyle=(0, (4, 2)), label="object at the end"),
        Line2D([], [], **{k: v for k, v in END_FINGER_STYLE.items() if k not in ("zorder", "solid_capstyle")},
               label="fingers at the end (last input)"),
    ]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=8, framealpha=0.92,
              ncol=4)
    verdict = "reached the goal" if trial.success else f"failed ({trial.reason.replace('_', ' ')})"
    ax.set_title(f"closed-loop plan: {len(steps)} step(s), {verdict}", fontsize=10.5)
    ks = np.arange(1, len(steps) + 1)
    ang = np.degrees([s.plan.angle for s in steps]) if steps else np.zeros(0)
    dist = [math.hypot(*(s.before - trial.goal)) for s in steps] + [math.hypot(*(trial.final - trial.goal))]
    axa.set_xlim(0.4, max(len(steps), 1) + 0.6)   # steps start at 1: no empty slot at step 0
    axa.bar(ks, ang, color=[cmap(k / n) for k in range(len(steps))], edgecolor="black", linewidth=0.4)
    axa.set_ylabel("angle: force vs desired (deg)")
    axa.set_ylim(0, max(30.0, float(np.max(ang)) * 1.1 if len(ang) else 30.0))
    axa.grid(True, axis="y", alpha=0.3)
    axa.set_title("each step", fontsize=10)
    axd.plot(np.arange(0, len(dist)), dist, color="black", marker="o", markersize=3)
    if eta:
        axd.axhline(eta, color="goldenrod", linestyle=(0, (2, 2)), label="eta")
        axd.legend(fontsize=8)
    from matplotlib.ticker import MaxNLocator

    axd.xaxis.set_major_locator(MaxNLocator(integer=True))
    axa.xaxis.set_major_locator(MaxNLocator(integer=True))
    if 0 < len(steps) <= 12:
        axa.set_xticks(ks)  # one tick per step (the integer locator gives 0.45, 0.6, ... for a single step)
    axd.set_xlabel("step")
    axd.set_ylabel("distance to goal (true, normalised length)")
    axd.grid(True, alpha=0.3)
    axd.set_ylim(bottom=0)
    return fig
