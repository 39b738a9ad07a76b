"""``cagekit plot graph``: a library's graph, settle or gradient edges (docs: The model, Planning).

Left panel: the nodes (reachable grid positions) shaded by degree, the three largest strongly
connected components outlined with their centres marked.  Right panel: each node's summed
shortest-path distance (in edges) to the nodes it can reach.
"""

from __future__ import annotations

import json

from cagekit.cli._args import add_command


def register(subparsers) -> None:
    from cagekit.cli._plan_options import add_library, edges_options

    p = add_command(
        subparsers, "graph",
        help="a library's graph: node degree, largest components, summed distances",
        description="Draw the graph of a planning library (settle edges by default, --edges gradient for the "
                    "dissertation's energy-gradient graph): the nodes shaded by degree (distinct "
                    "neighbours joined by an edge either way), the three largest strongly connected components "
                    "outlined, and the summed shortest-path distance of every node to the nodes it can reach.",
        epilog="example: cagekit plot graph lib.npz --out graph.png")
    add_library(p)
    p.add_argument("--min-force", type=float, metavar="F", help="force threshold of the graph (default: see "
                   "'cagekit plan graph')")
    edges_options(p)
    p.add_argument("--out", required=True, metavar="FIG.png", help="where to write the figure")
    p.add_argument("--dpi", type=int, default=120, help="resolution (default 120)")
    p.add_argument("--json", action="store_true", help="print what was drawn as JSON on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    from cagekit.cli._plan_options import graph_for, load_library_arg
    from cagekit.cli.plot_field import check_figure_path
    from cagekit.cli._figures import check_dpi, save_figure
    from cagekit.plotting.planning import GRAPH_FIGSIZE, graph_figure

    check_dpi(args.dpi, GRAPH_FIGSIZE)
    check_figure_path(args.out)
    field = load_library_arg(args.library)
    fig, info = graph_figure(field, graph_for(field, args), dpi=args.dpi)
    save_figure(fig, args.out)
    if args.json:
        print(json.dumps({"out": str(args.out), **info}))
    else:
        print(f"wrote {args.out}")
    return 0
