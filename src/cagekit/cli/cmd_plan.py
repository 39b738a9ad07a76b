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

import argparse
import json
import math
import time

from cagekit.cli._args import HAND_HELP, OBJECT_HELP


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "plan",
        help="energy-gradient graph planning: map libraries, graphs, closed-loop runs",
        description="Plan within-hand manipulation over graphs of energy maps: a library holds one energy map "
                    "per actuation input over a grid of object positions; the graph joins each reachable position "
                    "to where each map takes the object. Settle edges (the default): where the object comes to "
                    "rest following the map downhill; the planner searches them, checking each step with the "
                    "model. Gradient edges (--edges gradient, the dissertation's Algorithm 1): the neighbour the "
                    "map's gradient points to; the planner executes the input whose gradient best matches the "
                    "first step of the shortest path. Either way it executes one step, observes and re-plans.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest="plan_command", metavar="SUBCOMMAND", parser_class=type(p))

    lib = sub.add_parser(
        "library", help="compute an energy-map library (.npz)",
        description="Compute the energy maps and gradient fields of a family of actuation inputs over a grid of "
                    "object positions (x, y) and save them with the hand, the object and the grid. Input "
                    "families: 'fingers' (default): one closing parameter per finger, INPUTS levels from open "
                    "to closed, every joint of the finger moving together (INPUTS x INPUTS inputs for a "
                    "two-finger hand, the dissertation's 10 x 10; for a hand with one actuator per finger, "
                    "INPUTS levels per actuator); 'joints': INPUTS levels on every actuator, all combinations. "
                    "The object must be circular (planning is over x-y positions).",
        epilog="examples:\n"
               "  cagekit plan library builtin:t42f --object circle:radius=0.2 --inputs 10 --out lib.npz\n"
               "  cagekit plan library builtin:t42f_mm --object circle:radius=0.022 --grid 40,25 --out t42.npz",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    lib.add_argument("hand", metavar="HAND", help=HAND_HELP)
    lib.add_argument("--object", required=True, metavar="SPEC", help=OBJECT_HELP + "; a circle")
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
    lib.add_argument("--quiet", action="store_true", help="no progress bar")
    lib.set_defaults(func=run_library)

    gr = sub.add_parser(
        "graph", help="size and strongly connected components of a library's graph",
        description="Build the graph of a library (nodes: reachable grid positions; one edge per (node, map): "
                    "settle edges, to where the object comes to rest; gradient edges, to the neighbour the map's "
                    "gradient points to; forces below the threshold ignored) and report its strongly connected "
                    "components. --json prints exactly "
                    '{"nodes", "edges", "scc_sizes" (largest first), "scc_mean_y" (same order)}.',
        formatter_class=argparse.RawDescriptionHelpFormatter)
    gr.add_argument("library", metavar="LIB.npz", help="a library written by 'cagekit plan library'")
    gr.add_argument("--min-force", type=float, metavar="F",
                    help="force threshold (default 1%% of U_max per finger length; see cagekit.planning.graph)")
    _edges_options(gr)
    gr.add_argument("--json", action="store_true", help="print the JSON summary")
    gr.set_defaults(func=run_graph)

    rn = sub.add_parser(
        "run", help="closed-loop trials from random starts to random goals",
        description="Draw N start/goal pairs at random among the graph nodes (seeded) and drive the object from "
                    "each start to its goal on a plant, re-planning after every step. Reports how many goals had "
                    "a path at the start, the success rate among those (within ETA of the goal), the median "
                    "number of steps of the successes and the latency of one re-planning step (snap, search, "
                    "select), then how the trials ended: reached, no_path_at_start (no path from the start: "
                    "the trials not among the goals with a path), path_lost (had a path at the start, but after "
                    "some steps the planner found none from where the object was), no_input, ejected, max_iter. "
                    "--json prints exactly {\"trials\", \"reachable_goals\", \"success_rate\", "
                    "\"median_steps\", \"step_latency_ms\": {\"p50\", \"p95\"}}.",
        epilog="example: cagekit plan run lib.npz --goals 100 --seed 1 --plant model --json",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    rn.add_argument("library", metavar="LIB.npz", help="a library written by 'cagekit plan library'")
    _run_options(rn)
    rn.add_argument("--json", action="store_true", help="print the JSON summary")
    rn.add_argument("--quiet", action="store_true", help="no progress bar")
    rn.set_defaults(func=run_run)

    ex = sub.add_parser(
        "example", help="the dissertation's setting: a T42 and cylinders of radius 18, 22, 27 mm",
        description="Build the three libraries of the dissertation's planning experiments (the under-actuated "
                    "Yale OpenHand T42 in metres, builtin:t42_mm; 100 inputs: 10 x 10 over its two tendon "
                    "actuators; cylinders of radius 18, 22 and 27 mm), write them to DIR, build each graph with "
                    "the dissertation's gradient edges (its Algorithm 1; --edges settle for the settling "
                    "model), and report per object the strongly connected components (sizes and mean "
                    "positions), the summed shortest-path edge distance per node (the dissertation's Fig. "
                    "3.4: min / median / max and the best-connected node), and a noise-free closed-loop run; "
                    "one figure per object (DIR/graph_r18mm.png, ...: the components and the summed "
                    "distances).",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    ex.add_argument("--out-dir", required=True, metavar="DIR", help="where to write the three libraries")
    ex.add_argument("--goals", type=int, default=100, metavar="N", help="trials per library (default 100)")
    ex.add_argument("--seed", type=int, default=0, help="random seed, >= 0 (default 0)")
    ex.add_argument("--step-length", type=_step_length, metavar="L|grid",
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
    ex.add_argument("--quiet", action="store_true", help="no progress bar")
    ex.set_defaults(func=run_example)

    def _no_sub(args) -> int:
        p.print_help()
        return 2

    p.set_defaults(func=_no_sub)


#: Plant names (kept equal to cagekit.planning.plant.PLANTS, which is not imported here so that
#: ``--help`` stays fast).
PLANT_NAMES = ("model", "mujoco")

#: Edge models (kept equal to cagekit.planning.graph.EDGE_KINDS, default first).
EDGE_NAMES = ("settle", "gradient")

_EDGES_HELP = ("edge model: settle (default): each (node, map) joins the node to where the model plant lets the "
               "object come to rest, and the planner searches these edges checking every step with the model; "
               "gradient: the neighbour the map's gradient points to, planned with the dissertation's Algorithm 1 "
               "(input chosen by direction)")


def _edges_options(p) -> None:
    """``--edges`` and ``--step-length`` of the commands that only build a graph."""
    p.add_argument("--edges", choices=EDGE_NAMES, default="settle", help=_EDGES_HELP)
    p.add_argument("--step-length", type=_step_length, metavar="L|grid",
                   help="settle edges: the object moves at most this far per input (length units, or 'grid' for "
                        "one grid spacing); default: until it rests")


def _run_options(p, goals: bool = True) -> None:
    """Options shared by ``plan run`` and ``plot plan`` (``goals``: add ``--goals``; ``plot plan`` runs one
    trial and has none)."""
    if goals:
        p.add_argument("--goals", type=int, default=100, metavar="N", help="number of trials (default 100)")
    p.add_argument("--seed", type=int, default=0, help="seed of the start/goal draws and the plant noise, >= 0 "
                   "(default 0)")
    p.add_argument("--plant", choices=PLANT_NAMES, default="model",
                   help="model: the energy model (the object follows the chosen map downhill until it rests); "
                        "mujoco: the physics engine (needs the cagekit[sim] extra)")
    p.add_argument("--edges", choices=EDGE_NAMES, default="settle", help=_EDGES_HELP)
    p.add_argument("--m", type=int, default=5, help="nearest nodes the start and the goal snap to (default 5)")
    p.add_argument("--budget", type=int, default=400, metavar="N",
                   help="settle edges: most simulated inputs (descents) per re-planning step (default 400)")
    p.add_argument("--eta", type=float, metavar="D",
                   help="success radius around the goal (default: one grid spacing, the larger of x and y)")
    p.add_argument("--max-iter", type=int, default=50, metavar="K", help="steps before giving up, >= 1 (default 50)")
    p.add_argument("--position-noise", type=float, default=0.0, metavar="SIGMA",
                   help="model plant: std of the error of each rest position, length units (default 0)")
    p.add_argument("--actuation-noise", type=float, default=0.0, metavar="SIGMA",
                   help="model plant: std of the executed set point's error, fraction of each actuator's range "
                        "(default 0)")
    p.add_argument("--observation-noise", type=float, default=0.0, metavar="SIGMA",
                   help="model plant: std of each position measurement's error, length units (default 0)")
    p.add_argument("--step-length", type=_step_length, metavar="L|grid",
                   help="model plant: the object moves at most this far per step before it is observed again "
                        "(a control period), length units, or 'grid' for one grid spacing (about one gradient "
                        "edge); settle edges are built with the same step; default: until it rests")
    p.add_argument("--min-force", type=float, metavar="F", help="force threshold of the graph and the plant "
                   "(default 1%% of U_max per finger length)")


def _step_length(text: str):
    """A positive length, or the word ``grid`` (one grid spacing of the library)."""
    if str(text).strip().lower() == "grid":
        return "grid"
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a length > 0 or 'grid', got {text!r}") from None
    if not (v > 0):
        raise argparse.ArgumentTypeError(f"expected a length > 0 or 'grid', got {text!r}")
    return v


def _resolve_step(value, field):
    if value == "grid":
        from cagekit.planning.loop import default_eta

        return default_eta(field)
    return value


def _check_run_args(args, field) -> dict:
    from cagekit.cli._args import positive_int
    from cagekit.errors import UserError

    positive_int("--m", args.m)
    positive_int("--budget", args.budget)
    positive_int("--max-iter", args.max_iter, 1)
    if getattr(args, "seed", None) is not None:
        positive_int("--seed", args.seed, 0)  # numpy seeds are >= 0
    if getattr(args, "goals", None) is not None:
        positive_int("--goals", args.goals)
    if args.eta is not None and not (math.isfinite(args.eta) and args.eta > 0):
        raise UserError(f"must be a positive number, got {args.eta}", source="--eta")
    if args.min_force is not None and not (math.isfinite(args.min_force) and args.min_force >= 0):
        raise UserError(f"must be a number >= 0, got {args.min_force}", source="--min-force")
    opts = {"observation_noise": args.observation_noise, "actuation_noise": args.actuation_noise}
    if args.plant == "model":
        opts["position_noise"] = args.position_noise
        if args.step_length is not None:
            opts["step_length"] = _resolve_step(args.step_length, field)
        if args.min_force is not None:
            opts["min_force"] = args.min_force
        if args.actuation_noise > 0:
            from cagekit.planning.plant import InputInterpolator

            try:
                InputInterpolator(field)
            except ValueError as exc:
                raise UserError(str(exc), source="--actuation-noise") from None
    else:
        if args.step_length is not None:
            raise UserError("applies to the model plant only (a physics plant decides how far the object moves)",
                            source="--step-length")
        if args.position_noise:
            opts["position_noise"] = args.position_noise  # the plant says whether it has one
    return opts


def _graph(field, args):
    """The graph of ``field`` for ``args`` (--edges, --min-force, --step-length)."""
    from cagekit.errors import UserError
    from cagekit.planning.graph import build_graph

    if args.min_force is not None and not (math.isfinite(args.min_force) and args.min_force >= 0):
        raise UserError(f"must be a number >= 0, got {args.min_force}", source="--min-force")
    kw = {}
    step = getattr(args, "step_length", None)
    if args.edges == "settle" and step is not None and getattr(args, "plant", "model") == "model":
        kw["step_length"] = float(_resolve_step(step, field))
    return build_graph(field, args.min_force, edges=args.edges, **kw)


def _parse_grid(text: str):
    from cagekit.errors import UserError

    parts = [t.strip() for t in str(text).split(",")]
    if len(parts) != 2:
        raise UserError(f"expected NX,NY or X0:X1:NX,Y0:Y1:NY, got {text!r}", source="--grid")
    counts, bounds = [], []
    for t in parts:
        f = t.split(":")
        try:
            if len(f) == 1:
                counts.append(int(f[0]))
            elif len(f) == 3:
                lo, hi, n = float(f[0]), float(f[1]), int(f[2])
                if not (math.isfinite(lo) and math.isfinite(hi)):
                    raise ValueError
                bounds.append((lo, hi))
                counts.append(n)
            else:
                raise ValueError
        except ValueError:
            raise UserError(f"expected NX,NY or X0:X1:NX,Y0:Y1:NY (integers counts), got {text!r}",
                            source="--grid") from None
    if len(bounds) not in (0, 2):
        raise UserError("give ranges for both x and y, or for neither", source="--grid")
    return counts[0], counts[1], (bounds if bounds else None)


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
    nx, ny, bounds = _parse_grid(args.grid)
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


def load_library_arg(path):
    """:func:`cagekit.planning.library.load_library`, after checking that ``path`` is a cagekit .npz
    (a text file gives a clear error instead of numpy's)."""
    from cagekit.cli._checks import check_npz
    from cagekit.planning.library import load_library

    check_npz(path, "library", "cagekit plan library")
    return load_library(path)


def run_graph(args) -> int:
    import numpy as np

    from cagekit.planning.analysis import graph_summary, strong_components, summed_distances

    field = load_library_arg(args.library)
    graph = _graph(field, args)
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
    opts = _check_run_args(args, field)
    graph = _graph(field, args)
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


def run_example(args) -> int:
    from pathlib import Path

    from cagekit.cli._args import positive_int
    from cagekit.errors import UserError
    from cagekit.cli._args import load_hand_arg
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
        opts = {} if args.step_length is None else {"step_length": _resolve_step(args.step_length, lib)}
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
