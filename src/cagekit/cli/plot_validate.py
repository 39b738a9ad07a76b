"""``cagekit plot validate RESULTS.json ...``: figures of the physics validation.

Three kinds (``--kind``), from the files written by ``cagekit validate --out``:

* ``agreement`` (default): settle error, first-motion direction cosine and ejections against
  friction; several result files (e.g. a circle and a square) are overlaid;
* ``trajectories``: simulated object paths over the energy map of each trial's input, with the
  model's descent, local and global minimum (``--trial`` picks trials; default: up to four, those
  with a distinct minimum first);
* ``frame``: MuJoCo renderings of one trial just after release, 0.5 s later and at rest
  (``--trial``, ``--friction``; needs an OpenGL backend, headless ``MUJOCO_GL=egl``, which is set
  when no display is available).
"""

from __future__ import annotations

from cagekit.cli._args import add_command


def register(subparsers) -> None:
    p = add_command(
        subparsers, "validate",
        help="physics validation figures: agreement against friction, trajectories, rendered frames",
        description="Figures of 'cagekit validate --out RESULTS.json': agreement (settle error, direction cosine "
                    "and ejections against friction; several files overlaid), trajectories (MuJoCo object "
                    "paths over the energy map with the model's descent and minima), or a rendered MuJoCo "
                    "frame of one trial.",
        epilog="examples:\n"
               "  cagekit validate builtin:t42f --object circle:radius=0.15 --trials 40 --out circle.json\n"
               "  cagekit plot validate circle.json square.json --out agreement.png\n"
               "  cagekit plot validate circle.json --kind trajectories --trial 0,3 --out traj.png\n"
               "  MUJOCO_GL=egl cagekit plot validate circle.json --kind frame --trial 3 --friction 0.5 "
               "--out frame.png")
    p.add_argument("results", nargs="+", metavar="RESULTS.json", help="files written by 'cagekit validate --out'")
    p.add_argument("--kind", choices=("agreement", "trajectories", "frame"), default="agreement",
                   help="which figure (default agreement)")
    p.add_argument("--trial", metavar="K1,K2,...",
                   help="trial indices (trajectories: up to 6 panels; frame: one trial, default the first distinct)")
    p.add_argument("--friction", type=float, metavar="MU",
                   help="frame: the friction coefficient to simulate (default the first of the file)")
    p.add_argument("--out", required=True, metavar="FIG.png", help="where to write the figure")
    p.add_argument("--dpi", type=int, default=120, help="resolution (default 120)")
    p.set_defaults(func=run)


def run(args) -> int:
    import os

    from cagekit.cli._figures import check_dpi, save_figure
    from cagekit.errors import UserError
    from cagekit.plotting.sim import agreement_figure, frame_figure, load_results, trajectory_figure

    # The smallest figure of each kind (trajectories grow with the panels; save_figure checks the actual size).
    check_dpi(args.dpi, {"agreement": (13.5, 4.8), "trajectories": (6.4, 5.9), "frame": (12.6, 3.6)}[args.kind])
    results = [load_results(r) for r in args.results]
    if any(r.get("kind") == "spatial" for r in results):  # cagekit.sim.spatial_validate
        if args.kind != "agreement" or not all(r.get("kind") == "spatial" for r in results):
            raise UserError("spatial validation results draw --kind agreement only, and not beside planar ones",
                            source="RESULTS.json")
        from cagekit.plotting.spatial_sim import spatial_agreement_figure

        save_figure(spatial_agreement_figure(results, dpi=args.dpi), args.out, pad_inches=0.1)
        print(f"wrote {args.out}")
        return 0
    trials = None
    if args.trial:
        try:
            trials = [int(t) for t in args.trial.split(",")]
        except ValueError:
            raise UserError(f"expected comma-separated trial indices, got {args.trial!r}", source="--trial") from None
    if args.kind != "agreement" and len(results) > 1:
        raise UserError(f"--kind {args.kind} draws one results file, got {len(results)}", source="RESULTS.json")
    res = results[0]
    known = {t["index"] for t in res["trials"]}
    if trials is not None and not set(trials) <= known:
        bad = sorted(set(trials) - known)
        raise UserError(f"no trial {bad[0]} in {args.results[0]} (trials 0 to {len(known) - 1})", source="--trial")
    if args.kind == "agreement":
        fig = agreement_figure(results, dpi=args.dpi)
    elif args.kind == "trajectories":
        if trials is not None and len(trials) > 6:
            raise UserError(f"at most 6 panels, got {len(trials)}", source="--trial")
        fig = trajectory_figure(res, trials, dpi=args.dpi)
    else:
        if trials is not None and len(trials) != 1:
            raise UserError("a frame shows one trial", source="--trial")
        by = {t["index"]: t for t in res["trials"]}
        if trials is None:
            distinct = [t for t in res["trials"] if t["distinct"]]
            trial = (distinct or res["trials"])[0]
        else:
            trial = by[trials[0]]
        mu = res["frictions"][0] if args.friction is None else args.friction
        if not os.environ.get("DISPLAY"):
            os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported
        fig = frame_figure(res, trial, mu, dpi=args.dpi)
    save_figure(fig, args.out, pad_inches=0.1)
    print(f"wrote {args.out}")
    return 0
