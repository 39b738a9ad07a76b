"""``cagekit rank spatial``: rank spatial hands by their 6-D manipulability M_avg (docs: The model, The metrics; Spatial hands).

Contract::

    cagekit rank spatial [--hands NAME ...] [--object SPEC ...] [--preset standard] --json

prints one JSON object ``{"elapsed_s": <float>, "preset": <str>, "hands": [{"name": <str>, "actuators": <int>,
"M_avg": <float>}, ...]}``, the hands sorted by M_avg (highest first; ties: fewer actuators first).
``--detail`` adds each hand's time, per-object pose counts and settings, and the process's peak memory.
With ``--tol TOL`` each hand also has ``M_avg_err``, ``converged`` and ``tied_with`` (the hands whose intervals
M_avg +- M_avg_err overlap its own: not ordered), and the output has ``tol``.
"""

from __future__ import annotations

import json
import time

from cagekit.cli._args import add_command, add_kinds, add_quiet


def register(subparsers) -> None:
    p = add_command(
        subparsers, "rank",
        help="rank hands by a design score (spatial: the 6-D manipulability M_avg)",
        description="Rank hands by a design score. 'cagekit rank spatial' computes, for each spatial hand, the "
                    "6-D energy field of cubes over a workspace grid centred on the palm and raised half a cube "
                    "side, the 6-D gradient (force and torque) vectors of every hand input, and M_avg, the mean "
                    "radius of the largest origin-centred ball inside their convex hull.")
    kinds = add_kinds(p, "rank_kind", "KIND")
    s = add_command(
        kinds, "spatial",
        help="rank spatial hands (the library of the documentation (The model, Spatial hands) by default) by M_avg",
        description="Rank spatial hands by M_avg, the mean 6-D manipulability radius over the workspace and the "
                    "objects (cagekit.spatial.metric). Presets set the resolution (workspace positions and orientations, "
                    "inputs per joint, joint grids): test (seconds), fast (minutes for the library), standard (the "
                    "default and the benchmark), fine (finer workspace and joint grids).",
        epilog="examples:\n  cagekit rank spatial --json\n  cagekit rank spatial --hands t42f model_qf allegro "
               "--object cube:side=0.3 --json")
    s.add_argument("--hands", nargs="+", metavar="HAND",
                   help="built-in spatial hand names (t42f or spatial:t42f), spatial hand files, or model files "
                        "mjcf:FILE.xml / urdf:FILE.urdf (imported, normalised to a unit finger length; see "
                        "'cagekit import') (default: all built-ins)")
    s.add_argument("--object", action="append", metavar="SPEC",
                   help="objects: cube:side=S, box:x=X,y=Y,z=Z or sphere:radius=R; repeat for several "
                        "(default three cubes, sides 0.3, 0.55 and 0.8: half-sides over the planar study's radii "
                        "0.15-0.40; M_avg is their mean)")
    s.add_argument("--workspace", choices=("fixed", "palm"), default="fixed",
                   help="fixed (default): the same workspace for every hand, x, y in [-0.5, 0.5] about the palm "
                        "centre, and M_avg = the sum of the radii over it / its palm-free poses (unreachable poses "
                        "0); palm: sized to each hand's palm (the definition before 2026-12)")
    s.add_argument("--preset", choices=("test", "fast", "standard", "fine"), default="standard",
                   help="resolution (default standard; with the three default cubes on two cores, measured on a "
                        "loaded machine: the Allegro 49 min and model_qf 13 min at standard, the whole library "
                        "48 min at fast; test: seconds)")
    s.add_argument("--tol", type=float, default=None, metavar="TOL",
                   help="refine each finger's inputs per pose until each radius is within the relative tolerance "
                        "TOL (e.g. 0.02) and report M_avg_err and ties (cagekit.spatial.refine: exact contact forces at "
                        "each pose, runs from 3, 5 and 9 inputs per actuator on the preset's workspace, at most 32 "
                        "rounds each; tendon-coupled fingers: stencil forces, step-checked, one run). Expensive: the "
                        "Allegro (4 x 4 joints) took 19 min at --preset test (36 poses per cube) on one core. Checked "
                        "against uniform grids with the same forces at the two poses of largest radius per hand and "
                        "cube (docs/design.md). Default: off, the preset's uniform inputs")
    s.add_argument("--json", action="store_true", help="print one JSON object: {elapsed_s, preset, hands: [{name, actuators, "
                   "M_avg}, ...]}, the hands sorted by M_avg (highest first)")
    s.add_argument("--detail", action="store_true", help="with --json: per-hand times, pose counts and settings")
    s.add_argument("--figure", metavar="FIG.png", help="also draw the ranking chart")
    add_quiet(s, "no progress lines on stderr")
    s.set_defaults(func=run_spatial)


def _hand_refs(names):
    from cagekit.spatial.handfile import builtin_spatial_hands

    if not names:
        return [f"spatial:{n}" for n in builtin_spatial_hands()]
    out = []
    for n in names:
        if n.startswith("builtin:"):  # the planar hands' prefix
            from cagekit.errors import UserError

            name = n.split(":", 1)[1]
            same = (f"; spatial:{name} is the spatial model of the same hand" if name in builtin_spatial_hands()
                    else "")
            raise UserError("is a planar hand (builtin:NAME names the planar hands); this command takes "
                            f"spatial hands: NAME or spatial:NAME, one of {', '.join(builtin_spatial_hands())}, "
                            f"or a spatial hand file{same}", source=n)
        if n.startswith(("spatial:", "mjcf:", "urdf:")) or n.endswith((".yaml", ".yml")):
            out.append(n)
        else:
            out.append(f"spatial:{n}")
    return out


def run_spatial(args) -> int:
    import resource
    import sys

    from cagekit.errors import UserError
    from cagekit.spatial.handfile import load_spatial_hand
    from cagekit.spatial.metric import DEFAULT_OBJECTS, PRESETS, check_spatial_memory, hand_m_avg
    from cagekit.spatial.objects import parse_solid

    if args.figure:
        from cagekit.cli.plot_field import check_figure_path

        check_figure_path(args.figure, "--figure")
    hands = [load_spatial_hand(r) for r in _hand_refs(args.hands)]
    objects = [parse_solid(o).spec for o in (args.object or DEFAULT_OBJECTS)]
    cfg = dict(PRESETS[args.preset])
    if args.tol is not None:
        import math

        if not (math.isfinite(args.tol) and 0 < args.tol < 1):
            raise UserError(f"must be a relative tolerance between 0 and 1 (e.g. 0.02), got {args.tol}", source="--tol")
        cfg.update(per_joint=3, tendon_inputs=3)
    for h in hands:  # every hand's peak memory, before the first is computed
        check_spatial_memory(h, cfg, preset=args.preset, source="--preset")
    t0 = time.perf_counter()
    results = []
    for h in hands:
        r = hand_m_avg(h, objects, preset=args.preset, workspace=args.workspace, tol=args.tol)
        results.append((h, r))
        if not args.quiet:
            err = "" if r.m_avg_err is None else f" +- {r.m_avg_err:.2g}"
            print(f"cagekit: {h.name}: M_avg {r.m_avg:.4g}{err} ({h.n_actuators} actuators, {r.elapsed_s:.1f} s)",
                  file=sys.stderr, flush=True)
    elapsed = time.perf_counter() - t0
    results.sort(key=lambda hr: (-hr[1].m_avg, hr[1].actuators))
    rows = []
    for h, r in results:
        d = r.to_dict(detail=args.detail)
        if args.detail:
            d["underactuated"] = h.underactuated
        if args.tol is not None:
            d["tied_with"] = [o.name for _, o in results if o is not r and _overlap(o, r)]
        rows.append(d)
    # The preset is recorded always (report --spatial and plot spatial ranking name it).
    out = {"elapsed_s": round(elapsed, 3), "preset": args.preset, "workspace": args.workspace, "hands": rows}
    if args.tol is not None:
        out["tol"] = args.tol
    if args.detail:
        out["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
        out["objects"] = objects
    if args.figure:
        from cagekit.plotting.spatial import ranking_figure, save

        chart = [{**r.to_dict(), "underactuated": h.underactuated} for h, r in results]
        try:
            save(ranking_figure(chart, preset=args.preset), args.figure)
        except OSError as exc:
            raise UserError(f"cannot write the figure: {exc.strerror or exc}", source=args.figure) from None
    if args.json:
        print(json.dumps(out))
        return 0
    w = max(len(r["name"]) for r in rows)
    print(f"spatial ranking ({args.preset}, {', '.join(objects)}; {elapsed:.1f} s)")
    print(f"  {'hand':<{w}}  {'actuators':>9}  {'M_avg':>10}" + ("  +- err      tied with" if args.tol else ""))
    for r in rows:
        extra = (f"  {r['M_avg_err']:<9.2g}  {', '.join(r['tied_with']) or '-'}" if args.tol is not None else "")
        print(f"  {r['name']:<{w}}  {r['actuators']:>9}  {r['M_avg']:>10.4g}{extra}")
    return 0


def _overlap(a, b) -> bool:
    """The intervals M_avg +- M_avg_err of two hand results overlap (the hands are tied, not ordered)."""
    return abs(a.m_avg - b.m_avg) <= a.m_avg_err + b.m_avg_err
