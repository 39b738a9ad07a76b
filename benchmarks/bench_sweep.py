"""Design-sweep benchmark (issues 5 and 6).  Prints one JSON object.

* planar: per-design scoring time of the default study, measured inside ``--workers`` pool workers
  running side by side (as in a sweep: one thread each, so the figure includes what two busy
  cores cost each other) (10 objects, 24 x 12 positions, squares at 6
  orientations, default set points per joint) for a seeded sample of designs of every topology,
  then the projected full-sweep time: sum over topologies of (designs x mean time), divided by the
  number of workers, and the core-hour ratio against the dissertation (640 cores x 12 h);
* refinement stage (optional, --refine): the same samples scored with the stage's inputs
  (``refine_levels``), and its projected wall time: sum over topologies of min(refine_top, designs) x
  mean time, divided by the workers, added to the screening's for the full default sweep;
* passive (optional, --passive): the full 40,000-design passive sweep through the CLI, wall time.

Usage: python benchmarks/bench_sweep.py [--per-topology 2] [--workers 2] [--refine] [--passive]
"""

from __future__ import annotations

import argparse
import json
import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # before Numba loads: one worker's share of the machine
import random
import resource
import subprocess
import sys
import tempfile
import time

from cagekit.design.executors import run_items
from cagekit.design.planar import PlanarConfig, score_planar_design
from cagekit.design.topologies import PlanarDesign, TOPOLOGIES


def _timed(item) -> float:
    """Score one design in a pool worker; its wall time there (s)."""
    params, conf = item
    t0 = time.perf_counter()
    score_planar_design(PlanarDesign.from_params(params), conf)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--per-topology", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--passive", action="store_true", help="also time the full passive sweep")
    ap.add_argument("--refine", action="store_true", help="also time the refinement stage's inputs")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    cfg = PlanarConfig()
    conf = cfg.to_dict()
    designs = cfg.designs()
    rng = random.Random(a.seed)
    by_topo = {t: [d for d in designs if d.topology == t] for t in TOPOLOGIES}
    score_planar_design(by_topo["RR"][0], conf)  # compile the kernels (and fill the on-disk cache)
    samples = [(t, d.params()) for t, ds in by_topo.items() for d in rng.sample(ds, min(a.per_topology, len(ds)))]
    # A cheap design per worker first (loading the kernels from the cache), then the timed samples.
    warm = [("RR", by_topo["RR"][0].params())] * a.workers
    times: dict = {t: [] for t in TOPOLOGIES}
    items = [(p, conf) for _, p in warm + samples]
    for i, dt in run_items(_timed, items, workers=a.workers):
        if i >= len(warm):
            times[samples[i - len(warm)][0]].append(dt)
    per = {t: {"designs": len(ds), "joints": len(t), "mean_s": round(sum(times[t]) / len(times[t]), 3)}
           for t, ds in by_topo.items()}
    core_s = sum(v["designs"] * v["mean_s"] for v in per.values())
    by_joints = {}
    for n in (1, 2, 3):
        ts = [v["mean_s"] for v in per.values() if v["joints"] == n]
        by_joints[str(n)] = round(sum(ts) / len(ts), 3)
    out = {
        "benchmark": "design_sweeps",
        "planar": {
            "designs": len(designs),
            "per_topology": per,
            "mean_s_per_design_by_joints": by_joints,
            "projected_core_hours": round(core_s / 3600, 3),
            "projected_wall_hours": round(core_s / 3600 / a.workers, 3),
            "workers": a.workers,
            "target_wall_hours": 2.0,
            "core_hour_ratio_vs_dissertation": round(640 * 12 / (core_s / 3600), 1),
            "target_ratio": 1900,
            "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        },
    }
    if a.refine:
        rconf = cfg.refine_dict()
        rtimes: dict = {t: [] for t in TOPOLOGIES}
        for i, dt in run_items(_timed, [(p, conf) for _, p in warm] + [(p, rconf) for _, p in samples],
                               workers=a.workers):
            if i >= len(warm):
                rtimes[samples[i - len(warm)][0]].append(dt)
        rper = {t: round(sum(v) / len(v), 3) for t, v in rtimes.items()}
        rcore = sum(min(cfg.refine_top, len(by_topo[t])) * rper[t] for t in TOPOLOGIES)
        out["planar"]["refine"] = {"per_joint": cfg.refine_levels, "top": cfg.refine_top,
                                   "mean_s_per_design": rper,
                                   "projected_wall_hours": round(rcore / 3600 / a.workers, 3),
                                   "projected_full_sweep_wall_hours": round((core_s + rcore) / 3600 / a.workers, 3)}
    if a.passive:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "cagekit", "sweep", "passive", "--out",
                                os.path.join(tmp, "p.sqlite"), "--workers", str(a.workers), "--json", "--no-progress"],
                               capture_output=True, text=True, check=True)
            wall = time.perf_counter() - t0
        child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        out["passive"] = {"wall_s": round(wall, 1), "target_s": 300, "summary": json.loads(r.stdout),
                          "peak_rss_mb_child": round(child, 1)}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
