"""Convergence check of the planar design sweep's resolution settings (issue 5).  Prints one JSON object.

The sweep's scores depend on two resolutions: the actuation inputs per joint (``per_joint``, the
Cartesian product of each joint's discretised range) and the fast engine's joint grid
(``engine_sizes``).  This script takes the candidates of a finished default sweep -- the best
``--per-topology`` designs of every topology and the ``--top`` best overall -- and re-scores them
with each refinement:

* more set points per joint (``--per-joint``, default 5 and 7 against the sweep's 4: 125 and 343 instead
  of 64 inputs per 3-joint finger; 7 values contain the 4 of the default, so its hulls can only grow);
* a finer engine grid (the interactive defaults: 513 / 97 x 49 / 49 x 25 x 25).

It reports, for each setting, the best design among the candidates, the ranking of the topologies
by their best candidate's H, whether both are unchanged, and the relative change of H per design.
A design outside the candidates could only overtake if its score moved by more than the gap to the
candidates, which the relative changes bound in practice.

Usage: python benchmarks/convergence_sweep.py SWEEP.sqlite [--per-topology 3] [--top 10] [--per-joint 5 7]
       [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from functools import partial

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from cagekit.design.executors import run_items  # noqa: E402
from cagekit.design.planar import score_planar_batch  # noqa: E402
from cagekit.design.store import SweepStore  # noqa: E402

FINE_SIZES = {"1": [513], "2": [97, 49], "3": [49, 25, 25]}


def candidates(designs: list[dict], per_topology: int, top: int) -> list[dict]:
    ranked = sorted(designs, key=lambda d: (-(d["score"] or 0.0), d["id"]))
    chosen = {d["id"]: d for d in ranked[:top]}
    by_topo: dict[str, list[dict]] = {}
    for d in ranked:
        by_topo.setdefault(d["params"]["topology"], []).append(d)
    for ds in by_topo.values():
        for d in ds[:per_topology]:
            chosen[d["id"]] = d
    return sorted(chosen.values(), key=lambda d: d["id"])


def rescore(cands: list[dict], config: dict, workers: int) -> dict[str, float]:
    items = [[(d["id"], d["params"])] for d in cands]
    out = {}
    for _, res in run_items(partial(score_planar_batch, config=config), items, workers=workers):
        out[res[0].id] = res[0].score
    return out


def summary(scores: dict[str, float], topo: dict[str, str]) -> dict:
    best = max(sorted(scores), key=lambda i: scores[i])
    best_by_topo: dict[str, tuple[float, str]] = {}
    for i, s in scores.items():
        t = topo[i]
        if t not in best_by_topo or s > best_by_topo[t][0]:
            best_by_topo[t] = (s, i)
    ranking = sorted(best_by_topo, key=lambda t: (-best_by_topo[t][0], t))
    return {"best": best, "best_H": scores[best], "topology_ranking": ranking,
            "best_by_topology": {t: {"id": best_by_topo[t][1], "H": best_by_topo[t][0]} for t in ranking}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep")
    ap.add_argument("--per-topology", type=int, default=3)
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--per-joint", type=int, nargs="+", default=[5, 7])
    ap.add_argument("--no-fine-grid", action="store_true", help="skip the finer engine grid")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    store = SweepStore.open(a.sweep)
    config = store.meta()["config"]
    designs = [d for d in store.designs() if d["score"] is not None]
    cands = candidates(designs, a.per_topology, a.top)
    topo = {d["id"]: d["params"]["topology"] for d in cands}
    base = {d["id"]: d["score"] for d in cands}
    settings = {"default": (config, None)}
    for k in a.per_joint:
        settings[f"per_joint_{k}"] = ({**config, "per_joint": k}, None)
    if not a.no_fine_grid:
        settings["fine_engine_grid"] = ({**config, "engine_sizes": FINE_SIZES}, None)
    out = {"benchmark": "sweep_convergence", "sweep": a.sweep, "candidates": len(cands),
           "default_config": {"per_joint": config["per_joint"], "engine_sizes": config["engine_sizes"]},
           "settings": {}}
    ref = summary(base, topo)
    for name, (cfg, _) in settings.items():
        t0 = time.perf_counter()
        scores = base if name == "default" else rescore(cands, cfg, a.workers)
        s = summary(scores, topo)
        rel = {i: (scores[i] - base[i]) / base[i] for i in scores if base[i] > 0}
        s.update({
            "elapsed_s": round(time.perf_counter() - t0, 1),
            "same_best": s["best"] == ref["best"],
            "same_topology_ranking": s["topology_ranking"] == ref["topology_ranking"],
            "max_abs_rel_change": max((abs(v) for v in rel.values()), default=0.0),
            "median_abs_rel_change": sorted(abs(v) for v in rel.values())[len(rel) // 2] if rel else 0.0,
            "scores": scores,
        })
        out["settings"][name] = s
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
