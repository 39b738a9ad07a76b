"""``cagekit plot plan``: one closed-loop trial over a library's graph (docs: The model, Planning).

The planned path (settle edges: the positions the plan predicts; gradient edges: the node path),
the re-plans, the waypoints, the object's path, and at each step the chosen input's force against
the desired direction; beside it, the angle between them and the distance to
the goal, step by step.  Start and goal default to a random pair of nodes with a path between them
(seeded), the same draw as ``cagekit plan run``.
"""

from __future__ import annotations

import json

from cagekit.cli._args import add_command


def register(subparsers) -> None:
    from cagekit.cli._plan_options import add_library, run_options

    p = add_command(
        subparsers, "plan",
        help="a closed-loop trajectory: planned path, re-plans, chosen forces against desired directions",
        description="Run one closed-loop trial on a planning library and draw it: the first plan (thick), the "
                    "re-plans, the waypoints, the object's true path, and at each step the desired direction "
                    "(dashed) against the chosen input's force (solid); beside it the angle between them and the "
                    "distance to the goal per step.",
        epilog="examples:\n"
               "  cagekit plot plan lib.npz --out plan.png\n"
               "  cagekit plot plan lib.npz --start=-0.3,0.5 --goal 0.3,0.7 --step-length 0.04 --out plan.png")
    add_library(p)
    p.add_argument("--start", metavar="X,Y", help="start position (default: a random node, see --seed); write "
                   "--start=X,Y when X is negative")
    p.add_argument("--goal", metavar="X,Y", help="goal position (default: a random node with a path from the start); "
                   "write --goal=X,Y when X is negative")
    p.add_argument("--map", type=int, metavar="I", help="draw input I's energy map underneath (default: none)")
    run_options(p, goals=False)
    p.add_argument("--out", required=True, metavar="FIG.png", help="where to write the figure")
    p.add_argument("--dpi", type=int, default=120, help="resolution (default 120)")
    p.add_argument("--json", action="store_true", help="print the trial as JSON on stdout")
    p.set_defaults(func=run)


def _pick_pair(planner, seed, eta):
    """The first random (start, goal) node pair, in the order 'plan run' draws them, with a path
    from the start (:attr:`PlanStep.has_path`)."""
    import numpy as np

    from cagekit.planning.loop import draw_pairs

    g = planner.graph
    pair_ss = np.random.SeedSequence(seed).spawn(2)[0]
    pairs = draw_pairs(g.positions, 200, np.random.default_rng(pair_ss), min_distance=eta)
    for s, t in pairs:
        if planner.search(planner.snap(g.positions[s]), planner.snap(g.positions[t])) is None:
            continue                                   # no graph path: no plan either
        if planner.step(g.positions[s], g.positions[t], eta=eta).has_path:
            return g.positions[s], g.positions[t]
    return g.positions[pairs[0, 0]], g.positions[pairs[0, 1]]


def run(args) -> int:
    import numpy as np

    from cagekit.cli._args import parse_floats
    from cagekit.cli._plan_options import check_run_args, graph_for, load_library_arg
    from cagekit.cli.plot_field import check_figure_path
    from cagekit.errors import UserError
    from cagekit.planning.loop import default_eta, run_closed_loop
    from cagekit.planning.plant import make_plant
    from cagekit.planning.planner import Planner
    from cagekit.cli._figures import check_dpi, save_figure
    from cagekit.plotting.planning import PLAN_FIGSIZE, plan_figure

    check_dpi(args.dpi, PLAN_FIGSIZE)
    check_figure_path(args.out)
    field = load_library_arg(args.library)
    opts = check_run_args(args, field)
    if args.map is not None and not 0 <= args.map < field.n_inputs:
        raise UserError(f"must be an input index from 0 to {field.n_inputs - 1}, got {args.map}", source="--map")
    eta = default_eta(field) if args.eta is None else args.eta
    planner = Planner(field, graph_for(field, args), m=args.m, eta=eta, budget=args.budget)
    start, goal = _pick_pair(planner, args.seed, eta)
    if args.start is not None:
        start = np.array(parse_floats(args.start, "--start", counts=(2,)))
    if args.goal is not None:
        goal = np.array(parse_floats(args.goal, "--goal", counts=(2,)))
    plant = make_plant(args.plant, field, seed=np.random.default_rng(np.random.SeedSequence(args.seed).spawn(2)[1]),
                       **opts)
    trial = run_closed_loop(planner, plant, start, goal, eta=eta, max_iter=args.max_iter)
    fig = plan_figure(field, trial, planner, dpi=args.dpi, input_map=args.map)
    save_figure(fig, args.out)
    if args.json:
        print(json.dumps({
            "out": str(args.out), "start": [float(v) for v in trial.start], "goal": [float(v) for v in trial.goal],
            "success": bool(trial.success), "reason": trial.reason, "steps": trial.n_steps, "eta": float(eta),
            "edge_model": planner.graph.kind,
            "inputs": [int(s.plan.input) for s in trial.steps],
            "positions": [[float(v) for v in s.after] for s in trial.steps],
            "angles_deg": [float(np.degrees(s.plan.angle)) for s in trial.steps]}))
    else:
        print(f"wrote {args.out} ({'reached' if trial.success else trial.reason}, {trial.n_steps} steps)")
    return 0
