"""The spatial refinement's radius of growing force sets: each summand's hull kept and updated with the new rows only
(:meth:`cagekit.spatial.refine_pose.PoseRefiner6.radius`), against the radius of the whole sets recomputed each time
(what it did until session 15), both measured in this run on the same sequence of sets.

The sets: every finger's exact forces (:func:`cagekit.spatial.envelope.envelope_forces`) of a uniform grid of
``--per-joint`` inputs per actuator at one pose, added in a seeded random order in chunks of ``--chunk`` rows per
finger, as a refinement's rounds add them; each step's radius is asked for ``--calls`` times (3: a round's
normals at its start, the check's, the round's radius), which the kept version answers once.  Prints one JSON
line: seconds of each, their ratio, and the largest difference of the two radii over the steps (both are radii
of the same sets; qhull's joggle may keep or drop a vertex within ~1e-11 of the scale).

Usage: python benchmarks/bench_kept_hulls.py [--hand spatial:allegro] [--cube 0.3] [--pose 26] [--per-joint 7]
       [--chunk 150] [--calls 3]
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from cagekit.metrics.ball import hull_vertices  # noqa: E402
from cagekit.spatial.engine import default_sizes  # noqa: E402
from cagekit.spatial.envelope import envelope_forces  # noqa: E402
from cagekit.spatial.field import Workspace  # noqa: E402
from cagekit.spatial.handfile import load_spatial_hand  # noqa: E402
from cagekit.spatial.minkowski import minkowski_radius  # noqa: E402
from cagekit.spatial.objects import parse_solid  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hand", default="spatial:allegro")
    ap.add_argument("--cube", type=float, default=0.3)
    ap.add_argument("--pose", type=int, default=26, help="flat index in the test workspace (3 x 3 x 2, 2 orientations)")
    ap.add_argument("--per-joint", type=int, default=7)
    ap.add_argument("--chunk", type=int, default=150)
    ap.add_argument("--calls", type=int, default=3)
    a = ap.parse_args()
    hand = load_spatial_hand(a.hand)
    solid = parse_solid(f"cube:side={a.cube}")
    pose = Workspace.study(solid, n=(3, 3, 2), n_orient=2).flat[a.pose]
    rng = np.random.default_rng(0)
    sets = []
    for f in hand.fingers:
        th = np.array(list(itertools.product(*[np.linspace(lo, hi, a.per_joint)
                                               for lo, hi in zip(f.input_lo, f.input_hi)])))
        _, F, ok = envelope_forces(f, solid, pose, th, sizes=default_sizes(f, 1500))
        F[~ok] = 0.0
        sets.append(F[rng.permutation(len(F))])
    steps = max(-(-len(s) // a.chunk) for s in sets)
    t = time.perf_counter()
    whole = [[minkowski_radius([s[:(i + 1) * a.chunk] for s in sets], batch=8) for _ in range(a.calls)][-1]
             for i in range(steps)]
    t_whole = time.perf_counter() - t
    t = time.perf_counter()
    kept, hulls = [], [s[:0] for s in sets]
    for i in range(steps):
        hulls = [hull_vertices(np.vstack([h, s[i * a.chunk:(i + 1) * a.chunk]])) for h, s in zip(hulls, sets)]
        kept.append(minkowski_radius(hulls, batch=8, reduced=True))
    t_kept = time.perf_counter() - t
    print(json.dumps({"hand": a.hand, "cube": a.cube, "pose": a.pose, "rows_per_finger": [len(s) for s in sets],
                      "steps": steps, "calls": a.calls, "whole_s": round(t_whole, 3), "kept_s": round(t_kept, 3),
                      "speedup": round(t_whole / t_kept, 2), "final_radius": kept[-1],
                      "max_radius_difference": float(np.max(np.abs(np.subtract(whole, kept))))}))


if __name__ == "__main__":
    main()
