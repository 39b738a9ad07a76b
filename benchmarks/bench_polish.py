"""Cost of the polish (cagekit.energy.polish) against the reference solver on the same pairs, and its share of a
refinement.  Prints one JSON object.

The pairs are the ones a real refinement polishes: ``refined_scores`` at tol 0.01 on a reduced grid of the
study (12 x 6 positions; for the 3-joint hand its x window 3..8 and y 1..4, as tests/metrics/test_adaptive.py),
the study's engine sizes, with every ``polish_energy`` call recorded.  Then, on the same recorded calls:

* ``polish_ms_per_pair``: the polish of every call again, per polished (set point, pose) pair;
* ``reference_ms_per_pair``: :func:`cagekit.energy.reference.solve_finger` on a seeded sample of those pairs;
* ``reference_over_polish``: the ratio (the baseline, measured in the same run);
* ``polish_share``: the polish's share of the refinement's own time;
* ``polish_vs_reference``: the largest |polish - reference| energy on the sample, in units of the finger's U_max;
* ``slsqp_ms_per_pair``, ``slsqp_over_polish``: the same polish with scipy's SLSQP as its only local solver
  (``polish.SOLVER = "slsqp"``, the polish before its compiled SQP), timed alternately with the default;
  ``polish_worse_than_slsqp`` / ``polish_better_than_slsqp``: the largest energy differences, in U_max.

Usage: python benchmarks/bench_polish.py [--sample 150] [--hands R-p0.250-d0.062 RR-p0.500-d0.400 ...]
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import cagekit.energy.polish as polish  # noqa: E402
from cagekit.design.planar import PlanarConfig, study_grid  # noqa: E402
from cagekit.energy.field import PoseGrid  # noqa: E402
from cagekit.energy.reference import solve_finger  # noqa: E402
from cagekit.geometry.shapes import parse_object  # noqa: E402
from cagekit.metrics.adaptive import refined_scores  # noqa: E402


def bench(design_id: str, spec: str, sample: int, seed: int = 3) -> dict:
    cfg = PlanarConfig()
    hand = {d.id: d for d in cfg.designs()}[design_id].hand()
    shape = parse_object(spec)
    sizes = [tuple(cfg.engine_sizes[str(f.n_joints)]) for f in hand.fingers]
    grid = study_grid(shape, 12, 6, 3)
    if max(f.n_joints for f in hand.fingers) == 3:
        grid = PoseGrid(grid.x[3:9], grid.y[:4], grid.beta)
    calls, real = [], polish.polish_energy

    def recording(*args, **kw):
        t0 = time.perf_counter()
        out = real(*args, **kw)
        calls.append((args, time.perf_counter() - t0))
        return out

    polish.polish_energy = recording
    try:
        t0 = time.perf_counter()
        res = refined_scores(hand, shape, grid, tol=0.01, sizes=sizes)
        t_refine = time.perf_counter() - t0
    finally:
        polish.polish_energy = real
    pairs = [(args, i, p) for args, _ in calls for i in range(len(args[3])) for p in range(len(args[2]))
             if np.isfinite(args[4][i, p]) and args[4][i, p] > 0]
    t_polish = t_slsqp = 0.0
    for _ in range(2):  # alternately, so that both see the same machine load
        t0 = time.perf_counter()
        polished = [real(*args)[0] for args, _ in calls]
        t_polish += (time.perf_counter() - t0) / 2
        polish.SOLVER, solver = "slsqp", polish.SOLVER
        try:
            t0 = time.perf_counter()
            baseline = [real(*args)[0] for args, _ in calls]
            t_slsqp += (time.perf_counter() - t0) / 2
        finally:
            polish.SOLVER = solver
    worse = max((float(np.nanmax((E - B) / args[0].u_max)) for (args, _), E, B in zip(calls, polished, baseline)
                 if np.isfinite(E).any()), default=0.0)
    better = max((float(np.nanmax((B - E) / args[0].u_max)) for (args, _), E, B in zip(calls, polished, baseline)
                  if np.isfinite(E).any()), default=0.0)
    lookup = {id(args): E for (args, _), E in zip(calls, polished)}
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(pairs), size=min(sample, len(pairs)), replace=False)
    t0 = time.perf_counter()
    dev = 0.0
    for k in pick:
        args, i, p = pairs[k]
        finger, shp, poses, thetas = args[:4]
        ref = solve_finger(finger, shp, poses[p], thetas[i])
        if ref.valid:
            dev = max(dev, abs(float(lookup[id(args)][i, p]) - ref.energy) / finger.u_max)
    t_ref = time.perf_counter() - t0
    polish_ms = 1e3 * t_polish / max(len(pairs), 1)
    ref_ms = 1e3 * t_ref / max(len(pick), 1)
    return {"hand": design_id, "object": spec, "H_O": res.H_O, "H_O_err": res.H_O_err,
            "refine_s": round(t_refine, 2), "polish_in_refine_s": round(sum(t for _, t in calls), 2),
            "polish_share": round(sum(t for _, t in calls) / t_refine, 3), "pairs": len(pairs),
            "polish_ms_per_pair": round(polish_ms, 3), "reference_sample": int(len(pick)),
            "reference_ms_per_pair": round(ref_ms, 3), "reference_over_polish": round(ref_ms / polish_ms, 2),
            "polish_vs_reference": dev, "slsqp_ms_per_pair": round(1e3 * t_slsqp / max(len(pairs), 1), 3),
            "slsqp_over_polish": round(t_slsqp / t_polish, 2), "polish_worse_than_slsqp": worse,
            "polish_better_than_slsqp": better}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sample", type=int, default=150)
    ap.add_argument("--hands", nargs="*", default=["R-p0.250-d0.062", "RR-p0.500-d0.400", "RRP-p0.250-d0.400-phi1.571"])
    ap.add_argument("--object", default="circle:radius=0.275")
    args = ap.parse_args()
    rows = [bench(h, args.object, args.sample) for h in args.hands]
    print(json.dumps({"benchmark": "polish", "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
