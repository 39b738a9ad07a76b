"""``cagekit plot metric``: radius maps and the force sets at one pose (docs: The model, The metrics).

``cagekit plot metric HAND --object SPEC [--pose X,Y[,BETA]] --out fig.png`` computes the field of one
object (default grid and set points, as ``cagekit metric``), or ``cagekit plot metric FIELD.npz --out fig.png``
reuses a field written by ``cagekit field`` (or ``cagekit demo``'s field.npz), as ``plot field`` does; then it
draws
:func:`cagekit.plotting.metric.metric_figure`: maps of the manipulability and caging-manipulability
radius over the workspace, and at one pose (default: the largest caging radius) the plain and
cage-scaled forces, their hull sections and inscribed balls in the planes of (dx, dy, dbeta).
"""

from __future__ import annotations

import argparse
import json

from cagekit.cli._args import HAND_HELP, OBJECT_HELP, add_command, parse_pose


def register(subparsers) -> None:
    p = add_command(
        subparsers, "metric",
        help="maps of the (caging-)manipulability radius and the force hulls at one pose",
        description="Draw the manipulation metrics of a two-finger hand for one object: maps over the workspace "
                    "of the manipulability radius r and the caging-manipulability radius r_cage (for non-circular "
                    "objects the mean over the valid orientations), and, at one pose, every hand input's "
                    "generalised force (plain and scaled by its cage strength), the sections of their convex "
                    "hulls by the coordinate planes of (dx, dy, dbeta) and the inscribed balls.",
        epilog="examples:\n"
               "  cagekit plot metric builtin:t42f --object square:side=0.3 --out metric.png\n"
               "  cagekit field builtin:t42f --object square:side=0.3 --out field.npz\n"
               "  cagekit plot metric field.npz --out metric.png")
    p.add_argument("hand", metavar="HAND|FIELD.npz",
                   help=HAND_HELP + " (with --object), or a field file written by 'cagekit field' (its hand, object, "
                        "grid and set points; --object and the grid options do not apply)")
    p.add_argument("--object", metavar="SPEC", help="required with a HAND: " + OBJECT_HELP)
    p.add_argument("--pose", metavar="X,Y[,BETA]",
                   help="draw the force sets at the valid grid pose nearest to this one (default: the pose of "
                        "largest caging radius); write --pose=X,Y when X is negative")
    p.add_argument("--nx", type=int, default=None, help="with a HAND: positions across the palm (default 24)")
    p.add_argument("--ny", type=int, default=None, help="with a HAND: positions out of the palm (default 12)")
    p.add_argument("--nbeta", type=int, default=None,
                   help="with a HAND: orientations (default 6; circles: 1; 1 or >= 3)")
    p.add_argument("--per-joint", type=int, default=None, metavar="N",
                   help="with a HAND: set points per joint (default 10)")
    p.add_argument("--containment", action="store_true",
                   help="also require the object inside the grasp polygon (see 'cagekit metric --help')")
    p.add_argument("--no-containment", action="store_true", help=argparse.SUPPRESS)  # the default since 2026-12
    p.add_argument("--out", required=True, metavar="FIG.png", help="where to write the figure")
    p.add_argument("--dpi", type=int, default=120, help="resolution (default 120)")
    p.add_argument("--json", action="store_true", help="print what was drawn as JSON on stdout")
    p.set_defaults(func=run)


def nearest_valid_pose(field, pose) -> tuple[int, int, int]:
    """Grid index of the valid pose nearest to ``pose`` (x, y, beta) in (x, y, rho * beta)."""
    import numpy as np

    from cagekit.errors import UserError

    g = field.grid
    idx = np.argwhere(field.valid)
    if not len(idx):
        raise UserError("the field has no valid pose", source="--pose")
    x, y, b = pose
    rho = field.shape.radius
    period = field.shape.period if np.isfinite(field.shape.period) else 2 * np.pi
    db = np.angle(np.exp(1j * (g.beta[idx[:, 2]] - b) * 2 * np.pi / period)) * period / (2 * np.pi)
    d = (g.x[idx[:, 0]] - x) ** 2 + (g.y[idx[:, 1]] - y) ** 2 + (rho * db) ** 2
    return tuple(int(v) for v in idx[int(np.argmin(d))])


#: The grid options and their defaults with a HAND (as ``cagekit metric``).
GRID_DEFAULTS = {"nx": 24, "ny": 12, "nbeta": 6, "per_joint": 10}


def _field_from_file(args):
    """The field of a ``cagekit field`` file (UserError when it is not one, or grid options were given)."""
    from pathlib import Path

    from cagekit.cli._checks import check_npz
    from cagekit.energy.field import load_field
    from cagekit.errors import UserError

    given = [f"--{k.replace('_', '-')}" for k in GRID_DEFAULTS if getattr(args, k) is not None]
    if given:
        raise UserError("applies when the field is computed (a HAND with --object); a field file has its own grid "
                        "and set points", source=given[0])
    path = Path(args.hand)
    check_npz(path, "field", "cagekit field")
    field = load_field(path)
    if field.finger_displaced is None:
        raise UserError("holds no displaced configurations, which the metrics need; write it again with "
                        "'cagekit field' (displaced configurations are saved by default)", source=str(path))
    return field


def _field_on_the_fly(args):
    from cagekit.cli._args import check_nbeta, load_hand_arg, load_object_arg, positive_int
    from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid

    hand = load_hand_arg(args.hand)
    shape = load_object_arg(args.object)
    opt = {k: GRID_DEFAULTS[k] if getattr(args, k) is None else getattr(args, k) for k in GRID_DEFAULTS}
    grid = PoseGrid.default(hand, shape, positive_int("--nx", opt["nx"], 2), positive_int("--ny", opt["ny"], 2),
                            check_nbeta("--nbeta", opt["nbeta"]))
    per = positive_int("--per-joint", opt["per_joint"], 2)
    _check_two_fingers(hand, args.hand)
    return compute_field(hand, shape, grid, finger_setpoints=setpoint_grid(hand, per), displaced=True)


def _check_two_fingers(hand, source):
    from cagekit.errors import UserError

    if len(hand.fingers) != 2:
        raise UserError(f"the caging manipulability needs a two-finger hand; {hand.name!r} has "
                        f"{len(hand.fingers)} fingers", source=source)


def run(args) -> int:
    from pathlib import Path

    from cagekit.cli._figures import check_dpi
    from cagekit.cli.plot_field import check_figure_path
    from cagekit.errors import UserError
    from cagekit.metrics.scores import field_scores
    from cagekit.plotting.metric import FIGSIZE, save_metric_figure

    check_dpi(args.dpi, FIGSIZE)
    check_figure_path(args.out)
    containment = bool(args.containment)
    if args.object is not None:
        field = _field_on_the_fly(args)
    elif Path(args.hand).is_file() and Path(args.hand).suffix.lower() == ".npz":
        field = _field_from_file(args)
        _check_two_fingers(field.hand, args.hand)
    else:
        raise UserError("is required with a HAND (the object to score); or give a field file (FIELD.npz) written "
                        "by 'cagekit field'", source="--object")
    score = field_scores(field, containment=containment)
    pose_index = nearest_valid_pose(field, parse_pose(args.pose, "--pose")) if args.pose is not None else None
    try:
        info = save_metric_figure(field, score, args.out, pose_index, containment=containment, dpi=args.dpi)
    except OSError as exc:
        raise UserError(f"cannot write the figure: {exc.strerror or exc}", source=str(args.out)) from None
    result = {"out": str(args.out), "object": field.shape.spec, "H_O": score.H_O, "Q": score.Q,
              "pose": None if info["pose"] is None else list(info["pose"]),
              "radius": info["radius"], "cage_radius": info["cage_radius"]}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"wrote {args.out}")
    return 0
