"""Convergence of the refinement stage of the planar sweep (issue 5).  Prints JSON lines, then a summary.

The refinement stage re-scores the ``--top`` best screened designs of each topology with finer
actuation inputs (:mod:`cagekit.design.refine`).  This script scores those candidates at each
``--levels`` map (set points per joint by joints per finger, e.g. ``1=25,2=13,3=7``) and reports,
per level, each topology's best candidate, the ranking of the topologies and the overall best
design, so that two successive levels can be compared.  Every finished (design, per_joint) is one
JSON line, also appended to ``--rows`` (rows already there, or in ``--seed`` files, are not
recomputed: the script resumes).

Usage: python benchmarks/convergence_refine.py SWEEP.sqlite --levels 1=25,2=13,3=7 1=49,2=25,3=13
       [--top 3] [--workers 2] [--rows refine_rows.jsonl] [--seed docs/planar_input_convergence.jsonl]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from convergence_inputs import _score  # noqa: E402  (the same row per (design, per_joint); benchmarks/ is on sys.path)

from cagekit.design.executors import run_items  # noqa: E402
from cagekit.design.refine import candidates  # noqa: E402
from cagekit.design.store import read_store  # noqa: E402


def _levels(text: str) -> dict:
    return {k: int(v) for k, v in (kv.split("=") for kv in text.split(","))}


def _read_rows(paths) -> dict:
    rows = {}
    for p in paths:
        if p and Path(p).is_file():
            for line in Path(p).read_text().splitlines():
                r = json.loads(line)
                if "id" in r and "per_joint" in r:
                    rows[(r["id"], r["per_joint"])] = r
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep")
    ap.add_argument("--levels", nargs="+", type=_levels, required=True)
    ap.add_argument("--top", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rows", default="refine_rows.jsonl")
    ap.add_argument("--seed", nargs="*", default=[])
    a = ap.parse_args()
    meta, screened = read_store(a.sweep)
    config = meta["config"]
    cands = candidates(screened, a.top)
    screen = {r["id"]: r["score"] for r in screened}
    have = _read_rows([a.rows, *a.seed])
    items = []
    for lv in a.levels:
        for did, params in cands:
            k = lv[str(len(params["topology"]))]
            if (did, k) not in have and all(it[0][0] != did or it[1]["per_joint"] != k for it in items):
                items.append(((did, params), {**config, "per_joint": k}))
    items.sort(key=lambda it: -it[1]["per_joint"] ** len(it[0][1]["topology"]))  # longest first
    t0 = time.perf_counter()
    with open(a.rows, "a") as fh:
        for _, r in run_items(_score, items, workers=a.workers):
            have[(r["id"], r["per_joint"])] = r
            fh.write(json.dumps(r) + "\n")
            fh.flush()
            print(json.dumps(r), flush=True)
    levels = []
    for lv in a.levels:
        per: dict = {}
        for did, params in cands:
            t = params["topology"]
            r = have[(did, lv[str(len(t))])]
            e = per.setdefault(t, {"best_id": None, "best_H": None, "candidates": {}})
            e["candidates"][did] = r["H"]
            if e["best_H"] is None or r["H"] > e["best_H"] or (r["H"] == e["best_H"] and did < e["best_id"]):
                e["best_id"], e["best_H"] = did, r["H"]
        ranking = sorted(per, key=lambda t: (-per[t]["best_H"], t))
        best = max(per.values(), key=lambda e: e["best_H"])
        levels.append({"levels": lv, "ranking": ranking, "best_id": best["best_id"], "best_H": best["best_H"],
                       "by_topology": per})
    same = [levels[i]["ranking"] == levels[i + 1]["ranking"] and levels[i]["best_id"] == levels[i + 1]["best_id"]
            for i in range(len(levels) - 1)]
    winners = [[t for t in levels[i]["by_topology"]
                if levels[i]["by_topology"][t]["best_id"] != levels[i + 1]["by_topology"][t]["best_id"]]
               for i in range(len(levels) - 1)]
    topos = {p["topology"] for _, p in cands}
    screen_rank = sorted(topos, key=lambda t: -max(screen[d] or 0 for d, p in cands if p["topology"] == t))
    print(json.dumps({"benchmark": "sweep_refine_convergence", "top": a.top,
                      "elapsed_s": round(time.perf_counter() - t0, 1), "screen_ranking": screen_rank,
                      "levels": levels, "same_ranking_and_best": same, "topologies_whose_best_changes": winners}))


if __name__ == "__main__":
    main()
