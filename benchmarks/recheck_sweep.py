"""Re-score a seeded sample of a finished sweep's designs with the installed code.  Prints one JSON object.

A sweep that was resumed across code versions (or copied from another machine) is only as good as its
reproducibility: this takes ``--sample`` designs at random (seeded) from the store, scores them again in
this process with the store's own configuration, and reports the largest difference of H and of the
per-object values.  ``identical`` is true when every re-scored H equals the stored one exactly.

Usage: python benchmarks/recheck_sweep.py SWEEP.sqlite [--sample 40] [--seed 0] [--workers 2] [--stage refine]

``--stage refine`` re-checks the refinement stage (its own configuration, stored with it) instead of the screening.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from functools import partial

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from cagekit.design.executors import run_items  # noqa: E402
from cagekit.design.planar import score_planar_batch  # noqa: E402
from cagekit.design.store import SweepStore  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep")
    ap.add_argument("--sample", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--stage", default="", help="the store's stage: '' (the screening, default) or 'refine'")
    a = ap.parse_args()
    store = SweepStore.open(a.sweep, a.stage)
    config = store.meta()["config"]
    designs = sorted((d for d in store.designs() if d["score"] is not None), key=lambda d: d["id"])
    rng = np.random.default_rng(a.seed)
    pick = [designs[i] for i in sorted(rng.choice(len(designs), size=min(a.sample, len(designs)), replace=False))]
    stored = {d["id"]: d["score"] for d in pick}
    t0 = time.perf_counter()
    new = {}
    for _, res in run_items(partial(score_planar_batch, config=config), [[(d["id"], d["params"])] for d in pick],
                            workers=a.workers):
        new[res[0].id] = res[0].score
    diffs = {i: abs(new[i] - stored[i]) for i in stored}
    worst = max(diffs, key=lambda i: diffs[i])
    print(json.dumps({
        "benchmark": "sweep_recheck", "sweep": a.sweep, "stage": a.stage or "screening", "sample": len(pick), "seed": a.seed,
        "elapsed_s": round(time.perf_counter() - t0, 1),
        "identical": all(new[i] == stored[i] for i in stored),
        "n_different": sum(new[i] != stored[i] for i in stored),
        "max_abs_diff_H": diffs[worst], "worst": {"id": worst, "stored": stored[worst], "new": new[worst]},
        "topologies": sorted({d["params"]["topology"] for d in pick}),
    }, indent=2))


if __name__ == "__main__":
    main()
