"""The caging radius with merged finger states against every pair (issue 5: the refinement stage's cost).

For a few designs and objects of the planar study, the fields are computed once per inputs-per-joint
level; then the caging radii of all valid poses are computed both ways, alternated ``--repeat`` times in
this process: every pair of finger set points (``cage_points_kernel``) and one pair per pair of
finger-state classes (``cage_points_product_kernel``, the default for product hands).  Prints one JSON
object: per level, the median times, their ratio, and how many radii differ (and by how much).

Usage: python benchmarks/bench_cage_merge.py [--levels 4 7 13] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from cagekit.design.planar import load_planar_config, study_grid  # noqa: E402
from cagekit.design.topologies import planar_designs  # noqa: E402
from cagekit.energy.field import compute_field, setpoint_grid  # noqa: E402
from cagekit.geometry.shapes import parse_object  # noqa: E402
from cagekit.metrics import scores  # noqa: E402

DESIGNS = ["RRP-p0.250-d0.316-phi1.571", "PRR-p0.375-d0.316-phi0.785", "PPR-p0.500-d0.231-phi0.000_1.571"]
OBJECTS = ["circle:radius=0.1375", "square:side=0.275"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--levels", type=int, nargs="+", default=[4, 7, 13])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    cfg = load_planar_config(None).to_dict()
    by_id = {d.id: d for d in planar_designs()}
    out = {"benchmark": "cage_merge", "designs": DESIGNS, "objects": OBJECTS, "levels": []}
    for pj in a.levels:
        cases = []
        for did in DESIGNS:
            hand = by_id[did].hand()
            sizes = [tuple(cfg["engine_sizes"][str(f.n_joints)]) for f in hand.fingers]
            sps = setpoint_grid(hand, pj)
            for spec in OBJECTS:
                shape = parse_object(spec)
                grid = study_grid(shape, cfg["nx"], cfg["ny"], cfg["nbeta"])
                fld = compute_field(hand, shape, grid, finger_setpoints=sps, displaced=True, sizes=sizes,
                                    palm_poses=False)
                idx = scores.valid_pose_indices(fld)
                d = scores.gradient_dims(shape, grid)
                cases.append((fld, scores._finger_vectors(fld, idx, d), scores._finger_points(fld, idx),
                              grid.flat[idx]))
        times = {False: [], True: []}
        radii = {}
        for case in cases[:1]:  # compile both kernels outside the timings
            for merge in (False, True):
                scores._cage_radius(case[0], [v[:, :1] for v in case[1]], [p[:, :1] for p in case[2]],
                                    case[3][:1], True, merge=merge)
        for _ in range(a.repeat):
            for merge in (False, True):
                t = time.perf_counter()
                radii[merge] = np.concatenate([scores._cage_radius(f, v, p, q, True, merge=merge)
                                               for f, v, p, q in cases])
                times[merge].append(time.perf_counter() - t)
        r0, r1 = radii[False], radii[True]
        rel = np.abs(r1 - r0) / np.maximum(np.abs(r0), 1e-300)
        t0, t1 = float(np.median(times[False])), float(np.median(times[True]))
        out["levels"].append({"per_joint": pj, "poses": int(len(r0)), "all_pairs_s": round(t0, 3),
                              "merged_s": round(t1, 3), "speedup": round(t0 / t1, 2),
                              "radii_differ": int((r0 != r1).sum()), "max_rel_diff": float(rel.max())})
        print(json.dumps(out["levels"][-1]), flush=True)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
