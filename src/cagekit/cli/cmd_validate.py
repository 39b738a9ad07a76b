"""``cagekit validate``: settling experiments in MuJoCo against the energy model (docs: The model, Physics validation).

Contract (relied on by scripts and tests)::

    cagekit validate HAND --object SPEC --friction 0,0.2,0.5,1.0 --trials N --seed S --json

prints a JSON list with one entry per friction coefficient::

    [{"friction": 0.0, "trials": N, "settle_error_median": ..., "settle_error_p90": ...,
      "direction_cosine_median": ..., "ejected": ..., ...}, ...]

Errors are in finger lengths.  The settle-error and direction statistics are over the trials whose
local minimum is distinct (``distinct`` of them); ``null`` when there are none.  Further keys:
``distinct``, ``direction_trials``, ``stuck`` (the model predicts motion, the object never moved),
``settle_error_global_median``, ``settle_error_median_all`` and ``direction_cosine_median_all``
(over all trials), ``ejected_distinct``, ``rested``, ``max_penetration``.  See
:mod:`cagekit.sim.experiment` for the protocol and the definitions.
"""

from __future__ import annotations

import json

from cagekit.cli._args import add_command, add_hand_object, add_quiet, add_thickness


def register(subparsers) -> None:
    p = add_command(
        subparsers, "validate",
        help="physics validation: where objects settle in MuJoCo against the energy model, across friction",
        description="Settling experiments in MuJoCo (the 'sim' extra). For random actuation inputs and random "
                    "valid start poses where the commanded fingers touch the object, the object is placed, the "
                    "fingers start open and close on it under force-limited position servos (held in place "
                    "until they stop, with --protocol held; free, with --protocol free), and the object is "
                    "simulated until it rests. Its rest pose is compared with the energy model's local minimum "
                    "(reached by descending from the start pose) and global minimum, its first motion with "
                    "-grad U at the start, and ejections are counted. The same trials are run at every friction "
                    "coefficient. Distances are in finger lengths, in (x, y, rho * beta) for non-circular "
                    "objects (rho: the object's radius).",
        epilog="example: cagekit validate builtin:t42f --object circle:radius=0.15 --friction 0,0.2,0.5,1.0 "
               "--trials 40 --seed 1 --out validate.json --json")
    add_hand_object(p)
    p.add_argument("--friction", default="0,0.2,0.5,1.0", metavar="MU1,MU2,...",
                   help="friction coefficients to test (default 0,0.2,0.5,1.0)")
    p.add_argument("--trials", type=int, default=20, metavar="N", help="trials per friction (default 20)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="random seed of the trials, >= 0 (default 0)")
    p.add_argument("--protocol", choices=("held", "free"), default="held",
                   help="held (default): the object is held while the fingers close, then released; free: the "
                        "fingers sweep in (servo commands ramped over 1 s) and push the free object")
    add_thickness(p)
    p.add_argument("--max-time", type=float, default=8.0, metavar="S",
                   help="simulated seconds after release before giving up on rest (default 8)")
    p.add_argument("--out", metavar="RESULTS.json",
                   help="also write every trial (inputs, poses, model predictions, simulated paths) for "
                        "'cagekit plot validate'")
    p.add_argument("--json", action="store_true", help="print a JSON list, one object per friction coefficient: {friction, trials, "
                   "settle_error_median, settle_error_p90, direction_cosine_median, ejected, ...} (see the "
                   "module documentation of cagekit.cli.cmd_validate for every key)")
    add_quiet(p)
    p.set_defaults(func=run)


def run(args) -> int:
    import math
    from pathlib import Path

    from cagekit.cli._args import load_hand_arg, load_object_arg, parse_floats, positive_int
    from cagekit.cli._checks import check_out
    from cagekit.errors import UserError
    from cagekit.sim import require_mujoco
    from cagekit.sim.experiment import run_experiment
    from cagekit.sim.mjcf import SimParams
    from cagekit.spatial.handfile import is_spatial_ref

    if is_spatial_ref(args.hand):  # spatial hands with cubes (cagekit.sim.spatial_validate)
        from cagekit.cli._spatial_sim import run_spatial_validate

        return run_spatial_validate(args)
    positive_int("--seed", args.seed, 0)  # numpy seeds are >= 0
    require_mujoco()
    frictions = parse_floats(args.friction, "--friction")
    if any(mu < 0 for mu in frictions):
        raise UserError(f"friction coefficients must be >= 0, got {args.friction!r}", source="--friction")
    if len(set(frictions)) != len(frictions):
        raise UserError(f"friction coefficients must be distinct, got {args.friction!r}", source="--friction")
    trials = positive_int("--trials", args.trials)
    if not (math.isfinite(args.thickness) and 0 < args.thickness < 0.5):
        raise UserError(f"must be in (0, 0.5) finger lengths, got {args.thickness}", source="--thickness")
    if not (math.isfinite(args.max_time) and args.max_time > 0):
        raise UserError(f"must be a positive number of seconds, got {args.max_time}", source="--max-time")
    if args.out and not str(args.out).endswith(".json"):
        raise UserError(f"the results file must end in .json, got {args.out!r}", source="--out")
    if args.out:
        check_out(args.out, "--out", "results")
    hand = load_hand_arg(args.hand)
    shape = load_object_arg(args.object)
    exp = run_experiment(hand, shape, frictions, trials, args.seed, SimParams(thickness=args.thickness),
                         progress=not args.quiet, max_time=args.max_time, protocol=args.protocol)
    summary = exp.summary()
    if args.out:
        try:
            Path(args.out).write_text(json.dumps(exp.to_dict()))
        except OSError as exc:
            raise UserError(f"cannot write the results: {exc.strerror or exc}", source=str(args.out)) from None
    if args.json:
        print(json.dumps(summary))
        return 0
    _print_table(hand, shape, exp, summary)
    if args.out:
        print(f"wrote {args.out}")
    return 0


def _print_table(hand, shape, exp, summary) -> None:
    def f(v, d=3):
        return "-" if v is None else f"{v:.{d}f}"

    print(f"{hand.name} + {shape.spec}: {len(exp.trials)} trials, seed {exp.seed}, protocol {exp.protocol}; "
          "errors in finger lengths, over the trials with a distinct minimum")
    rows = [("friction", "distinct", "settle med", "settle p90", "cos med", "stuck", "ejected", "all: settle med")]
    for s in summary:
        rows.append((f"{s['friction']:g}", str(s["distinct"]), f(s["settle_error_median"]), f(s["settle_error_p90"]),
                     f(s["direction_cosine_median"]), str(s["stuck"]), str(s["ejected"]),
                     f(s["settle_error_median_all"])))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for i, r in enumerate(rows):
        print("  ".join(c.rjust(w) for c, w in zip(r, widths)))
        if i == 0:
            print("  ".join("-" * w for w in widths))
