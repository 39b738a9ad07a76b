"""Is the spatial refined radius's error estimate honest?  Per hand and cube, the refined M_avg's poses (the test
workspace) of largest radius against uniform grids with the same exact forces (:mod:`cagekit.spatial.envelope`).

With exact forces every radius is the radius of a subset of the continuous force set, so it is a lower bound of the
continuous radius; a uniform grid's radius above ``r + err`` proves the estimate wrong.  Per pose the check passes
when ``uniform <= r + err``; ``within_1pct`` when ``r >= 0.99 * uniform``.  The uniform grid's inputs per actuator
depend on the summand's actuators (``--per-actuator``, default 1: 129, 2: 65, 3: 33, 4: 17, 5: 9), so that no
summand has more than ~85,000 inputs.

Prints and appends one JSON line per (hand, cube, pose); resumable (rows already in ``--out`` are skipped).  With
``--reference FILE`` (an earlier run's lines) a pose's uniform radius is taken from FILE where it has the same hand,
cube, pose and grid: it depends on neither the refinement nor its settings, only on the pose, the engine sizes and
the grid.

Usage: python benchmarks/spatial_honesty.py [--hands spatial:model_qf ...] [--poses 2] [--tol 0.02]
       [--out runs/spatial_honesty.jsonl] [--reference docs/spatial_honesty_2026-12.jsonl]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from cagekit.spatial.engine import default_sizes  # noqa: E402
from cagekit.spatial.field import Workspace, compute_spatial_field  # noqa: E402
from cagekit.spatial.metric import DEFAULT_OBJECTS  # noqa: E402
from cagekit.spatial.objects import parse_solid  # noqa: E402
from cagekit.spatial.refine import MAX_ROUNDS, refined_object  # noqa: E402
from cagekit.spatial.refine_pose import PoseRefiner6, summands  # noqa: E402
from spatial_refined import load, rows_done  # noqa: E402  (this folder: run as python benchmarks/spatial_honesty.py)

GRID = {1: 129, 2: 65, 3: 33, 4: 17, 5: 9}
HANDS = ["spatial:model_qf", "spatial:model_q", "spatial:model_o", "spatial:model_of", "spatial:model_b",
         "spatial:allegro"]


def grid_size(hand) -> int:
    """The uniform grid's inputs per actuator for ``hand``: GRID by its largest summand's actuator count."""
    return GRID.get(max(len(sm.lo) for sm in summands(hand)), 5)


def uniform_radius(fld, p: int, hand, sizes) -> float:
    """The exact-force radius at flat pose p of the uniform grid of :func:`grid_size` inputs per actuator."""
    pr = PoseRefiner6(fld, p, 0.0, {"per_joint": grid_size(hand), "sizes": sizes, "facets": 8, "top": 2,
                                    "explore": 0, "max_level": 10, "forces": "envelope"})
    return float(pr.r[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hands", nargs="+", default=HANDS)
    ap.add_argument("--objects", nargs="+", default=list(DEFAULT_OBJECTS))
    ap.add_argument("--poses", type=int, default=2, help="poses of largest refined radius per hand and cube")
    ap.add_argument("--tol", type=float, default=0.02)
    ap.add_argument("--out", default="runs/spatial_honesty.jsonl")
    ap.add_argument("--reference", default=None, help="an earlier run's JSON lines whose uniform radii are reused")
    a = ap.parse_args()
    out = Path(a.out)
    done = rows_done(out, lambda d: (d["hand"], d["object"]))
    known = {}
    if a.reference:
        for line in Path(a.reference).read_text().splitlines():
            d = json.loads(line)
            if d.get("pose") is not None:
                known[(d["hand"], d["object"], d["pose"], d["uniform_per_actuator"])] = d["uniform_r"]
    for ref in a.hands:
        hand = load(ref)
        if any(getattr(f, "coupling", None) is not None for f in hand.fingers):
            print(json.dumps({"hand": ref, "skipped": "tendon-coupled fingers have no exact forces"}), flush=True)
            continue
        sizes = [default_sizes(f, 1500) for f in hand.fingers]
        for spec in a.objects:
            if (ref, spec) in done:
                continue
            solid = parse_solid(spec)
            ws = Workspace.study(solid, n=(3, 3, 2), n_orient=2)
            t = time.perf_counter()
            res = refined_object(hand, solid, ws, tol=a.tol, per_joint=3, sizes=sizes)
            t_ref = time.perf_counter() - t
            fld = compute_spatial_field(hand, solid, ws, per_joint=3, tendon_inputs=3, sizes=sizes, independent=True)
            rad = np.nan_to_num(res.radius, nan=0.0)
            picks = [int(p) for p in np.argsort(-rad, kind="stable")[:a.poses] if rad[p] > 0]
            rows = []
            for p in picks:
                t = time.perf_counter()
                N = grid_size(hand)
                reused = (ref, spec, p, N) in known
                ru = known[(ref, spec, p, N)] if reused else uniform_radius(fld, p, hand, sizes)
                r, e = float(res.radius[p]), float(res.radius_err[p])
                rows.append({"hand": ref, "object": spec, "pose": p, "r": r, "err": e,
                             "converged": bool(res.radius_err[p] <= a.tol * max(r, 1e-300)), "rounds": int(res.rounds[p]),
                             "uniform_per_actuator": N, "uniform_r": ru, "honest": bool(ru <= r + e),
                             "within_1pct": bool(r >= 0.99 * ru), "uniform_seconds": round(time.perf_counter() - t, 1),
                             "refine_seconds_object": round(t_ref, 1), "tol": a.tol,
                             "uniform_reused": reused, "unconverged_poses": res.n_unconverged,
                             "object_M_avg": res.m_avg, "object_M_avg_err": res.m_avg_err,
                             "object_converged": res.converged, "max_rounds": MAX_ROUNDS})
            if not rows:
                rows = [{"hand": ref, "object": spec, "pose": None, "note": "no pose of positive radius",
                         "refine_seconds_object": round(t_ref, 1), "tol": a.tol, "object_M_avg": res.m_avg,
                         "object_M_avg_err": res.m_avg_err, "object_converged": res.converged,
                         "max_rounds": MAX_ROUNDS}]
            with out.open("a") as fh:
                for row in rows:
                    print(json.dumps(row), flush=True)
                    fh.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
