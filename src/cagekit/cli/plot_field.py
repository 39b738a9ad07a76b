"""``cagekit plot field``: an energy-field figure (contours, gradient arrows, fingers, object).

Two sources:

* a saved field: ``cagekit plot field FIELD.npz --input I --out fig.png`` (or ``--setpoint`` to
  pick the field's input nearest to a set point);
* computed on the fly: ``cagekit plot field HAND --object SPEC --setpoint T1,... --out fig.png``.
  The field is then computed over the default pose grid for the per-finger set point grid
  (``--per-joint``) plus the commanded set point, so its valid-pose mask (reachable by some input)
  is the same as that of a saved library field.
"""

from __future__ import annotations

import json
import sys

from cagekit.cli._args import HAND_HELP, OBJECT_HELP, SETPOINT_HELP, add_command, parse_pose, parse_setpoint_text


def register(subparsers) -> None:
    p = add_command(
        subparsers, "field",
        help="energy contours, gradient arrows, commanded and displaced fingers and the object",
        description="Draw the energy field of one hand input over the object positions x-y at one orientation: "
                    "filled contours of U* on the valid poses, arrows of the generalised force -grad U* (x and y "
                    "components), poses where the hand does not hold the object hatched, the palm, the "
                    "commanded fingers (dashed, at the set point) and, at the displayed pose (default: where "
                    "the object settles, the minimum-energy pose among those where the hand holds it), the "
                    "displaced fingers (solid) and the object outline.",
        epilog="examples:\n"
               "  cagekit field builtin:t42f --object circle:radius=0.15 --out field.npz\n"
               "  cagekit plot field field.npz --input 5555 --out fig.png\n"
               "  cagekit plot field builtin:t42f --object circle:radius=0.15 --setpoint=1.4,0.7,1.4,0.7 "
               "--out fig.png")
    p.add_argument("source", metavar="FIELD.npz|HAND",
                   help="a field file written by 'cagekit field', or, with --object, " + HAND_HELP)
    p.add_argument("--object", metavar="SPEC", help="compute the field on the fly for this object: " + OBJECT_HELP)
    p.add_argument("--setpoint", metavar="T1,T2,...",
                   help=SETPOINT_HELP + "; required with --object; with a field file, the nearest input is drawn")
    p.add_argument("--input", type=int, metavar="I",
                   help="index of the hand input in the field file (default 0; see 'inputs' of cagekit field)")
    p.add_argument("--beta-index", type=int, metavar="K",
                   help="orientation index of the x-y slice (default: that of the displayed pose)")
    p.add_argument("--pose", metavar="X,Y[,BETA]",
                   help="display the object and displaced fingers at the grid pose nearest to this one "
                        "(default: where the object settles)")
    p.add_argument("--vmax", type=float, metavar="U", help="top of the colour scale (default: the largest energy)")
    p.add_argument("--no-arrows", action="store_true", help="leave out the gradient arrows")
    p.add_argument("--per-joint", type=int, default=10, metavar="N",
                   help="with --object: set points per joint of the library that sets the valid poses (default 10)")
    p.add_argument("--nx", type=int, default=25, help="with --object: positions across the palm (default 25: odd, so "
                   "that x = 0, the axis of a symmetric hand, is a column)")
    p.add_argument("--ny", type=int, default=12, help="with --object: positions out of the palm (default 12)")
    p.add_argument("--nbeta", type=int, default=6, help="with --object: orientations (default 6; circles: 1; 1 or >= 3)")
    p.add_argument("--out", required=True, metavar="FIG.png", help="where to write the figure")
    p.add_argument("--dpi", type=int, default=120, help="resolution (default 120)")
    p.add_argument("--json", action="store_true",
                   help="print what was drawn as JSON on stdout: {out, input, setpoint, beta_index, pose (x, y, beta "
                        "of the displayed pose, null if none), energy (U* there, null at an invalid pose), held (true "
                        "when the hand holds the object at that pose: it cannot leave without climbing an energy "
                        "barrier; false otherwise; null only when energy is null)}")
    p.set_defaults(func=run)


def _field_on_the_fly(args):
    import numpy as np

    from cagekit.cli._args import check_nbeta, load_hand_arg, load_object_arg, positive_int
    from cagekit.cli._checks import check_field_memory, memory_error
    from cagekit.energy.field import PoseGrid, check_setpoints, compute_field, setpoint_grid
    from cagekit.errors import UserError

    if args.setpoint is None:
        raise UserError("is required with --object (the set point to draw)", source="--setpoint")
    if args.input is not None:
        raise UserError("applies to a field file; with --object give --setpoint", source="--input")
    hand = load_hand_arg(args.source)
    shape = load_object_arg(args.object)
    sp = check_setpoints(hand, np.asarray(parse_setpoint_text(args.setpoint), dtype=float))
    nx, ny = positive_int("--nx", args.nx, 2), positive_int("--ny", args.ny, 2)
    nb = check_nbeta("--nbeta", args.nbeta)
    per = positive_int("--per-joint", args.per_joint, 2)
    check_field_memory(hand, shape, nx, ny, nb, per, extra_inputs=1)
    try:
        grid = PoseGrid.default(hand, shape, nx, ny, nb)
        sps = [np.vstack([g, s[None, :]]) for g, s in zip(setpoint_grid(hand, per), hand.split(sp))]
        field = compute_field(hand, shape, grid, finger_setpoints=sps, displaced=True)
    except MemoryError as exc:
        raise memory_error(exc) from None
    from cagekit.plotting.field import input_index_for

    return field, input_index_for(field, sp)[0]


def _field_from_file(args):
    from pathlib import Path

    import numpy as np

    from cagekit.cli._checks import check_npz
    from cagekit.energy.field import check_setpoints, load_field
    from cagekit.errors import UserError
    from cagekit.plotting.field import input_index_for, input_label

    path = Path(args.source)
    if not path.is_file():
        raise UserError("field file not found (write one with 'cagekit field', or give a HAND with --object)",
                        source=str(path))
    check_npz(path, "field", "cagekit field")
    field = load_field(path)
    if args.input is not None and args.setpoint is not None:
        raise UserError("give --input or --setpoint, not both", source="--input")
    if args.setpoint is not None:
        sp = check_setpoints(field.hand, np.asarray(parse_setpoint_text(args.setpoint), dtype=float))
        i, dist = input_index_for(field, sp)
        if dist > 1e-9:
            print(f"cagekit: note: drawing the field's nearest input {i}, set point {input_label(field, i, 4)} "
                  f"(max difference {dist:.3g})", file=sys.stderr)
        return field, i
    i = 0 if args.input is None else args.input
    if not 0 <= i < field.n_inputs:
        raise UserError(f"must be an input index from 0 to {field.n_inputs - 1}, got {i}", source="--input")
    return field, i


def check_figure_path(path, option: str = "--out") -> None:
    """UserError (naming ``option``) unless matplotlib can write the format of ``path``'s suffix and
    the path can be created (:func:`cagekit.cli._args.check_output_path`: its folder exists).

    Called before any work, so that a bad ``--out`` fails at once.
    """
    from pathlib import Path

    from matplotlib.backend_bases import FigureCanvasBase

    from cagekit.cli._checks import check_out
    from cagekit.errors import UserError

    fmts = FigureCanvasBase.get_supported_filetypes()
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in fmts:
        raise UserError(f"unsupported figure format {suffix or '(no suffix)'!r}; use one of: "
                        f"{', '.join(sorted(fmts))}", source=option)
    check_out(path, option, "figure")


def _held(field, i, info, held_mask):
    """The ``held`` of ``--json``: whether the hand holds the object at the displayed pose.

    True when that pose lies in the held region of the input (``cagekit.plotting.field.held_mask``:
    a valid pose the object cannot leave without climbing an energy barrier), False at any other pose
    where the energy is defined (whether the pose is the default settled one or given with --pose);
    null only where it is undefined: no pose is displayed (the field has no valid pose) or the pose is
    invalid (the object overlaps the palm or an open finger: ``energy`` is null too).
    """
    idx = info.get("pose_index")
    if idx is None or info.get("energy") is None:
        return None
    return bool(held_mask(field, i)[tuple(int(v) for v in idx)])


def run(args) -> int:
    import numpy as np

    from cagekit.cli._figures import check_dpi
    from cagekit.errors import UserError
    from cagekit.plotting.field import FIGSIZE, held_mask, save_field_figure

    check_dpi(args.dpi, FIGSIZE)
    check_figure_path(args.out)
    field, i = _field_on_the_fly(args) if args.object is not None else _field_from_file(args)
    nb = len(field.grid.beta)
    k = args.beta_index
    if k is not None and not 0 <= k < nb:
        raise UserError(f"must be an orientation index from 0 to {nb - 1}, got {k}", source="--beta-index")
    pose_index = None
    if args.pose is not None:
        x, y, b = parse_pose(args.pose, "--pose")
        g = field.grid
        ib = k if k is not None else int(np.argmin(np.abs(np.angle(np.exp(1j * (g.beta - b))))))
        pose_index = (int(np.argmin(np.abs(g.x - x))), int(np.argmin(np.abs(g.y - y))), ib)
    if args.vmax is not None and not (np.isfinite(args.vmax) and args.vmax > 0):
        raise UserError(f"must be a positive number, got {args.vmax}", source="--vmax")
    try:
        info = save_field_figure(field, args.out, i, k, pose_index, vmax=args.vmax, arrows=not args.no_arrows,
                                 dpi=args.dpi)
    except OSError as exc:
        raise UserError(f"cannot write the figure: {exc.strerror or exc}", source=str(args.out)) from None
    result = {"out": str(args.out), "input": int(i), "setpoint": [float(v) for v in field.inputs[i]],
              "beta_index": int(info["beta_index"]),
              "pose": None if info["pose"] is None else [float(v) for v in info["pose"]],
              "energy": info["energy"], "held": _held(field, i, info, held_mask)}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"wrote {args.out}")
    return 0
