"""``cagekit plan example``: the dissertation's planning setting (a T42 and three cylinders), its graphs,
summed distances, figures and closed-loop runs."""

from __future__ import annotations

import json
import time

from cagekit.cli._plan_options import resolve_step


def run_example(args) -> int:
    from pathlib import Path

    from cagekit.cli._args import load_hand_arg, positive_int
    from cagekit.errors import UserError
    from cagekit.planning.analysis import graph_summary, strong_components, summed_distances
    from cagekit.planning.example import example_hand, example_libraries
    from cagekit.planning.graph import build_graph
    from cagekit.planning.loop import run_trials

    positive_int("--goals", args.goals)
    positive_int("--seed", args.seed, 0)
    out = Path(args.out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot create the directory: {exc.strerror or exc}", source="--out-dir") from None
    hand = example_hand() if args.hand is None else load_hand_arg(args.hand)
    t0 = time.perf_counter()
    libs = example_libraries(progress=not (args.quiet or args.json), hand=hand)
    results = []
    for r, lib in libs.items():
        tag = f"r{round(r * 1000)}mm"
        path = lib.save(out / f"{hand.name}_{tag}.npz")
        opts = {} if args.step_length is None else {"step_length": resolve_step(args.step_length, lib)}
        g = build_graph(lib, edges=args.edges, **(opts if args.edges == "settle" else {}))
        gs = graph_summary(g)
        comp = strong_components(g)
        total, reached = summed_distances(g)
        fig_path = out / f"graph_{tag}.png"
        save_graph_figure(lib, g, fig_path, components=comp, distances=(total, reached))
        s = run_trials(lib, args.goals, seed=args.seed, graph=g, **opts).summary()
        results.append({"object": lib.shape.spec, "hand": hand.name, "library": str(path), "edge_model": g.kind,
                        "nodes": gs["nodes"], "edges": gs["edges"], "largest_scc": gs["scc_sizes"][:3],
                        "components": [{"size": int(comp.sizes[k]), "mean_x": float(comp.mean_x[k]),
                                        "mean_y": float(comp.mean_y[k])} for k in range(min(5, comp.count))],
                        "summed_distance": distance_summary(g, total, reached, comp), "figure": str(fig_path), **s})
    if args.json:
        print(json.dumps(results))
    else:
        for res in results:
            rate = "-" if res["success_rate"] is None else f"{100 * res['success_rate']:.1f} %"
            c = res["components"][0] if res["components"] else None
            where = "" if c is None else f" (largest at x = {1000 * c['mean_x']:.1f} mm, y = {1000 * c['mean_y']:.1f} mm)"
            sd = res["summed_distance"]
            il = sd["in_largest"]
            dist = (f"summed distance per node min {sd['min']:.0f} / median {sd['median']:.0f} / max {sd['max']:.0f} "
                    f"edges over the {sd['reach_all']} nodes that reach all others" if sd["reach_all"] else
                    f"no node reaches all others (the best reaches {sd['most_reached']} of {res['nodes'] - 1})")
            if il["nodes"]:
                dist += (f"; inside the largest component min {il['min']:.0f} / median {il['median']:.0f} / "
                         f"max {il['max']:.0f} edges")
            print(f"{res['object']} ({res['edge_model']} edges): {res['nodes']} nodes, {res['edges']} edges, "
                  f"largest components {res['largest_scc']}{where}; {dist}; {res['reachable_goals']}/{res['trials']} goals "
                  f"with a path, success {rate}, median steps {res['median_steps']} -> {res['library']}, "
                  f"{res['figure']}")
        print(f"({time.perf_counter() - t0:.1f} s)")
    return 0


def distance_summary(graph, total, reached, components) -> dict:
    """Summed shortest-path edge distances: over the nodes that reach every other node (min, median, max,
    the best-connected node; None when no node does), and inside the largest strongly connected component,
    where every node reaches every other (``in_largest``: min, median, max, the best node's position)."""
    import numpy as np

    from cagekit.planning.analysis import component_distances

    full = np.flatnonzero(reached == graph.n_nodes - 1) if graph.n_nodes else np.zeros(0, dtype=int)
    most = int(reached.max()) if graph.n_nodes else 0

    def stats(nodes, t):
        if not len(nodes):
            return {"min": None, "median": None, "max": None, "best_node_xy": None}
        best = nodes[int(np.argmin(t))]
        return {"min": float(t.min()), "median": float(np.median(t)), "max": float(t.max()),
                "best_node_xy": [float(v) for v in graph.positions[best]]}

    out = stats(full, total[full])
    out.update({"reach_all": int(len(full)), "most_reached": most})
    nodes, t = component_distances(graph, components, 0)
    out["in_largest"] = {"nodes": int(len(nodes)), **stats(nodes, t)}
    return out


def save_graph_figure(lib, graph, path, **kw) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cagekit.plotting.planning import graph_figure

    fig, _ = graph_figure(lib, graph, **kw)
    fig.savefig(path)
    plt.close(fig)
