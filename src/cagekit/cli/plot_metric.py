"""``cagekit plot metric``: radius maps and the force sets at one pose (docs: The model, The metrics).

``cagekit plot metric HAND --object SPEC [--pose X,Y[,BETA]] --out fig.png`` computes the field of one
object (default grid and set points, as ``cagekit metric``) and draws
:func:`cagekit.plotting.metric.metric_figure`: maps of the manipulability and caging-manipulability
radius over the workspace, and at one pose (default: the largest caging radius) the plain and
cage-scaled forces, their hull sections and inscribed balls in the planes of (dx, dy, dbeta).
"""

from __future__ import annotations

import argparse
import json

from cagekit.cli._args import HAND_HELP, OBJECT_HELP, parse_pose


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "metric",
        help="maps of the (caging-)manipulability radius and the force hulls at one pose",
        description="Draw the manipulation metrics of a two-finger hand for one object: maps over the workspace "
                    "of the manipulability radius r and the caging-manipulability radius r_cage (for non-circular "
                    "objects the mean over the valid orientations), and, at one pose, every hand input's "
                    "generalised force (plain and scaled by its cage strength), the sections of their convex "
                    "hulls by the coordinate planes of (dx, dy, dbeta) and the inscribed balls.",
        epilog="example: cagekit plot metric builtin:t42f --object square:side=0.3 --out metric.png",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("hand", metavar="HAND", help=HAND_HELP)
    p.add_argument("--object", required=True, metavar="SPEC", help=OBJECT_HELP)
    p.add_argument("--pose", metavar="X,Y[,BETA]",
                   help="draw the force sets at the valid grid pose nearest to this one (default: the pose of "
                        "largest caging radius); write --pose=X,Y when X is negative")
    p.add_argument("--nx", type=int, default=24, help="positions across the palm (default 24)")
    p.add_argument("--ny", type=int, default=12, help="positions out of the palm (default 12)")
    p.add_argument("--nbeta", type=int, default=6, help="orientations (default 6; circles: 1; 1 or >= 3)")
    p.add_argument("--per-joint", type=int, default=10, metavar="N", help="set points per joint (default 10)")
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


def run(args) -> int:
    from cagekit.cli._args import check_nbeta, load_hand_arg, load_object_arg, positive_int
    from cagekit.cli.plot_field import check_figure_path
    from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
    from cagekit.errors import UserError
    from cagekit.metrics.scores import field_scores
    from cagekit.plotting.metric import save_metric_figure

    hand = load_hand_arg(args.hand)
    shape = load_object_arg(args.object)
    grid = PoseGrid.default(hand, shape, positive_int("--nx", args.nx, 2), positive_int("--ny", args.ny, 2),
                            check_nbeta("--nbeta", args.nbeta))
    per = positive_int("--per-joint", args.per_joint, 2)
    if args.dpi < 10:
        raise UserError(f"must be at least 10, got {args.dpi}", source="--dpi")
    check_figure_path(args.out)
    containment = bool(args.containment)
    if len(hand.fingers) != 2:
        raise UserError(f"the caging manipulability needs a two-finger hand; {hand.name!r} has "
                        f"{len(hand.fingers)} fingers", source=args.hand)
    field = compute_field(hand, shape, grid, finger_setpoints=setpoint_grid(hand, per), displaced=True)
    score = field_scores(field, containment=containment)
    pose_index = nearest_valid_pose(field, parse_pose(args.pose, "--pose")) if args.pose is not None else None
    try:
        info = save_metric_figure(field, score, args.out, pose_index, containment=containment, dpi=args.dpi)
    except OSError as exc:
        raise UserError(f"cannot write the figure: {exc.strerror or exc}", source=str(args.out)) from None
    result = {"out": str(args.out), "object": args.object, "H_O": score.H_O, "Q": score.Q,
              "pose": None if info["pose"] is None else list(info["pose"]),
              "radius": info["radius"], "cage_radius": info["cage_radius"]}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"wrote {args.out}")
    return 0
