"""Convergence of H in the actuation-input resolution, per topology (issue 5).  Prints JSON lines, then a summary.

For the best design of each topology in a finished sweep, H (and the no-caging H_free) is recomputed with
``per_joint`` = 4, 7, 13 (and 25 for fingers of one or two joints): nested grids (input spacing 1/3,
1/6, 1/12, 1/24 of each joint's range), so each level's inputs contain the previous level's.  Each
finished (design, level) prints one JSON line; the last line is a summary with the ranking of the
topologies at every level and, per design, the observed convergence order and a Richardson estimate
of the limit from the last three levels.

Usage: python benchmarks/convergence_inputs.py SWEEP.sqlite [--levels 4 7 13] [--levels-2 4 7 13 25]
       [--topologies RRP,RR] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from cagekit.design.executors import run_items  # noqa: E402
from cagekit.design.planar import score_planar_batch  # noqa: E402
from cagekit.design.store import SweepStore  # noqa: E402

def _score(arg):
    (did, params), config = arg
    t = time.perf_counter()
    r = score_planar_batch([(did, params)], config)[0]
    return {"id": did, "topology": params["topology"], "per_joint": config["per_joint"], "H": r.score,
            "H_free": r.extra.get("H_free"), "s": round(time.perf_counter() - t, 2)}


def richardson(h: list[float], v: list[float]) -> tuple[float | None, float | None]:
    """(order, limit) from the last three levels of a nested sequence with spacings halving (or better)."""
    if len(v) < 3:
        return None, None
    (h1, h2, h3), (v1, v2, v3) = h[-3:], v[-3:]
    d1, d2 = v2 - v1, v3 - v2
    if d1 == 0 or d2 == 0 or d1 * d2 < 0:
        return None, v3
    p = math.log(abs(d1 / d2)) / math.log(h1 / h2)
    r = (h2 / h3) ** p
    return p, v3 + d2 / (r - 1.0) if r > 1.0 else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep")
    ap.add_argument("--levels", type=int, nargs="+", default=[4, 7, 13], help="per_joint levels, 3-joint fingers")
    ap.add_argument("--levels-2", type=int, nargs="+", default=[4, 7, 13, 25], help="levels for 1-2 joints")
    ap.add_argument("--topologies", default=None)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    store = SweepStore.open(a.sweep)
    config = store.meta()["config"]
    best: dict[str, dict] = {}
    for d in store.designs():
        t = d["params"]["topology"]
        if d["score"] is not None and (t not in best or d["score"] > best[t]["score"]):
            best[t] = d
    topos = a.topologies.split(",") if a.topologies else sorted(best)
    items = []
    for t in topos:
        for k in (a.levels if len(t) == 3 else a.levels_2):
            items.append(((best[t]["id"], best[t]["params"]), {**config, "per_joint": k}))
    items.sort(key=lambda it: -it[1]["per_joint"] ** len(it[0][1]["topology"]))  # longest first
    rows = []
    t0 = time.perf_counter()
    for _, r in run_items(_score, items, workers=a.workers):
        rows.append(r)
        print(json.dumps(r), flush=True)
    per: dict[str, dict] = {}
    for t in topos:
        rs = sorted((r for r in rows if r["topology"] == t), key=lambda r: r["per_joint"])
        h = [1.0 / (r["per_joint"] - 1) for r in rs]
        order, limit = richardson(h, [r["H"] for r in rs])
        per[t] = {"id": best[t]["id"], "per_joint": [r["per_joint"] for r in rs], "H": [r["H"] for r in rs],
                  "H_free": [r["H_free"] for r in rs], "seconds": [r["s"] for r in rs],
                  "order": order, "H_limit": limit}
    levels = sorted({k for v in per.values() for k in v["per_joint"]})
    ranking = {}
    for k in levels:
        vals = {t: v["H"][v["per_joint"].index(k)] for t, v in per.items() if k in v["per_joint"]}
        ranking[str(k)] = sorted(vals, key=lambda t: (-vals[t], t))
    lim = {t: v["H_limit"] for t, v in per.items() if v["H_limit"] is not None}
    print(json.dumps({"benchmark": "sweep_input_convergence", "elapsed_s": round(time.perf_counter() - t0, 1),
                      "by_topology": per, "ranking": ranking,
                      "ranking_limit": sorted(lim, key=lambda t: (-lim[t], t))}))


if __name__ == "__main__":
    main()
