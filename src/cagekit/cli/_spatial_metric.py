"""``cagekit metric`` for spatial hands (``spatial:NAME`` or a ``kind: spatial`` hand file).

Same JSON keys as the planar contract of :mod:`cagekit.cli.cmd_metric`, with the caging scores (planar
only: the grasp polygon and its opening are planar constructs) as null::

    {"H": null, "M_avg": <float>, "U_max": <float>,
     "objects": [{"object": SPEC, "H_O": null, "Q": <int>, "mean_radius": <float>, "mean_cage_radius": null}]}

M_avg and the pose counts are those of :mod:`cagekit.spatial.metric` at the ranking's preset (``--preset``,
default "standard"; a progress bar over the objects on stderr unless ``--quiet``); the planar grid options (--nx, --ny, --nbeta, --per-joint, --no-containment) do not apply and are reported as
ignored when set.  With ``--tol TOL`` M_avg is refined per pose (:mod:`cagekit.spatial.refine`) and the output adds
``M_avg_err``, ``converged`` and ``tol``, and per object ``mean_radius_err`` and ``converged``.
"""

from __future__ import annotations

import json
import sys


def run_spatial_metric(args) -> int:
    from cagekit.spatial.handfile import load_spatial_hand
    from cagekit.spatial.metric import hand_m_avg
    from cagekit.spatial.objects import parse_solid

    hand = load_spatial_hand(args.hand)
    specs = [parse_solid(s, source="--object").spec for s in args.object]
    changed = [o for o, v, d in (("--nx", args.nx, 24), ("--ny", args.ny, 12), ("--nbeta", args.nbeta, 6),
                                 ("--per-joint", args.per_joint, 10), ("--containment", args.containment,
                                                                      False)) if v != d]
    preset = args.preset or "standard"
    from cagekit.spatial.metric import PRESETS, check_spatial_memory

    cfg = dict(PRESETS[preset])
    if args.tol is not None:
        cfg.update(per_joint=3, tendon_inputs=3)
    check_spatial_memory(hand, cfg, preset=preset, source="--preset")
    if changed:
        print(f"cagekit: note: {', '.join(changed)} apply to planar hands; a spatial hand uses the '{preset}' preset "
              "of 'cagekit rank spatial' (--preset)", file=sys.stderr)
    from cagekit.progress import progress_bar

    with progress_bar(disable=args.quiet) as prog:
        task = prog.add_task(f"{hand.name} ({preset}): objects", total=len(specs))
        res = hand_m_avg(hand, specs, preset=preset, progress=lambda _h, _o: prog.advance(task), tol=args.tol)
    out = {"H": None, "M_avg": res.m_avg, "U_max": hand.u_max,
           "objects": [{"object": s, "H_O": None, "Q": o.Q, "mean_radius": o.m_avg, "mean_cage_radius": None}
                       for s, o in zip(args.object, res.objects)],
           "grid": {"preset": preset}}  # M_avg depends on the resolution (the preset's workspace and inputs)
    if args.tol is not None:
        out.update(M_avg_err=res.m_avg_err, converged=res.converged, tol=args.tol)
        for o, r in zip(out["objects"], res.objects):
            o.update(mean_radius_err=r.m_avg_err, converged=r.refined["converged"])
    if args.json:
        print(json.dumps(out))
        return 0
    err = "" if res.m_avg_err is None else f" +- {res.m_avg_err:.2g}"
    print(f"{hand.name} (spatial, {preset} preset): M_avg = {res.m_avg:.6g}{err}, U_max = {hand.u_max:.6g} "
          f"({res.elapsed_s:.1f} s)")
    for o in out["objects"]:
        oe = f" +- {o['mean_radius_err']:.2g}{'' if o['converged'] else ' (not converged)'}" if args.tol is not None else ""
        print(f"  {o['object']}: Q = {o['Q']}, mean radius = {o['mean_radius']:.4g}{oe}")
    return 0
