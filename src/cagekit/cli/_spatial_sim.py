"""``cagekit export mjcf`` and ``cagekit validate`` for spatial hands (``spatial:NAME``, a ``kind: spatial``
file, ``mjcf:`` / ``urdf:`` models): :mod:`cagekit.sim.spatial_mjcf`, :mod:`cagekit.sim.spatial_validate`.

The JSON of ``validate`` is the planar contract's list of rows (:mod:`cagekit.cli.cmd_validate`), errors in
finger lengths, plus ``settle_position_error_median`` (L) and ``settle_orientation_error_median`` (rad).
"""

from __future__ import annotations

import json
import math

from cagekit.errors import UserError


def _solid(spec: str):
    from cagekit.spatial.objects import parse_solid

    return parse_solid(spec, source="--object")


def _floats(text: str, option: str, n: tuple) -> list[float]:
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise UserError(f"expected comma-separated numbers, got {text!r}", source=option) from None
    if len(v) not in n or not all(math.isfinite(x) for x in v):
        raise UserError(f"expected {' or '.join(map(str, n))} finite numbers, got {text!r}", source=option)
    return v


def run_spatial_export(args) -> int:
    import numpy as np

    from cagekit.cli._mujoco import write_model
    from cagekit.sim.mjcf import SimParams
    from cagekit.sim.spatial_mjcf import spatial_finger_length, spatial_hand_mjcf
    from cagekit.spatial.handfile import load_spatial_hand

    if not (math.isfinite(args.friction) and args.friction >= 0):
        raise UserError(f"must be a finite number >= 0, got {args.friction}", source="--friction")
    hand = load_spatial_hand(args.hand)
    solid = _solid(args.object)
    pose = None
    if args.pose:
        v = _floats(args.pose, "--pose", (3, 6))
        pose = np.array(v + [0.0] * (6 - len(v)))
    config = None
    if args.setpoint:
        v = np.array(_floats(args.setpoint, "--setpoint", (hand.n_joints,)))
        lo = np.concatenate([f.lo for f in hand.fingers])
        hi = np.concatenate([f.hi for f in hand.fingers])
        if np.any(v < lo - 1e-12) or np.any(v > hi + 1e-12):
            raise UserError("joint values must lie in the joint ranges", source="--setpoint")
        config, k = [], 0
        for f in hand.fingers:
            config.append(v[k:k + f.n_joints])
            k += f.n_joints
    xml = spatial_hand_mjcf(hand, solid, SimParams(friction=args.friction), pose=pose, config=config)
    return write_model(xml, args.out, args.json, lambda: f"{hand.name} (spatial, finger length "
                       f"{spatial_finger_length(hand):.4g}) + {solid.spec}, friction {args.friction:g}")


def run_spatial_validate(args) -> int:
    from pathlib import Path

    from cagekit.cli._args import parse_floats, positive_int
    from cagekit.sim import require_mujoco
    from cagekit.sim.spatial_validate import run_spatial_experiment
    from cagekit.spatial.handfile import load_spatial_hand

    positive_int("--seed", args.seed, 0)
    require_mujoco()
    frictions = parse_floats(args.friction, "--friction")
    if any(mu < 0 for mu in frictions) or len(set(frictions)) != len(frictions):
        raise UserError(f"friction coefficients must be distinct and >= 0, got {args.friction!r}", source="--friction")
    trials = positive_int("--trials", args.trials)
    if args.protocol != "held":
        raise UserError("spatial hands are validated with the held protocol only", source="--protocol")
    if not (math.isfinite(args.max_time) and args.max_time > 0):
        raise UserError(f"must be a positive number of seconds, got {args.max_time}", source="--max-time")
    if args.out:
        from cagekit.cli._checks import check_out

        if not str(args.out).endswith(".json"):
            raise UserError(f"the results file must end in .json, got {args.out!r}", source="--out")
        check_out(args.out, "--out", "results")
    hand = load_spatial_hand(args.hand)
    solid = _solid(args.object)
    res = run_spatial_experiment(hand, solid, frictions, trials, args.seed, max_time=args.max_time,
                                 progress=not args.quiet)
    res["kind"] = "spatial"
    if args.out:
        try:
            Path(args.out).write_text(json.dumps(res))
        except OSError as exc:
            raise UserError(f"cannot write the results: {exc.strerror or exc}", source=str(args.out)) from None
    if args.json:
        print(json.dumps(res["summary"]))
        return 0

    def f(v, d=3):
        return "-" if v is None else f"{v:.{d}f}"

    print(f"{hand.name} + {solid.spec} (spatial): {trials} trials, seed {args.seed}; errors in finger lengths "
          "(orientation in rad), over the trials with a distinct minimum")
    print("friction  distinct  settle med  settle p90  pos med  orient med  cos med  ejected")
    for s in res["summary"]:
        print(f"{s['friction']:>8g}  {s['distinct']:>8}  {f(s['settle_error_median']):>10}  "
              f"{f(s['settle_error_p90']):>10}  {f(s['settle_position_error_median']):>7}  "
              f"{f(s['settle_orientation_error_median']):>10}  {f(s['direction_cosine_median']):>7}  {s['ejected']:>7}")
    if args.out:
        print(f"wrote {args.out}")
    return 0
