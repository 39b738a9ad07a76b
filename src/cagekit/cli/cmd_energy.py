"""``cagekit energy``: one evaluation of the energy model (docs: The model, The energy forward model).

Contract (relied on by scripts and tests)::

    cagekit energy HAND --object SPEC --pose=X,Y[,BETA] --setpoint=T1,T2,... [--engine fast|reference] --json

prints one JSON object::

    {"valid": true, "energy": <float>, "fingers": [{"energy": <float>, "displaced": [<float>, ...]}, ...]}

An invalid pose (the object overlaps the palm, y < 0, or an open finger) prints ``"valid": false``
with ``"energy": null`` and, for every finger, ``"energy": null`` and ``"displaced": null``.
Unlike a field's valid-pose mask, a single evaluation does not ask whether every finger *could*
reach the object: a pose the fingers do not touch is valid with zero energy.
"""

from __future__ import annotations

import json
import math

from cagekit.cli._args import SETPOINT_HELP, add_command, add_hand_object, parse_pose, parse_setpoint_text

ENGINES = ("fast", "reference")


def register(subparsers) -> None:
    p = add_command(
        subparsers, "energy",
        help="energy and displaced fingers for one object pose and one set point",
        description="Evaluate the energy model once: the hand is commanded to the set points while the object "
                    "is held at POSE; each finger settles in its minimum-energy admissible configuration. Prints "
                    "the hand energy U* (the sum over fingers) and each finger's energy and displaced joint "
                    "positions. Energies are in torque x joint displacement (normalised units unless the hand "
                    "file is physical).",
        epilog="example: cagekit energy builtin:t42f --object circle:radius=0.15 --pose=0,0.4 "
               "--setpoint=1.8,0.6,1.8,0.6 --json")
    add_hand_object(p)
    p.add_argument("--pose", required=True, metavar="X,Y[,BETA]",
                   help="object pose in the hand frame: position X,Y and optional rotation BETA (rad, default 0); "
                        "write --pose=X,Y when X is negative")
    p.add_argument("--setpoint", required=True, metavar="T1,T2,...", help=SETPOINT_HELP)
    p.add_argument("--engine", choices=ENGINES, default="fast",
                   help="fast: the compiled engine (default); reference: the direct constrained optimiser (slow)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object instead of a table: {valid, energy (the hand's U*), fingers: "
                        "[{energy, displaced (joint positions)}, ...]}; at an invalid pose (the object overlaps the "
                        "palm or an open finger) valid is false and the energies and displaced values are null")
    p.set_defaults(func=run)


def evaluate(hand, shape, pose, setpoint, engine: str = "fast") -> dict:
    """The ``cagekit energy`` result as a dict (see the module docstring for the keys)."""
    import numpy as np

    from cagekit.energy.field import check_setpoints
    from cagekit.energy.reference import pose_overlaps_palm

    sp = check_setpoints(hand, np.asarray(setpoint, dtype=float), source="--setpoint")
    pose = np.asarray(pose, dtype=float)
    parts = hand.split(sp)
    energies, displaced = [], []
    if engine == "fast":
        from cagekit.energy.fast import finger_energy

        for f, s in zip(hand.fingers, parts):
            e, d = finger_energy(f, shape, pose[None, :], s[None, :])
            energies.append(float(e[0, 0]))
            displaced.append([float(v) for v in d[0, 0]])
        valid = all(math.isfinite(e) for e in energies) and not pose_overlaps_palm(shape, pose)
    elif engine == "reference":
        from cagekit.energy.reference import solve_hand

        sol = solve_hand(hand, shape, pose, sp)
        valid = sol.valid
        energies = [float(fs.energy) for fs in sol.fingers]
        displaced = [[float(v) for v in fs.displaced] for fs in sol.fingers]
    else:  # argparse restricts the choices; kept for callers of evaluate()
        from cagekit.errors import UserError

        raise UserError(f"unknown engine {engine!r}; allowed: {', '.join(ENGINES)}", source="--engine")
    if not valid:
        return {"valid": False, "energy": None,
                "fingers": [{"energy": None, "displaced": None} for _ in hand.fingers]}
    return {"valid": True, "energy": float(sum(energies)),
            "fingers": [{"energy": e, "displaced": d} for e, d in zip(energies, displaced)]}


def run(args) -> int:
    from cagekit.cli._args import load_hand_arg, load_object_arg

    hand = load_hand_arg(args.hand)
    shape = load_object_arg(args.object)
    pose = parse_pose(args.pose, "--pose")
    setpoint = parse_setpoint_text(args.setpoint, "--setpoint")
    result = evaluate(hand, shape, pose, setpoint, engine=args.engine)
    if args.json:
        print(json.dumps(result))
        return 0
    _print_table(hand, shape, pose, setpoint, result, args.engine)
    return 0


def _print_table(hand, shape, pose, setpoint, result, engine) -> None:
    fmt = lambda v: f"{v:.4f}"  # noqa: E731
    print(f"hand {hand.name}, object {shape.spec}, pose ({', '.join(fmt(v) for v in pose)}), engine {engine}")
    if not result["valid"]:
        print("invalid pose: the object overlaps the palm or an open finger (no energy)")
        return
    parts = hand.split(setpoint)
    rows = [("finger", "energy", "set point", "displaced")]
    for k, (f, sp) in enumerate(zip(result["fingers"], parts)):
        rows.append((str(k + 1), fmt(f["energy"]), ", ".join(fmt(v) for v in sp),
                     ", ".join(fmt(v) for v in f["displaced"])))
    rows.append(("hand", fmt(result["energy"]), "", ""))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    for i, r in enumerate(rows):
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
        if i == 0:
            print("  ".join("-" * w for w in widths))
    print(f"U_max of the hand: {fmt(hand.u_max)}")
