"""``cagekit sweep planar|passive|export``: resumable design sweeps on a process pool or a Dask cluster,
and their stores as CSV."""

from __future__ import annotations

import functools
import json

from cagekit.cli._args import add_command, add_kinds
from cagekit.cli._sweep_options import add_run_options, check_run_args


def register(sub) -> None:
    p = add_command(sub, "sweep", help="design-space sweeps (planar topologies, passive caging)",
                    description="Resumable design sweeps; results go to SQLite as they complete.", raw=False)
    s = add_kinds(p, "sweep_kind", "KIND")
    pl = add_command(s, "planar", help="planar two-finger topologies scored with the caging manipulability H",
                     description="Sweep the symmetric planar hand designs of the documentation (Planar design study) (14 topologies, "
                                 "p, d, phi) and score each with H over 5 circles and 5 squares (the screening, "
                                 "4 set points per joint); then re-score the 3 best designs of each topology with "
                                 "finer inputs (the refinement stage: 25 / 13 / 7 set points per joint for fingers "
                                 "of 1 / 2 / 3 joints), which ranks the topologies and picks the best design.", raw=False)
    pl.add_argument("--topologies", default=None, help="comma-separated subset, e.g. RR,RRR,PRR (default all 14)")
    pl.add_argument("--config", default=None, metavar="FILE.yaml",
                    help="YAML file overriding study settings; accepted keys (all optional): topologies (list, "
                         "e.g. [RR, RRR]), p_values, d_values, phi_values (lists of numbers; phi in [0, pi/2] rad, "
                         "values up to 1e-3 outside, as rounded in design ids, are clipped into the range), "
                         "objects (list of object specs), nx, ny (integers >= 2), nbeta (1 or >= 3), per_joint "
                         "(>= 2), asymmetric (true/false), engine_sizes (joint-grid sizes by joints per finger, "
                         "e.g. {\"1\": [257], \"2\": [49, 25], \"3\": [25, 13, 13]}), containment (true/false), "
                         "normalisation (workspace or per_valid_pose), score_definition (2, the only one computed), "
                         "refine_top (>= 0), refine_tol (0 < TOL < 1, as --refine-tol), "
                         "refine_levels (set points per joint by joints per finger, e.g. {\"1\": 25, \"2\": 13, "
                         "\"3\": 7}); the command-line options override the file")
    pl.add_argument("--per-joint", type=int, default=None, help="set points per joint of the screening (default 4)")
    pl.add_argument("--refine-top", type=int, default=None, metavar="K",
                    help="re-score the K best screened designs of each topology with finer inputs (refine_levels; "
                         "default 3; 0: no refinement stage)")
    pl.add_argument("--tol", type=float, default=None, nargs="?", const=0.01, metavar="TOL",
                    help="score every design with its inputs refined per pose to the relative tolerance TOL "
                         "(0 < TOL < 1; cagekit.metrics.adaptive, deciding inputs verified) instead of the uniform "
                         "--per-joint grid: the store gets H_err and each object's H_O_err, the summary each "
                         "topology's best with its error and the designs tied with it (overlapping intervals). "
                         "Replaces the refinement stage (--refine-top must then be 0 or left out). Slow: about "
                         "40 s per 2-joint and several minutes per 3-joint object (docs/design.md); --tol alone: 0.01")
    pl.add_argument("--refine-tol", type=float, default=None, nargs="?", const=0.01, metavar="TOL",
                    help="score the refinement stage's candidates (the --refine-top best screened designs of each "
                         "topology, default 3, and every design the screening ties with the last of them) with "
                         "inputs refined per pose to the relative tolerance TOL instead "
                         "of refine_levels: the uniform screening prunes the rest (the summary's refine.rule and "
                         "refine.pruned say how many, and by_topology's best_screen_rank flags a best found at the "
                         "cut), the stage stores H_err and ranks each topology's best with its error and ties "
                         "(--refine-tol alone: 0.01)")
    pl.add_argument("--asymmetric", action="store_true", help="sweep pairs of different finger designs")
    pl.add_argument("--per-valid-pose", action="store_true",
                    help="rank by H divided by each design's own count of valid poses (the definition before "
                         "2026-12) instead of by the workspace size, the palm-free grid poses (the default, as in "
                         "the dissertation); both are stored either way (H and H_per_valid / H_workspace)")
    pl.add_argument("--containment", action="store_true",
                    help="also require the object inside the grasp polygon for a non-zero cage strength "
                         "(default: the dissertation's gap rule alone)")
    add_run_options(pl)
    pl.set_defaults(func=run_planar, batch_size=2)
    from cagekit.cli import cmd_sweep_passive

    cmd_sweep_passive.register(s)
    ex = add_command(s, "export", help="write a sweep's designs and scores as CSV (one row per design)",
                     description="Write the designs of a sweep store (any kind) as CSV: id, score, the "
                                 "design parameters and the per-design values (lists space-separated, "
                                 "undefined values empty, floats exact).",
                     epilog="example: cagekit sweep export planar.sqlite --out planar.csv", raw=False)
    ex.add_argument("store", help="SQLite results file of a sweep")
    ex.add_argument("--out", required=True, help="CSV file to write")
    ex.add_argument("--refine", action="store_true", help="write the planar refinement stage instead of the screening")
    ex.add_argument("--refine-tol", action="store_true",
                    help="write the planar refinement stage refined to a tolerance (sweep planar --refine-tol)")
    ex.add_argument("--json", action="store_true", help="print {\"rows\": N, \"out\": PATH} on stdout")
    ex.set_defaults(func=run_export)


def _topology(r: dict) -> str:
    return r["params"]["topology"] if "topology" in r["params"] else r["params"].get("pair", "?")


def _bests(rows: list[dict]) -> tuple[dict, dict | None]:
    """({topology: {"designs", "best_H", "best_id"}}, best row) of stored designs (ties: first id).

    Refined rows (a ``tol`` sweep: ``extra["H_err"]``) also give each topology's ``best_H_err`` and ``tied``: the
    other designs of the topology whose interval H +- H_err overlaps the best's, which are not ordered against it.
    """
    by: dict = {}
    best = None
    for r in rows:
        H = r["score"]
        e = by.setdefault(_topology(r), {"designs": 0, "best_H": None, "best_id": None})
        e["designs"] += 1
        if H is not None and (e["best_H"] is None or H > e["best_H"]):
            e["best_H"], e["best_id"] = H, r["id"]
        if H is not None and (best is None or H > best["score"]):
            best = r
    if any("H_err" in r.get("extra", {}) for r in rows):
        err = {r["id"]: r["extra"].get("H_err") for r in rows}
        for t, e in by.items():
            e["best_H_err"] = err.get(e["best_id"])
            e["tied"] = _tied(e["best_id"], [r for r in rows if _topology(r) == t])
    return by, best


def _tied(best_id, rows: list[dict]) -> list[str]:
    """Ids of ``rows`` whose interval score +- H_err overlaps that of ``best_id`` (an unknown error overlaps all)."""
    b = next((r for r in rows if r["id"] == best_id), None)
    if b is None:
        return []
    eb = b["extra"].get("H_err")
    out = []
    for r in rows:
        if r["id"] == best_id or r["score"] is None:
            continue
        e = r["extra"].get("H_err")
        if eb is None or e is None or r["score"] + e >= b["score"] - eb:
            out.append(r["id"])
    return out


def planar_summary(rows: list[dict], elapsed: float, refined: list[dict] | None = None,
                   refine_config: dict | None = None, timings: dict | None = None) -> dict:
    """The summary JSON of a planar sweep from its stored designs (:func:`cagekit.design.store.read_store`).

    With refinement-stage rows, ``best`` and each topology's ``best_H`` / ``best_id`` come from the
    refined scores; the screening's are kept as ``screen_best_H`` / ``screen_best_id``, and
    ``refine`` gives the stage's settings and size; with the stage's ``timings``
    (:func:`cagekit.design.store.read_timings`), ``refine.seconds_by_joints`` gives per joint count of the
    fingers the designs timed and the median and largest seconds per design.
    """
    by, best = _bests(rows)
    if refined:
        rby, best = _bests(refined)
        top = (refine_config or {}).get("refine_top")
        for t, e in by.items():
            r = rby.get(t, {"best_H": None, "best_id": None})
            e.update({"screen_best_H": e["best_H"], "screen_best_id": e["best_id"], "best_H": r["best_H"],
                      "best_id": r["best_id"]})
            e.update({k: r[k] for k in ("best_H_err", "tied") if k in r})
            if "best_H_err" in r and r["best_id"] is not None:
                e["best_screen_rank"] = _screen_rank(rows, t, r["best_id"])
                # a best found at the cut may have a better design just below it, pruned
                if (refine_config or {}).get("tol") is not None and top:
                    from cagekit.design.refine import cut_score

                    cut, pruned = cut_score(rows, t, top)
                    screen = next(x["score"] for x in rows if x["id"] == r["best_id"])
                    e["best_at_cut"] = bool(pruned and screen == cut)
                else:
                    e["best_at_cut"] = bool(top and e["best_screen_rank"] == top and e["designs"] > top)
    out = {"designs": len(rows), "elapsed_s": round(elapsed, 3), "best": None, "by_topology": by}
    if best is not None:
        out["best"] = {"id": best["id"], **best["params"], "H": best["score"]}
        if "H_err" in best.get("extra", {}):
            out["best"].update({"H_err": best["extra"]["H_err"], "tied": _tied(best["id"], refined or rows),
                                "tol": best["extra"].get("tol")})
    if refined:
        out["refine"] = {"designs": len(refined), "top": (refine_config or {}).get("refine_top"),
                         "per_joint": (refine_config or {}).get("per_joint")}
        if (refine_config or {}).get("tol") is not None:
            from cagekit.design.refine import candidates

            k = refine_config["refine_top"]
            kept = len(candidates(rows, k, ties=True))  # the stage's designs once complete (``designs``: so far)
            out["refine"].update({"tol": refine_config["tol"], "candidates": kept, "pruned": len(rows) - kept,
                                  "rule": f"the {k} best designs of each topology by the uniform screening's H "
                                          f"({refine_config.get('per_joint')} set points per joint), and every "
                                          f"design tied with the {k}th, are refined to tol "
                                          f"{refine_config['tol']:g}; the other {len(rows) - kept} of "
                                          f"{len(rows)} are pruned"})
        if timings:
            out["refine"]["seconds_by_joints"] = seconds_by_joints(refined, timings)
    return out


def seconds_by_joints(rows: list[dict], timings: dict) -> dict:
    """{joints per finger (str): {"designs", "median_s", "max_s"}} over the ``rows`` with a time in ``timings``."""
    import numpy as np

    by: dict[str, list[float]] = {}
    for r in rows:
        if r["id"] in timings:
            by.setdefault(str(len(_topology(r))), []).append(float(timings[r["id"]]))
    return {k: {"designs": len(v), "median_s": round(float(np.median(v)), 3), "max_s": round(max(v), 3)}
            for k, v in sorted(by.items())}


def _screen_rank(rows: list[dict], topology: str, design_id: str) -> int:
    """1-based rank of ``design_id`` among the screened designs of ``topology`` (the refinement stage's order:
    :func:`cagekit.design.refine.candidates`)."""
    from cagekit.design.refine import candidates

    ranked = [i for i, p in candidates([r for r in rows if _topology(r) == topology], len(rows))]
    return ranked.index(design_id) + 1


def planar_design_memory(params: dict, config: dict, threads: int) -> int:
    """Peak bytes of scoring one planar design (symmetric, or an asymmetric pair) of a sweep's ``config``
    with ``threads`` compiled-kernel threads (:func:`cagekit.metrics.memory.planar_run_bytes`, the
    sweep's scorer: palm-free poses only, one object's field held while the next is computed)."""
    if "pair" in params:
        joints = tuple(len(t) for t in params["pair"].split("|"))
        mirrored = False
    else:
        joints = (len(params["topology"]),) * 2
        mirrored = True
    if config.get("tol") is not None:  # a refined sweep's round 0 is the adaptive start grid
        from cagekit.metrics.adaptive import START_PER_JOINT

        config = dict(config, per_joint={str(n): START_PER_JOINT.get(n, 4) for n in set(joints)})
    key = json.dumps({k: config.get(k) for k in ("objects", "nx", "ny", "nbeta", "per_joint", "engine_sizes")},
                     sort_keys=True)
    return _planar_memory(joints, mirrored, key, int(threads))


@functools.lru_cache(maxsize=256)
def _planar_memory(joints: tuple, mirrored: bool, key: str, threads: int) -> int:
    import math

    from cagekit.design.planar import study_grid
    from cagekit.geometry.shapes import parse_object
    from cagekit.metrics.memory import FingerSize, planar_run_bytes
    from cagekit.metrics.scores import gradient_dims

    cfg = json.loads(key)
    per = cfg["per_joint"]
    fingers = []
    for n in joints:
        pj = int(per[str(n)]) if isinstance(per, dict) else int(per)
        sizes = cfg["engine_sizes"][str(n)]
        fingers.append(FingerSize(pj ** n, n, math.prod(int(s) + min(pj, 16) for s in sizes), n))
    objects = []
    for spec in cfg["objects"]:
        shape = parse_object(spec)
        g = study_grid(shape, cfg["nx"], cfg["ny"], cfg["nbeta"])
        objects.append((g.size, gradient_dims(shape, g)))
    return planar_run_bytes(fingers, objects, threads=threads, mirrored=mirrored, palm_poses=False,
                            hold_previous=True)


def run_planar(args) -> int:
    import time

    from cagekit.design.planar import load_planar_config, score_planar_batch
    from cagekit.design.store import read_store, read_timings
    from cagekit.design.sweep import run_sweep
    from cagekit.errors import UserError

    check_run_args(args)
    topo = tuple(t.strip().upper() for t in args.topologies.split(",")) if args.topologies else None
    if args.refine_top is not None and args.refine_top < 0:
        raise UserError(f"must be an integer >= 0 (0: no refinement stage), got {args.refine_top}",
                        source="--refine-top")
    cfg = load_planar_config(args.config, topologies=topo, per_joint=args.per_joint,
                             asymmetric=True if args.asymmetric else None, refine_top=args.refine_top,
                             normalisation="per_valid_pose" if args.per_valid_pose else None,
                             containment=True if args.containment else None, tol=args.tol,
                             refine_tol=args.refine_tol)
    if cfg.refine_tol is not None and cfg.refine_top == 0:
        raise UserError("refines the refinement stage's candidates; --refine-top 0 leaves none (give K >= 1)",
                        source="--refine-tol")
    if cfg.tol is not None and cfg.refine_top > 0:
        if args.refine_top:
            raise UserError("the refinement stage re-scores with finer uniform inputs, which a refined sweep (--tol) "
                            "does not need: drop --refine-top or give 0", source="--refine-top")
        import dataclasses

        cfg = dataclasses.replace(cfg, refine_top=0)
    if cfg.asymmetric:
        from cagekit.design.asymmetric import asymmetric_designs, score_asymmetric_batch

        designs = [(d.id, d.params()) for d in asymmetric_designs(cfg)]
        scorer = score_asymmetric_batch
    else:
        designs = [(d.id, d.params()) for d in cfg.designs()]
        scorer = score_planar_batch
    if not cfg.asymmetric and cfg.refine_top > 0 and not args.scheduler:
        # The refinement stage's finer inputs, checked before the screening starts (its designs are each
        # topology's best, so the largest estimate over the topologies bounds it).
        from cagekit.design.sweep import check_local_memory, design_memory, local_threads

        need = design_memory(designs, cfg.refine_dict(), planar_design_memory, local_threads(args.workers))
        check_local_memory(need, cfg.refine_top * len(cfg.topologies), args.workers, source="--config",
                           lower="refine_levels in --config (the refinement stage's set points per joint), or skip "
                                 "the stage with --refine-top 0")
    t0 = time.perf_counter()
    run = dict(workers=args.workers, scheduler=args.scheduler, resume=args.resume, batch_size=args.batch_size,
               progress=not args.no_progress, memory=planar_design_memory,
               memory_option="--per-joint (the set points per joint; refine_levels for the refinement stage)",
               time_each=True)
    first = run_sweep("planar-asymmetric" if cfg.asymmetric else "planar", designs, scorer, args.out, cfg.to_dict(),
                      limit=args.limit, **run)
    rows = read_store(args.out)[1]
    refined, rconf, timings = None, None, None
    left = None if args.limit is None else args.limit - first.computed
    # The refinement stage needs the whole screening (its candidates are each topology's best).
    if not cfg.asymmetric and cfg.refine_top > 0 and len(rows) == len(designs) and (left is None or left > 0):
        from cagekit.design.refine import candidates

        rconf = cfg.refine_dict()
        run["resume"] = True  # the file exists now; the stage itself is new or resumed under its own hash
        stage = "refine_tol" if cfg.refine_tol is not None else "refine"
        kept = candidates(rows, cfg.refine_top, ties=cfg.refine_tol is not None)
        run_sweep("planar", kept, scorer, args.out, rconf, limit=left, stage=stage,
                  **run)
        refined = read_store(args.out, stage)[1]
        timings = read_timings(args.out, stage)
    summary = planar_summary(rows, time.perf_counter() - t0, refined, rconf, timings)
    if args.json:
        print(json.dumps(summary))
    else:
        b = summary["best"]
        print(f"{summary['designs']} designs in {args.out} ({summary['elapsed_s']:.1f} s)")
        if "refine" in summary:
            from cagekit.design.refine import describe_levels

            r = summary["refine"]
            if "tol" in r:
                print(f"refined: {r['designs']} designs to tol {r['tol']:g} ({r['pruned']} pruned by the screening)")
            else:
                print(f"refined: {r['designs']} designs with {describe_levels(r['per_joint'])}")
            for j, t in r.get("seconds_by_joints", {}).items():
                print(f"  {j}-joint fingers: {t['designs']} designs timed, median {t['median_s']:.1f} s, "
                      f"max {t['max_s']:.1f} s per design")
        if b:
            err = f" +- {b['H_err']:.2g}" if b.get("H_err") is not None else ""
            tied = f" (tied with {', '.join(b['tied'])})" if b.get("tied") else ""
            print(f"best: {b['id']}  H = {b['H']:.6g}{err}{tied}")
    return 0


def run_export(args) -> int:
    from cagekit.cli._args import check_output_path
    from cagekit.design.export import write_csv

    check_output_path(args.out, "--out")
    if args.refine and args.refine_tol:
        from cagekit.errors import UserError

        raise UserError("give one stage: --refine (uniform inputs) or --refine-tol (refined to a tolerance)",
                        source="--refine-tol")
    stage = "refine" if args.refine else "refine_tol" if args.refine_tol else ""
    n = write_csv(args.store, args.out, stage, missing_stage_error=True)
    print(json.dumps({"rows": n, "out": str(args.out)}) if args.json else f"{n} designs written to {args.out}")
    return 0
