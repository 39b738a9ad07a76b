"""``cagekit sweep planar|passive|export``: resumable design sweeps on a process pool or a Dask cluster,
and their stores as CSV."""

from __future__ import annotations

import argparse
import json


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, help="SQLite results file (written as designs complete)")
    p.add_argument("--workers", type=int, default=None, help="local worker processes (default: CPU count)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on the Dask distributed cluster at ADDRESS (e.g. tcp://10.0.0.5:8786)")
    p.add_argument("--resume", action="store_true", help="continue the sweep stored in --out, skipping done designs")
    p.add_argument("--limit", type=int, default=None, help="stop after this many new designs")
    p.add_argument("--batch-size", type=int, help="designs per task")
    p.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def register(sub) -> None:
    p = sub.add_parser("sweep", help="design-space sweeps (planar topologies, passive caging)",
                       description="Resumable design sweeps; results go to SQLite as they complete.")
    s = p.add_subparsers(dest="sweep_kind", metavar="KIND")
    pl = s.add_parser("planar", help="planar two-finger topologies scored with the caging manipulability H",
                      description="Sweep the symmetric planar hand designs of SPEC section 7 (14 topologies, "
                                  "p, d, phi) and score each with H over 5 circles and 5 squares.")
    pl.add_argument("--topologies", default=None, help="comma-separated subset, e.g. RR,RRR,PRR (default all 14)")
    pl.add_argument("--config", default=None, help="YAML file overriding study settings (p_values, d_values, "
                                                  "phi_values, objects, nx, ny, nbeta, per_joint)")
    pl.add_argument("--per-joint", type=int, default=None, help="set points per joint (default 4)")
    pl.add_argument("--asymmetric", action="store_true", help="sweep pairs of different finger designs")
    _common(pl)
    pl.set_defaults(func=run_planar, batch_size=2)
    from cagekit.cli import cmd_sweep_passive

    cmd_sweep_passive.register(s, _common)
    ex = s.add_parser("export", help="write a sweep's designs and scores as CSV (one row per design)",
                      description="Write the designs of a sweep store (any kind) as CSV: id, score, the "
                                  "design parameters and the per-design values (lists space-separated, "
                                  "undefined values empty, floats exact).",
                      epilog="example: cagekit sweep export planar.sqlite --out planar.csv")
    ex.add_argument("store", help="SQLite results file of a sweep")
    ex.add_argument("--out", required=True, help="CSV file to write")
    ex.add_argument("--json", action="store_true", help="print {\"rows\": N, \"out\": PATH} on stdout")
    ex.set_defaults(func=run_export)
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])


def planar_summary(rows: list[dict], elapsed: float) -> dict:
    """The summary JSON of a planar sweep from its stored designs (:func:`cagekit.design.store.read_store`)."""
    by: dict = {}
    best = None
    for r in rows:
        t = r["params"]["topology"] if "topology" in r["params"] else r["params"].get("pair", "?")
        H = r["score"]
        e = by.setdefault(t, {"designs": 0, "best_H": None, "best_id": None})
        e["designs"] += 1
        if H is not None and (e["best_H"] is None or H > e["best_H"]):
            e["best_H"], e["best_id"] = H, r["id"]
        if H is not None and (best is None or H > best["score"]):
            best = r
    out = {"designs": len(rows), "elapsed_s": round(elapsed, 3), "best": None, "by_topology": by}
    if best is not None:
        out["best"] = {"id": best["id"], **best["params"], "H": best["score"]}
    return out


def run_planar(args) -> int:
    import time

    from cagekit.design.planar import load_planar_config, score_planar_batch
    from cagekit.design.store import read_store
    from cagekit.design.sweep import run_sweep
    from cagekit.errors import UserError

    topo = tuple(t.strip().upper() for t in args.topologies.split(",")) if args.topologies else None
    cfg = load_planar_config(args.config, topologies=topo, per_joint=args.per_joint,
                             asymmetric=True if args.asymmetric else None)
    if args.workers is not None and args.workers < 1:
        raise UserError("must be >= 1", source="--workers")
    if cfg.asymmetric:
        from cagekit.design.asymmetric import asymmetric_designs, score_asymmetric_batch

        designs = [(d.id, d.params()) for d in asymmetric_designs(cfg)]
        scorer = score_asymmetric_batch
    else:
        designs = [(d.id, d.params()) for d in cfg.designs()]
        scorer = score_planar_batch
    t0 = time.perf_counter()
    run_sweep("planar-asymmetric" if cfg.asymmetric else "planar", designs, scorer, args.out, cfg.to_dict(),
              workers=args.workers, scheduler=args.scheduler, resume=args.resume, batch_size=args.batch_size,
              progress=not args.no_progress, limit=args.limit)
    summary = planar_summary(read_store(args.out)[1], time.perf_counter() - t0)
    if args.json:
        print(json.dumps(summary))
    else:
        b = summary["best"]
        print(f"{summary['designs']} designs in {args.out} ({summary['elapsed_s']:.1f} s)")
        if b:
            print(f"best: {b['id']}  H = {b['H']:.6g}")
    return 0


def run_export(args) -> int:
    from cagekit.design.export import write_csv

    n = write_csv(args.store, args.out)
    print(json.dumps({"rows": n, "out": str(args.out)}) if args.json else f"{n} designs written to {args.out}")
    return 0
