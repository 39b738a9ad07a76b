"""``cagekit export FORMAT``: write a hand and an object in another tool's format.

``cagekit export mjcf HAND --object SPEC --out hand.xml`` writes a MuJoCo model
(:mod:`cagekit.sim.mjcf`): the planar hand in the horizontal plane with gravity off, links as
capsules of the stated thickness following cagekit's kinematics exactly, force-limited position
servos (torque, or torque x transmission for prismatic joints), the object as a planar free body
(slide x, slide y, hinge z) and Coulomb friction.  Writing the file needs no MuJoCo; when MuJoCo
is installed the model is also compiled as a check.
"""

from __future__ import annotations

from cagekit.cli._args import SETPOINT_HELP, add_command, add_hand_object, add_kinds, add_thickness


def register(subparsers) -> None:
    p = add_command(subparsers, "export", help="export a hand and an object to another tool's format (MuJoCo MJCF)",
                    description="Write a hand and an object in another tool's format. Formats: mjcf (MuJoCo); "
                                "'cagekit export mjcf --help' describes it.")
    fmts = add_kinds(p, "format", "FORMAT")
    m = add_command(
        fmts, "mjcf",
        help="MuJoCo MJCF: force-limited position servos, planar free object, friction",
        description="Write a MuJoCo model (MJCF XML) of a planar hand and an object. The hand lies in the "
                    "horizontal plane z = 0 with gravity off. Each link is a capsule of diameter THICKNESS "
                    "(finger lengths) around cagekit's zero-thickness link, on exactly cagekit's kinematics; "
                    "the palm face is a plane at y = THICKNESS / 2. Each joint has a position servo of high "
                    "gain whose force is limited to the motor torque (torque x transmission for prismatic "
                    "joints: the rack force). The object is a free body in the plane (slide x, slide y, "
                    "hinge z, with the table's viscous drag); friction applies to all its contacts. A "
                    "keyframe 'start' holds the object pose, the open fingers and the servo commands.",
        epilog="example: cagekit export mjcf builtin:t42f --object circle:radius=0.15 --friction 0.5 --out hand.xml")
    add_hand_object(m)
    m.add_argument("--out", required=True, metavar="FILE.xml", help="where to write the MJCF")
    m.add_argument("--friction", type=float, default=0.2, metavar="MU",
                   help="Coulomb friction coefficient of the object's contacts (default 0.2; 0 = frictionless)")
    add_thickness(m)
    m.add_argument("--pose", metavar="X,Y[,BETA]",
                   help="object pose of the keyframe (default: 0, half a finger length out of the palm, 0); "
                        "write --pose=X,Y when X is negative")
    m.add_argument("--setpoint", metavar="T1,T2,...",
                   help=SETPOINT_HELP + "; servo commands of the keyframe (default: open)")
    m.add_argument("--json", action="store_true",
                   help="print {out, bodies, joints, actuators, geoms, compiled} as JSON on stdout")
    m.set_defaults(func=run_mjcf)


def run_mjcf(args) -> int:
    import math
    from pathlib import Path

    from cagekit.cli._args import load_hand_arg, load_object_arg, parse_pose, parse_setpoint_text
    from cagekit.cli._mujoco import write_model
    from cagekit.errors import UserError
    from cagekit.sim.mjcf import SimParams, hand_mjcf
    from cagekit.spatial.handfile import is_spatial_ref

    if is_spatial_ref(args.hand):  # cagekit.sim.spatial_mjcf
        from cagekit.cli._spatial_sim import run_spatial_export

        return run_spatial_export(args)
    if not (math.isfinite(args.friction) and args.friction >= 0):
        raise UserError(f"must be a finite number >= 0, got {args.friction}", source="--friction")
    if not (math.isfinite(args.thickness) and 0 < args.thickness < 0.5):
        raise UserError(f"must be in (0, 0.5) finger lengths, got {args.thickness}", source="--thickness")
    hand = load_hand_arg(args.hand)
    shape = load_object_arg(args.object)
    pose = parse_pose(args.pose, "--pose") if args.pose else None
    _check_pose(hand, shape, pose)
    sp = parse_setpoint_text(args.setpoint) if args.setpoint else None
    xml = hand_mjcf(hand, shape, SimParams(thickness=args.thickness, friction=args.friction), pose=pose, setpoint=sp)
    # A model MuJoCo rejects is a bug in the writer, not a user error: say so loudly.
    return write_model(xml, Path(args.out), args.json, lambda: f"{hand.name} + {shape.spec}, friction "
                       f"{args.friction:g}, thickness {args.thickness:g}", rejected_is_bug=True)


def _check_pose(hand, shape, pose) -> None:
    """UserError when the keyframe's object pose is invalid: the object overlaps the palm (reaches below
    y = 0) or an open finger, the poses where ``cagekit energy`` reports ``"valid": false``."""
    import numpy as np

    from cagekit.energy.reference import pose_overlaps_palm
    from cagekit.errors import UserError
    from cagekit.geometry.distance import segments_overlap
    from cagekit.kinematics.fk import finger_segments
    from cagekit.sim.mjcf import finger_length

    given = pose is not None
    q = np.asarray(pose if given else (0.0, 0.5 * finger_length(hand), 0.0), dtype=float)
    what = None
    if pose_overlaps_palm(shape, q):
        what = "the palm (it reaches below y = 0)"
    else:
        for k, f in enumerate(hand.fingers):
            if segments_overlap(shape, q, finger_segments(f, np.asarray(f.lo, dtype=float))).any():
                what = f"the open finger {k} ({f.side})"
                break
    if what is not None:
        at = ", ".join(f"{v:g}" for v in q)
        raise UserError(f"the object {shape.spec} at ({at}) overlaps {what}; choose a pose where it is clear of the "
                        "palm and the open fingers" + ("" if given else " with --pose"), source="--pose")
