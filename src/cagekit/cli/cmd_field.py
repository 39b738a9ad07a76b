"""``cagekit field``: compute and save an energy field (docs: The model, The energy forward model).

The field covers the default pose grid in front of the hand (:meth:`PoseGrid.default`, sizes
adjustable) and, for each finger, the Cartesian product of ``--per-joint`` evenly spaced set points
over each joint range (:func:`setpoint_grid`); the hand inputs are all combinations of the finger
set points.  Displaced configurations are kept so that ``cagekit plot field`` can draw the fingers.
"""

from __future__ import annotations

import json
import time

from cagekit.cli._checks import check_field_memory, check_out, memory_error
from cagekit.cli._args import add_command, add_hand_object, add_quiet


def register(subparsers) -> None:
    p = add_command(
        subparsers, "field",
        help="compute an energy field over a pose grid for a grid of set points and save it (.npz)",
        description="Compute the energy field U*(theta, q) of a hand and an object: for every object pose q of a "
                    "grid in front of the hand (x across the palm, y out of it, and the object's rotation beta "
                    "for non-circular objects) and every actuation input theta (per finger, PER_JOINT evenly "
                    "spaced set points on each joint range, all combinations). The field keeps the per-finger "
                    "energies and displaced configurations, the valid-pose mask and the metadata (hand, object, "
                    "grid, inputs, engine, cagekit version). Draw it with 'cagekit plot field'.",
        epilog="example: cagekit field builtin:t42f --object square:side=0.3 --out field.npz --json")
    add_hand_object(p)
    p.add_argument("--nx", type=int, default=25, help="positions across the palm (default 25: odd, so that x = 0, "
                   "the axis of a symmetric hand, is a column)")
    p.add_argument("--ny", type=int, default=12, help="positions out of the palm (default 12)")
    p.add_argument("--nbeta", type=int, default=6,
                   help="object orientations over one symmetry period (default 6; circles always use 1; "
                        "1 or >= 3: with 2 the rotation derivative is degenerate)")
    p.add_argument("--per-joint", type=int, default=10, metavar="N",
                   help="set points per joint, evenly spaced over its range (default 10: 100 inputs per "
                        "two-joint finger)")
    p.add_argument("--engine", choices=("fast", "polish", "reference"), default="fast",
                   help="fast: the compiled engine (default); polish: its answers in contact polished by a local "
                        "solve of the reference program (the model's energies, 6-10x cheaper than reference); "
                        "reference: the direct optimiser (very slow)")
    p.add_argument("--out", required=True, metavar="FIELD.npz", help="where to write the field (.npz)")
    p.add_argument("--json", action="store_true",
                   help="print a JSON summary {out, poses, valid_poses, inputs, elapsed_s} on stdout")
    add_quiet(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from cagekit.cli._args import check_nbeta, load_hand_arg, load_object_arg, positive_int
    from cagekit.energy.field import PoseGrid, setpoint_grid
    from cagekit.energy.fieldrows import compute_field_progress
    from cagekit.errors import UserError

    nx = positive_int("--nx", args.nx, 2)
    ny = positive_int("--ny", args.ny, 2)
    nb = check_nbeta("--nbeta", args.nbeta)
    per = positive_int("--per-joint", args.per_joint, 2)
    if not str(args.out).endswith(".npz"):
        raise UserError(f"the field file must end in .npz, got {args.out!r}", source="--out")
    check_out(args.out, "--out", "field")
    hand = load_hand_arg(args.hand)
    shape = load_object_arg(args.object)
    check_field_memory(hand, shape, nx, ny, nb, per, copies=2)
    t0 = time.perf_counter()
    try:
        grid = PoseGrid.default(hand, shape, nx, ny, nb)
        sps = setpoint_grid(hand, per)
        field = compute_field_progress(hand, shape, grid, finger_setpoints=sps, engine=args.engine,
                                       progress=not args.quiet, meta={"per_joint": per})
    except MemoryError as exc:
        raise memory_error(exc) from None
    elapsed = time.perf_counter() - t0
    try:
        path = field.save(args.out)
    except OSError as exc:
        raise UserError(f"cannot write the field: {exc.strerror or exc}", source=str(args.out)) from None
    summary = {"out": str(path), "poses": int(grid.size), "valid_poses": int(field.valid.sum()),
               "inputs": int(field.n_inputs), "elapsed_s": round(elapsed, 3)}
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"wrote {path}: {summary['poses']} poses ({summary['valid_poses']} valid) x {summary['inputs']} "
              f"hand inputs, {elapsed:.2f} s")
    return 0
