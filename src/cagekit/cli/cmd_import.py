"""``cagekit import``: a spatial hand file from an MJCF (MuJoCo) or URDF (ROS) model.

Contract::

    cagekit import mjcf FILE.xml --out HAND.yaml [--palm BODY] [--normalise | --unit METRES] [--name NAME]
    cagekit import urdf FILE.urdf --out HAND.yaml [...]

writes a ``kind: spatial`` hand file of general-chain fingers (:mod:`cagekit.spatial.chainfile`) and prints
one line (fingers, actuators, units).  The rules (palm, fingers, joints, couplings, torques, capsules,
fingertips, hand frame, units) are those of :mod:`cagekit.spatial.importers.tree`; every default it falls
back to is a ``cagekit: warning:`` line.  Bad files (missing, malformed, no joints, a closed loop, an unknown
``--palm``) exit 2 with one line.
"""

from __future__ import annotations

from cagekit.cli._args import add_command


def register(subparsers) -> None:
    p = add_command(
        subparsers, "import", help="import a hand from an MJCF (MuJoCo) or URDF model file into a spatial hand file",
        description="Import a hand from a MuJoCo (MJCF) or ROS (URDF) model into a spatial hand file: the palm is "
                    "the root body (or --palm), every chain from it to a leaf is a finger, hinge/slide "
                    "(revolute/prismatic) joints keep their axes and ranges, fixed joints are folded, torques come "
                    "from the actuator (effort) limits, capsules from the collision geoms. Mesh files are not "
                    "needed. See docs/import.md for every rule.",
        epilog="examples:\n  cagekit import mjcf right_hand.xml --out allegro_real.yaml\n"
               "  cagekit import urdf allegro.urdf --out allegro_urdf.yaml --unit 0.1")
    p.add_argument("format", choices=("mjcf", "urdf"), help="the model file's format")
    p.add_argument("file", help="the model file (.xml for MJCF, .urdf)")
    p.add_argument("--out", required=True, metavar="HAND.yaml", help="the spatial hand file to write")
    p.add_argument("--palm", metavar="BODY", help="the palm body / link (default: the root)")
    u = p.add_mutually_exclusive_group()
    u.add_argument("--normalise", action="store_true",
                   help="lengths in units of the longest finger (its length 1), as cagekit's defaults expect")
    u.add_argument("--unit", type=float, metavar="METRES", help="lengths in units of METRES (e.g. 0.1)")
    p.add_argument("--name", help="the hand's name (default: the file's stem)")
    p.set_defaults(func=run)


def run(args) -> int:
    import math

    import yaml

    from cagekit.cli._args import check_output_path
    from cagekit.errors import UserError
    from cagekit.spatial.handfile import spatial_hand_from_dict
    from cagekit.spatial.importers import import_model

    check_output_path(args.out)
    if args.unit is not None and not (math.isfinite(args.unit) and args.unit > 0):
        raise UserError(f"must be a length > 0 in metres, got {args.unit}", source="--unit")
    d = import_model(args.file, args.format, palm=args.palm, normalise=args.normalise, unit=args.unit,
                     name=args.name)
    hand = spatial_hand_from_dict(d, source=args.file)  # the file read back is this hand
    head = (f"# Imported by 'cagekit import {args.format}' from {args.file}\n"
            "# Rules: cagekit.spatial.importers.tree (docs/import.md). General-chain fingers: each joint's frame in\n"
            "# the previous body frame, its axis, range, torque and capsule radius; the fingertip in the last body.\n")
    try:
        with open(args.out, "w") as fh:
            fh.write(head)
            yaml.safe_dump(d, fh, sort_keys=False, default_flow_style=None, width=120)
    except OSError as exc:
        raise UserError(f"cannot write: {exc.strerror or exc}", source=args.out) from None
    units = "metres" if not (args.normalise or args.unit) else ("unit finger length" if args.normalise
                                                                 else f"units of {args.unit:g} m")
    print(f"wrote {args.out}: {hand.name}, {len(hand.fingers)} fingers "
          f"({', '.join(f'{f.name}: {f.n_joints}' for f in hand.fingers)} joints), {hand.n_actuators} actuators, "
          f"{units}")
    return 0
