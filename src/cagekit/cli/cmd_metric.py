"""``cagekit metric``: manipulability and caging-manipulability scores of a hand (docs: The model, The metrics).

Contract (relied on by scripts and tests)::

    cagekit metric HAND --object SPEC [--object SPEC ...] [--nx 24 --ny 12 --nbeta 6] [--per-joint N] --json

prints one JSON object::

    {"H": <float>, "M_avg": <float>, "U_max": <float>, ...,
     "objects": [{"object": SPEC, "H_O": <float>, "Q": <int>, "mean_radius": <float>,
                  "mean_cage_radius": <float>, ..., "grid": {"nx", "ny", "nbeta"}}, ...],
     "grid": {"nx", "ny", "nbeta", "per_joint"}}

with the objects in the order given and each SPEC echoed as typed.  The scores depend on the pose
grid (sums and means over its poses), so every score comes with its grid; an object without a valid
pose (it never fits) gets a warning on stderr.  The conventions (gradient
space, normalisation, containment) are those of :mod:`cagekit.metrics.scores`.
"""

from __future__ import annotations

import argparse
import json
import time

from cagekit.cli._args import HAND_HELP, OBJECT_HELP, add_command, add_quiet


def register(subparsers) -> None:
    p = add_command(
        subparsers, "metric",
        help="manipulability, caging manipulability and the design score H of a hand",
        description="Score a two-finger hand (docs: The model, The metrics). For each object, at each pose of a grid in "
                    "front of the hand, every hand input (PER_JOINT set points per joint, all combinations) gives a "
                    "generalised force -grad U*. The manipulability radius at a pose is the radius of the largest "
                    "origin-centred ball inside the convex hull of those forces (3-D: x, y and the rotation "
                    "force at the object's rim; 2-D for circles); the caging-manipulability radius scales each force "
                    "by the cage strength of its displaced hand configuration, s = clip(1 - L_open / w, 0, 1) with w the "
                    "object's smallest width (a circle's diameter, a square's side): the dissertation's gap rule "
                    "(--containment also requires the object inside the grasp polygon). "
                    "H_O = sum of caging radii / (U_max * Q) with Q the workspace size, the grid poses whose object "
                    "clears the palm, the same for every hand (poses the hand cannot reach count 0; "
                    "--per-valid-pose divides by the hand's own valid poses instead); H is the mean of H_O over the "
                    "objects; M_avg the mean manipulability radius, normalised the same way. The scores depend on the pose grid and the "
                    "input resolution (sums and means over the grid's poses: a finer grid gives other values), so "
                    "compare hands on the same --nx, --ny, --nbeta and --per-joint; every score is reported with "
                    "its grid. Spatial hands (spatial:NAME, e.g. "
                    "spatial:model_b, or a 'kind: spatial' hand file) get the 6-D M_avg of 'cagekit rank spatial' "
                    "instead (objects cube:side=S, box:x=X,y=Y,z=Z, sphere:radius=R; H and the caging scores "
                    "null), at the resolution --preset sets; the planar grid options do not apply to them.",
        epilog="examples:\n"
               "  cagekit metric builtin:t42f --object circle:radius=0.15 --object square:side=0.3 --json\n"
               "  cagekit metric spatial:model_b --object cube:side=0.3 --preset fast --json")
    p.add_argument("hand", metavar="HAND", help=HAND_HELP)
    p.add_argument("--object", required=True, action="append", metavar="SPEC",
                   help=OBJECT_HELP + "; repeat for several objects")
    p.add_argument("--nx", type=int, default=24, help="positions across the palm (default 24)")
    p.add_argument("--ny", type=int, default=12, help="positions out of the palm (default 12)")
    p.add_argument("--nbeta", type=int, default=6,
                   help="object orientations over one symmetry period (default 6; circles always use 1; "
                        "1 or >= 3: with 2 the rotation derivative is degenerate)")
    p.add_argument("--per-joint", type=int, default=10, metavar="N",
                   help="set points per joint, evenly spaced over its range (default 10)")
    p.add_argument("--containment", action="store_true",
                   help="also require the object inside the grasp polygon for a non-zero cage strength (a stricter "
                        "option; default: the dissertation's gap rule, the opening against the object's smallest "
                        "width)")
    p.add_argument("--no-containment", action="store_true", help=argparse.SUPPRESS)  # the default since 2026-12
    p.add_argument("--per-valid-pose", action="store_true",
                   help="divide each object's sum of radii by the hand's own count of valid poses instead of by the "
                        "workspace size, the grid poses free of the palm (the default, the same for every hand)")
    p.add_argument("--engine", choices=("fast", "polish", "reference"), default="fast",
                   help="planar hands, uniform grid: fast (the compiled engine, default); polish (its answers in "
                        "contact polished by a local solve of the reference program: the model's own energies, "
                        "where the fast engine's closing moves can stop short of a configuration reached around the "
                        "object; several times slower); reference (the direct optimiser; very slow)")
    p.add_argument("--tol", type=float, default=None, nargs="?", const=0.01, metavar="TOL",
                   help="planar hands: refine the actuation inputs per pose until each radius is within the relative "
                        "tolerance TOL (0 < TOL < 1; e.g. 0.01) and report H_err, and H_O_err per object "
                        "(cagekit.metrics.adaptive; --per-joint is then ignored: round 0 starts from 65 / 13 / 5 set "
                        "points per joint for 1- / 2- / 3-joint fingers; the inputs that decide each radius are "
                        "verified by a continuous solve of the reference program). Seconds to a minute per object "
                        "for 1- and 2-joint fingers, minutes for 3-joint ones; a pose that does not converge is "
                        "reported (converged: false). --tol alone: 0.01. Default: off, the uniform --per-joint grid")
    p.add_argument("--preset", choices=("test", "fast", "standard", "fine"), default=None,
                   help="spatial hands only: the resolution preset of 'cagekit rank spatial' (default standard: "
                        "about 40 s per object for model_b on two cores, over 2 min for the Allegro; fast: about "
                        "10 s for model_b; test: seconds; fine: finer and slower)")
    add_quiet(p, "spatial hands: no progress bar on stderr")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object instead of a table: {H, M_avg, U_max, objects: [{object (the SPEC as "
                        "typed), H_O, Q (the normalising pose count), Q_valid, Q_workspace, H_O_per_valid, "
                        "H_O_workspace, mean_radius, mean_cage_radius, normalisation, grid: {nx, ny, nbeta} (the "
                        "object's pose grid: nbeta 1 for circles)}, ...], normalisation, containment, grid: {nx, "
                        "ny, nbeta, per_joint}} (spatial hands: H, H_O and mean_cage_radius null, grid: {preset})")
    p.set_defaults(func=run)


def pose_grid_dict(grid) -> dict:
    """``{"nx", "ny", "nbeta"}`` of a pose grid (reported with every score: the scores depend on it)."""
    nx, ny, nb = grid.shape
    return {"nx": int(nx), "ny": int(ny), "nbeta": int(nb)}


def warn_never_valid(out: dict) -> None:
    """One ``cagekit: warning:`` line on stderr per object of ``out`` (the --json dict) without a valid pose:
    its scores are 0 because it never fits, not because the hand is poor."""
    import sys

    for o in out["objects"]:
        if o.get("Q_valid", o.get("Q")) == 0:
            g = o.get("grid") or {}
            where = f" on the {g['nx']} x {g['ny']} grid" if g else ""
            print(f"cagekit: warning: {o['object']} has no valid pose{where} (at every pose it overlaps the palm "
                  "or an open finger, or a finger cannot reach it): its H_O, Q and radii are 0; try a smaller "
                  "object", file=sys.stderr)


def run(args) -> int:
    from cagekit.spatial.handfile import is_spatial_ref

    if is_spatial_ref(args.hand):  # spatial hands: 6-D M_avg (cagekit.cli._spatial_metric)
        from cagekit.cli._spatial_metric import run_spatial_metric

        if args.engine != "fast":
            from cagekit.errors import UserError

            raise UserError("applies to planar hands; spatial hands use the spatial engine (--preset)",
                            source="--engine")
        return run_spatial_metric(args)
    from cagekit.cli._args import check_nbeta, load_hand_arg, load_object_arg, positive_int
    from cagekit.cli._checks import memory_error
    from cagekit.errors import UserError
    from cagekit.metrics.scores import check_hand_memory, hand_scores

    if args.preset is not None:
        raise UserError("applies to spatial hands (spatial:NAME) only; planar hands use --nx, --ny, --nbeta and "
                        "--per-joint", source="--preset")

    nx = positive_int("--nx", args.nx, 2)
    ny = positive_int("--ny", args.ny, 2)
    nb = check_nbeta("--nbeta", args.nbeta)
    per = positive_int("--per-joint", args.per_joint, 2)
    hand = load_hand_arg(args.hand)
    shapes = [load_object_arg(s) for s in args.object]
    # The whole run's peak memory (fields, gradients, the caging radius's pair sets), before anything is computed.
    check_hand_memory(hand, shapes, [(nx, ny, nb if (s.rotational and nb > 1) else 1) for s in shapes], per,
                      source="--per-joint", lower="--per-joint (the set points per joint) or the pose grid (--nx, "
                      "--ny, --nbeta)")
    if args.tol is not None:
        if args.engine != "fast":
            raise UserError("applies to the uniform grid; --tol already verifies the inputs that decide each radius "
                            "by a continuous solve of the reference program", source="--engine")
        return _run_refined(args, hand, shapes, nx, ny, nb)
    t0 = time.perf_counter()
    try:
        if args.containment and args.no_containment:
            raise UserError("give one of --containment and --no-containment", source="--containment")
        res = hand_scores(hand, shapes, nx=nx, ny=ny, nbeta=nb, per_joint=per, containment=args.containment,
                          normalisation="per_valid_pose" if args.per_valid_pose else "workspace", engine=args.engine)
    except MemoryError as exc:
        raise memory_error(exc) from None
    elapsed = time.perf_counter() - t0
    out = res.to_dict(specs=args.object)
    out["grid"] = {"nx": nx, "ny": ny, "nbeta": nb, "per_joint": per}  # the scores depend on it
    out["engine"] = args.engine
    for o, sc in zip(out["objects"], res.objects):
        o["grid"] = pose_grid_dict(sc.grid)
    warn_never_valid(out)
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{hand.name}: H = {res.H:.6g}, M_avg = {res.M_avg:.6g}, U_max = {res.U_max:.6g} "
          f"({nx} x {ny} positions, {nb} orientations of rotating objects, {per} set points per joint; "
          f"{elapsed:.2f} s)")
    print("  (the scores depend on the pose grid and the set points: compare hands on the same grid)")
    w = max(len(s) for s in args.object)
    norm = "each object's valid poses" if args.per_valid_pose else "the workspace (palm-free grid poses)"
    rule = "gap and containment" if args.containment else "gap (smallest width)"
    print(f"  scores divide by {norm}; cage rule: {rule}")
    print(f"  {'object':<{w}}  {'grid':>9}  {'Q':>5}  {'valid':>5}  {'H_O':>10}  {'mean r':>10}  {'mean r_cage':>11}")
    for o in out["objects"]:
        g = "{nx}x{ny}x{nbeta}".format(**o["grid"])
        print(f"  {o['object']:<{w}}  {g:>9}  {o['Q']:>5}  {o['Q_valid']:>5}  {o['H_O']:>10.4g}  "
              f"{o['mean_radius']:>10.4g}  {o['mean_cage_radius']:>11.4g}")
    return 0


def _run_refined(args, hand, shapes, nx: int, ny: int, nb: int) -> int:
    """``cagekit metric --tol``: the per-pose refined scores with their error estimates (issue 17)."""
    import math

    from cagekit.energy.field import PoseGrid
    from cagekit.errors import UserError
    from cagekit.metrics.adaptive import refined_scores

    tol = args.tol
    if not (math.isfinite(tol) and 0 < tol < 1):
        raise UserError(f"must be a relative tolerance between 0 and 1 (e.g. 0.01), got {tol}", source="--tol")
    if args.containment and args.no_containment:
        raise UserError("give one of --containment and --no-containment", source="--containment")
    norm = "per_valid_pose" if args.per_valid_pose else "workspace"
    t0 = time.perf_counter()
    items = []
    for spec, shape in zip(args.object, shapes):
        res = refined_scores(hand, shape, PoseGrid.default(hand, shape, nx, ny, nb), tol=tol,
                             containment=args.containment, normalisation=norm)
        item = res.to_dict(spec)
        item["grid"] = {"nx": nx, "ny": ny, "nbeta": nb if shape.rotational else 1}
        items.append(item)
    elapsed = time.perf_counter() - t0
    errs = [o["H_O_err"] for o in items]
    # H is the mean of the objects' H_O (as without --tol); its error the mean of theirs (they add, then divide).
    out = {"hand": hand.name, "tol": tol, "H": sum(o["H_O"] for o in items) / len(items),
           "H_err": None if any(e is None for e in errs) else sum(errs) / len(errs),
           "converged": all(o["converged"] for o in items), "elapsed_s": round(elapsed, 3), "objects": items}
    if args.json:
        print(json.dumps(out))
        return 0
    herr = "unknown" if out["H_err"] is None else f"{out['H_err']:.3g}"
    print(f"{hand.name}: H = {out['H']:.6g} +- {herr} (tol {tol:g}, {nx} x {ny} positions, {nb} orientations of "
          f"rotating objects; {elapsed:.1f} s){'' if out['converged'] else '; NOT converged at some poses'}")
    w = max(len(s) for s in args.object)
    for o in items:
        e = "unknown" if o["H_O_err"] is None else f"{o['H_O_err']:.3g}"
        print(f"  {o['object']:<{w}}  H_O = {o['H_O']:.4g} +- {e}  (uniform start {o['uniform']['H_O']:.4g}; "
              f"{'converged' if o['converged'] else str(o['n_unconverged']) + ' poses not converged'})")
    return 0
