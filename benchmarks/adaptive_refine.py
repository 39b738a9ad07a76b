"""Adaptive per-pose refinement of the planar scores (issue 17) against uniform grids of inputs.  Prints JSON.

For each design and object (the study's pose grid and engine sizes): :func:`cagekit.metrics.adaptive.refined_scores`
at each ``--tol`` (seconds, set points per finger and pose, H_O and the mean radii with their estimates), and
:func:`cagekit.metrics.scores.field_scores` of uniform grids of ``--uniform`` set points per joint (the engine in
the same ``independent`` mode as the refinement), with seconds, values and their relative gap to the refined
score at the finest tolerance.  A uniform level "reaches" the refined score when it is within that
tolerance of it.

Usage: python benchmarks/adaptive_refine.py [--designs RRP-p0.250-d0.400-phi1.571 RR-p0.500-d0.400]
       [--objects circle:radius=0.275 square:side=0.55] [--tol 0.02 0.01] [--uniform 7 13] [--nx 24 --ny 12 --nbeta 6]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")


from cagekit.design.planar import PlanarConfig, study_grid  # noqa: E402
from cagekit.energy.field import compute_field, setpoint_grid  # noqa: E402
from cagekit.geometry.shapes import parse_object  # noqa: E402
from cagekit.metrics.adaptive import refined_scores  # noqa: E402
from cagekit.metrics.scores import field_scores  # noqa: E402


def _rel(a: float, b: float) -> float | None:
    return None if b == 0 else round((a - b) / b, 5)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--designs", nargs="+", default=["RRP-p0.250-d0.400-phi1.571", "RR-p0.500-d0.400"])
    ap.add_argument("--objects", nargs="+", default=["circle:radius=0.275", "square:side=0.55"])
    ap.add_argument("--tol", type=float, nargs="+", default=[0.02, 0.01])
    ap.add_argument("--uniform", type=int, nargs="*", default=[7, 13])
    ap.add_argument("--nx", type=int, default=24)
    ap.add_argument("--ny", type=int, default=12)
    ap.add_argument("--nbeta", type=int, default=6)
    a = ap.parse_args()
    cfg = PlanarConfig()
    designs = {d.id: d for d in cfg.designs()}
    rows = []
    for did in a.designs:
        hand = designs[did].hand()
        sizes = [tuple(cfg.engine_sizes[str(f.n_joints)]) for f in hand.fingers]
        for obj in a.objects:
            shape = parse_object(obj)
            grid = study_grid(shape, a.nx, a.ny, a.nbeta)
            row = {"design": did, "object": obj, "engine_sizes": sizes, "refined": {}, "uniform": {}}
            for tol in sorted(a.tol, reverse=True):
                t, c = time.perf_counter(), time.process_time()
                res = refined_scores(hand, shape, grid, tol=tol, sizes=sizes)
                item = res.to_dict()
                item["cpu_s"] = round(time.process_time() - c, 2)
                item["wall_s"] = round(time.perf_counter() - t, 2)
                row["refined"][str(tol)] = item
                print(f"{did} {obj} tol {tol}: H_O {res.H_O:.5g} +- {res.H_O_err:.2g}, M {res.mean_radius:.5g} "
                      f"+- {res.mean_radius_err:.2g}, {item['cpu_s']} s cpu", file=sys.stderr)
            best = row["refined"][str(min(a.tol))]
            for k in a.uniform:
                t, c = time.perf_counter(), time.process_time()
                fld = compute_field(hand, shape, grid, finger_setpoints=setpoint_grid(hand, k), displaced=True,
                                    sizes=sizes, palm_poses=False, independent=True)
                s = field_scores(fld)
                u = {"per_joint": k, "setpoints_per_finger": len(fld.finger_setpoints[0]), "H_O": s.H_O,
                     "mean_radius": s.mean_radius, "mean_cage_radius": s.mean_cage_radius, "Q_valid": s.Q_valid,
                     "cpu_s": round(time.process_time() - c, 2), "wall_s": round(time.perf_counter() - t, 2),
                     "H_O_vs_refined": _rel(s.H_O, best["H_O"]),
                     "mean_radius_vs_refined": _rel(s.mean_radius, best["mean_radius"])}
                u["reaches_refined"] = bool(u["H_O_vs_refined"] is not None and abs(u["H_O_vs_refined"]) <= min(a.tol)
                                            and abs(u["mean_radius_vs_refined"] or 0.0) <= min(a.tol))
                row["uniform"][str(k)] = u
                print(f"   uniform {k}: H_O {s.H_O:.5g} M {s.mean_radius:.5g}, {u['cpu_s']} s cpu", file=sys.stderr)
                del fld
            rows.append(row)
    print(json.dumps({"benchmark": "adaptive_refine", "nx": a.nx, "ny": a.ny, "nbeta": a.nbeta,
                      "numba_threads": os.environ.get("NUMBA_NUM_THREADS"), "rows": rows}, default=float))


if __name__ == "__main__":
    main()
