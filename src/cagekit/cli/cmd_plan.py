"""``cagekit plan``: energy-map libraries, their gradient graphs, and closed-loop planning (docs: The model, Planning).

Subcommands:

* ``plan library HAND --object SPEC --inputs N --grid NX,NY --out LIB.npz``: compute a library;
* ``plan graph LIB.npz --json``: the graph's size and strongly connected components;
* ``plan run LIB.npz --goals N --seed S --plant model --json``: closed-loop trials to random goals;

``plan graph``, ``plan run`` and ``plan example`` take ``--edges settle|gradient`` (default
settle; see :mod:`cagekit.planning.graph`): settle edges follow the model plant from each node
until the object rests and are searched with the model's predictions; gradient edges are the
dissertation's (one grid step along each map's gradient, Algorithm 1).
* ``plan example --out-dir DIR``: the dissertation's T42 setting (three cylinders, in metres).
"""

from __future__ import annotations

import json
import time

from cagekit.cli._args import OBJECT_HELP, add_command, add_hand_object, add_kinds, add_quiet
from cagekit.cli._plan_example import run_example
from cagekit.cli._plan_options import PLANT_NAMES  # noqa: F401  (re-exported: tests/planning)
from cagekit.cli._plan_options import (EDGE_NAMES, add_library, check_run_args, edges_options, graph_for,
                                       load_library_arg, parse_grid, run_options, step_length)


def register(subparsers) -> None:
    p = add_command(
        subparsers, "plan",
        help="energy-gradient graph planning: map libraries, graphs, closed-loop runs",
        description="Plan within-hand manipulation over graphs of energy maps: a library holds one energy map "
                    "per actuation input over a grid of object positions; the graph joins each reachable position "
                    "to where each map takes the object. Settle edges (the default): where the object comes to "
                    "rest following the map downhill; the planner searches them, checking each step with the "
                    "model. Gradient edges (--edges gradient, the dissertation's Algorithm 1): the neighbour the "
                    "map's gradient points to; the planner executes the input whose gradient best matches the "
                    "first step of the shortest path. Either way it executes one step, observes and re-plans.")
    sub = add_kinds(p, "plan_command", "SUBCOMMAND")

    lib = add_command(
        sub, "library", help="compute an energy-map library (.npz)",
        description="Compute the energy maps and gradient fields of a family of actuation inputs over a grid of "
                    "object positions (x, y) and save them with the hand, the object and the grid. Input "
                    "families: 'fingers' (default): one closing parameter per finger, INPUTS levels from open "
                    "to closed, every joint of the finger moving together (INPUTS x INPUTS inputs for a "
                    "two-finger hand, the dissertation's 10 x 10; for a hand with one actuator per finger, "
                    "INPUTS levels per actuator); 'joints': INPUTS levels on every actuator, all combinations. "
                    "The object must be circular (planning is over x-y positions).",
        epilog="examples:\n"
               "  cagekit plan library builtin:t42f --object circle:radius=0.2 --inputs 10 --out lib.npz\n"
               "  cagekit plan library builtin:t42f_mm --object circle:radius=0.022 --grid 40,25 --out t42.npz")
    add_hand_object(lib, OBJECT_HELP + "; a circle")
    lib.add_argument("--inputs", type=int, default=10, metavar="N", help="levels per closing parameter or actuator "
                     "(default 10)")
    lib.add_argument("--family", choices=("fingers", "joints"), default="fingers",
                     help="input family (default fingers; see above)")
    lib.add_argument("--grid", default="40,25", metavar="NX,NY|X0:X1:NX,Y0:Y1:NY",
                     help="positions: NX,NY over the default extents in front of the hand (default 40,25), or "
                          "explicit ranges in the hand's length unit, e.g. --grid=-0.7:0.7:40,0.05:1:25 (write "
                          "--grid=... when the first value is negative)")
    lib.add_argument("--out", required=True, metavar="LIB.npz", help="where to write the library")
    lib.add_argument("--json", action="store_true",
                     help="print {out, inputs, positions, nodes, elapsed_s} as JSON")
    add_quiet(lib)
    lib.set_defaults(func=run_library)

    gr = add_command(
        sub, "graph", help="size and strongly connected components of a library's graph",
        description="Build the graph of a library (nodes: reachable grid positions; one edge per (node, map): "
                    "settle edges, to where the object comes to rest; gradient edges, to the neighbour the map's "
                    "gradient points to; forces below the threshold ignored) and report its strongly connected "
                    "components. --json prints exactly "
                    '{"nodes", "edges", "scc_sizes" (largest first), "scc_mean_y" (same order)}.')
    add_library(gr)
    gr.add_argument("--min-force", type=float, metavar="F",
                    help="force threshold (default 1%% of U_max per finger length; see cagekit.planning.graph)")
    edges_options(gr)
    gr.add_argument("--json", action="store_true", help="print the JSON summary")
    gr.set_defaults(func=run_graph)

    rn = add_command(
        sub, "run", help="closed-loop trials from random starts to random goals",
        description="Draw N start/goal pairs at random among the graph nodes (seeded) and drive the object from "
                    "each start to its goal on a plant, re-planning after every step. Reports how many goals had "
                    "a path at the start, the success rate among those (within ETA of the goal), the median "
                    "number of steps of the successes and the latency of one re-planning step (snap, search, "
                    "select), then how the trials ended: reached, no_path_at_start (no path from the start: "
                    "the trials not among the goals with a path), path_lost (had a path at the start, but after "
                    "some steps the planner found none from where the object was), no_input, ejected, max_iter. "
                    "--json prints exactly {\"trials\", \"reachable_goals\", \"success_rate\", "
                    "\"median_steps\", \"step_latency_ms\": {\"p50\", \"p95\"}}.",
        epilog="example: cagekit plan run lib.npz --goals 100 --seed 1 --plant model --json")
    add_library(rn)
    run_options(rn)
    rn.add_argument("--json", action="store_true", help="print the JSON summary")
    add_quiet(rn)
    rn.set_defaults(func=run_run)

    ex = add_command(
        sub, "example", help="the dissertation's setting: a T42 and cylinders of radius 18, 22, 27 mm",
        description="Build the three libraries of the dissertation's planning experiments (the under-actuated "
                    "Yale OpenHand T42 in metres, builtin:t42_mm; 100 inputs: 10 x 10 over its two tendon "
                    "actuators; cylinders of radius 18, 22 and 27 mm), write them to DIR, build each graph with "
                    "the dissertation's gradient edges (its Algorithm 1; --edges settle for the settling "
                    "model), and report per object the strongly connected components (sizes and mean "
                    "positions), the summed shortest-path edge distance per node (the dissertation's Fig. "
                    "3.4: min / median / max and the best-connected node), and a noise-free closed-loop run; "
                    "one figure per object (DIR/graph_r18mm.png, ...: the components and the summed "
                    "distances).")
    ex.add_argument("--out-dir", required=True, metavar="DIR", help="where to write the three libraries")
    ex.add_argument("--goals", type=int, default=100, metavar="N", help="trials per library (default 100)")
    ex.add_argument("--seed", type=int, default=0, help="random seed, >= 0 (default 0)")
    ex.add_argument("--step-length", type=step_length, metavar="L|grid",
                    help="see 'plan run' (default: until the object rests)")
    ex.add_argument("--edges", choices=EDGE_NAMES, default="gradient",
                    help="edge model (default gradient, the dissertation's; see 'plan run')")
    ex.add_argument("--hand", default=None, metavar="HAND",
                    help="another hand in metres (default builtin:t42_mm, under-actuated; builtin:t42f_mm is its "
                         "fully actuated analogue, one closing parameter per finger)")
    ex.add_argument("--json", action="store_true",
                    help="print one JSON object per library, in a list: object, hand, library, edge_model, nodes, "
                         "edges, largest_scc, components [{size, mean_x, mean_y}] (the largest five), "
                         "summed_distance {min, median, max, best_node_xy, reach_all, most_reached, in_largest {nodes, min, median, max, best_node_xy}}, figure, and the closed-loop "
                         "summary of 'plan run'")
    add_quiet(ex)
    ex.set_defaults(func=run_example)


def run_library(args) -> int:
    from cagekit.cli._args import load_hand_arg, load_object_arg, positive_int
    from cagekit.cli._checks import check_library_memory, check_out, memory_error
    from cagekit.errors import UserError
    from cagekit.planning.graph import build_graph
    from cagekit.planning.library import build_library, library_grid

    n = positive_int("--inputs", args.inputs, 2)
    if not str(args.out).endswith(".npz"):
        raise UserError(f"the library file must end in .npz, got {args.out!r}", source="--out")
    check_out(args.out, "--out", "library")
    nx, ny, bounds = parse_grid(args.grid)
    hand = load_hand_arg(args.hand)
    shape = load_object_arg(args.object)
    grid = library_grid(hand, shape, nx, ny, bounds)
    check_library_memory(hand, nx, ny, n, args.family)
    t0 = time.perf_counter()
    try:
        lib = build_library(hand, shape, grid, n=n, family=args.family, progress=not args.quiet)
    except MemoryError as exc:
        raise memory_error(exc, "--inputs and --grid") from None
    elapsed = time.perf_counter() - t0
    try:
        path = lib.save(args.out)
    except OSError as exc:
        raise UserError(f"cannot write the library: {exc.strerror or exc}", source=str(args.out)) from None
    try:
        nodes = build_graph(lib, edges="gradient").n_nodes if lib.valid.any() else 0   # nodes: either model
    except MemoryError as exc:
        raise memory_error(exc, "--inputs and --grid") from None
    out = {"out": str(path), "inputs": int(lib.n_inputs), "positions": int(grid.size), "nodes": int(nodes),
           "elapsed_s": round(elapsed, 3)}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"wrote {path}: {out['inputs']} maps over {nx} x {ny} positions ({nodes} reachable), {elapsed:.2f} s")
    return 0


def run_graph(args) -> int:
    import numpy as np

    from cagekit.planning.analysis import graph_summary, strong_components, summed_distances

    field = load_library_arg(args.library)
    graph = graph_for(field, args)
    summary = graph_summary(graph)
    if args.json:
        print(json.dumps(summary))
        return 0
    comp = strong_components(graph)
    total, reached = summed_distances(graph)
    print(f"{graph.kind} edges: {summary['nodes']} nodes, {summary['edges']} edges ({graph.adjacency.nnz} distinct "
          f"node pairs) over {graph.n_inputs} maps; force threshold {graph.min_force:.4g}")
    if graph.dropped:
        print("(node, map) pairs without an edge: " + ", ".join(f"{k} {v}" for k, v in graph.dropped.items()))
    print(f"{comp.count} strongly connected components; largest:")
    for k in range(min(5, comp.count)):
        print(f"  {k + 1}: {comp.sizes[k]} nodes, mean position ({comp.mean_x[k]:.4g}, {comp.mean_y[k]:.4g})")
    full = reached == graph.n_nodes - 1
    print(f"{int(full.sum())} nodes reach every other node; summed distance (edges) over those: "
          + (f"min {total[full].min():.0f}, median {float(np.median(total[full])):.0f}"
             if full.any() else "-"))
    return 0


def run_run(args) -> int:
    from cagekit.planning.loop import default_eta, run_trials
    from cagekit.planning.planner import Planner

    field = load_library_arg(args.library)
    opts = check_run_args(args, field)
    graph = graph_for(field, args)
    planner = Planner(field, graph, m=args.m, eta=default_eta(field) if args.eta is None else args.eta,
                      budget=args.budget)
    exp = run_trials(field, args.goals, seed=args.seed, plant=args.plant, m=args.m, eta=args.eta,
                     max_iter=args.max_iter, planner=planner, progress=not (args.quiet or args.json), **opts)
    s = exp.summary()
    if args.json:
        print(json.dumps(s))
        return 0
    rate = "-" if s["success_rate"] is None else f"{100 * s['success_rate']:.1f} %"
    print(f"{graph.kind} edges: {s['trials']} trials, {s['reachable_goals']} goals with a path, success {rate} "
          f"among those (eta {exp.eta:.4g}), median steps {s['median_steps']}")
    if exp.neighbour_starts():
        print(f"{exp.neighbour_starts()} more trial(s) had a path only from a neighbouring start node (planned "
              "from there, not counted)")
    lat = s["step_latency_ms"]
    if lat["p50"] is not None:
        print(f"re-planning step: p50 {lat['p50']:.3f} ms, p95 {lat['p95']:.3f} ms")
    print("outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(outcomes(exp).items())))
    return 0


def outcomes(exp) -> dict:
    """How the trials of ``exp`` ended, with the planner's ``no_path`` split into ``no_path_at_start``
    (no path from the start: not among the goals with a path) and ``path_lost`` (a path at the start, none
    later from where the object had got to), so that the counts add up with "goals with a path"."""
    out: dict = {}
    for t in exp.trials:
        k = t.reason
        if k == "no_path":
            k = "path_lost" if t.had_path else "no_path_at_start"
        out[k] = out.get(k, 0) + 1
    return out


