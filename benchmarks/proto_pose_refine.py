"""Prototype: per-pose refinement of the actuation inputs for the caging radius (issue 5).  Prints JSON.

An experiment, not part of the product.  For each valid pose of one design and one circle, start
from the uniform inputs (``--per-joint``), find the finger set points of the caging hull's facets
nearest the origin, add set points around each at half the spacing, recompute that pose's sets
(the fast engine on the 3 x 3 block of grid poses around it, so that the finite-difference gradient
is the field's own), and repeat ``--rounds`` times.  Compares r_cage at each pose with the uniform
grids of ``--uniform`` set points per joint, and counts the set points per finger each pose used.

Usage: python benchmarks/proto_pose_refine.py [--design RRP-p0.250-d0.400-phi1.571]
       [--object circle:radius=0.1375] [--per-joint 4] [--rounds 3] [--uniform 7 13] [--facets 4]
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.spatial import ConvexHull  # noqa: E402

from cagekit.design.planar import PlanarConfig, study_grid  # noqa: E402
from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid  # noqa: E402
from cagekit.geometry.shapes import parse_object  # noqa: E402
from cagekit.metrics.ball import inscribed_ball_radius  # noqa: E402
from cagekit.metrics.scores import field_scores, pose_vector_sets  # noqa: E402


def _active(f, ci, facets):
    """(r_cage, set of finger-0 indices, set of finger-1 indices) on the ``facets`` nearest facets."""
    _, scaled, _ = pose_vector_sets(f, ci)
    pts = np.vstack([scaled, np.zeros((1, scaled.shape[1]))])
    r = inscribed_ball_radius(pts)
    try:
        h = ConvexHull(pts)
    except Exception:  # flat: nothing to refine toward
        return r, set(), set()
    dist = -h.equations[:, -1]
    near = np.argsort(dist)[:facets]
    verts = {int(v) for k in near for v in h.simplices[k] if v < len(scaled)}
    return r, {int(f.index[v, 0]) for v in verts}, {int(f.index[v, 1]) for v in verts}


def _grow(sp, act, step, lo, hi):
    n = sp.shape[1]
    offs = np.array([o for o in itertools.product((-1, 0, 1), repeat=n) if any(o)], dtype=float)
    new = [sp]
    for i in act:
        new.append(np.clip(sp[i] + offs * step, lo, hi))
    out = np.unique(np.round(np.vstack(new), 12), axis=0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--design", default="RRP-p0.250-d0.400-phi1.571")
    ap.add_argument("--object", default="circle:radius=0.1375")
    ap.add_argument("--per-joint", type=int, default=4)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--uniform", type=int, nargs="*", default=[7, 13])
    ap.add_argument("--facets", type=int, default=4)
    a = ap.parse_args()
    cfg = PlanarConfig().to_dict()
    design = next(d for d in PlanarConfig().designs() if d.id == a.design)
    hand = design.hand()
    shape = parse_object(a.object)
    sizes = [tuple(cfg["engine_sizes"][str(f.n_joints)]) for f in hand.fingers]
    grid = study_grid(shape, cfg["nx"], cfg["ny"], cfg["nbeta"])
    t0 = time.perf_counter()
    uni = {}
    for k in [a.per_joint, *a.uniform]:
        t = time.perf_counter()
        f = compute_field(hand, shape, grid, finger_setpoints=setpoint_grid(hand, k), displaced=True, sizes=sizes,
                          palm_poses=False)
        uni[k] = (f, field_scores(f).cage_radius, time.perf_counter() - t)
    base = uni[a.per_joint][0]
    valid = np.argwhere(base.valid)
    lo = [np.array(fg.input_lo) for fg in hand.fingers]
    hi = [np.array(fg.input_hi) for fg in hand.fingers]
    rows = []
    t_ref = time.perf_counter()
    for ix, iy, ib in valid:
        xs = slice(max(ix - 1, 0), ix + 2)
        ys = slice(max(iy - 1, 0), iy + 2)
        sub = PoseGrid(grid.x[xs], grid.y[ys], grid.beta)
        ci = (ix - xs.start, iy - ys.start, ib)
        sps = [s.copy() for s in base.finger_setpoints]
        step = [(h - l) / (a.per_joint - 1) for l, h in zip(lo, hi)]
        radii, counts = [], []
        for rnd in range(a.rounds + 1):
            f = compute_field(hand, shape, sub, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False)
            r, act0, act1 = _active(f, ci, a.facets)
            radii.append(r)
            counts.append([len(s) for s in sps])
            if rnd == a.rounds:
                break
            step = [s / 2 for s in step]
            sps = [_grow(sps[0], act0, step[0], lo[0], hi[0]), _grow(sps[1], act1, step[1], lo[1], hi[1])]
        rows.append({"pose": [int(ix), int(iy), int(ib)], "rounds": radii, "setpoints": counts,
                     **{f"uniform_{k}": float(uni[k][1][ix, iy, ib]) for k in a.uniform}})
    rr = np.array([r["rounds"] for r in rows])
    out = {"benchmark": "pose_refine_prototype", "design": a.design, "object": a.object, "per_joint": a.per_joint,
           "poses": len(rows), "mean_r_cage_by_round": rr.mean(axis=0).tolist(),
           **{f"mean_r_cage_uniform_{k}": float(np.mean([r[f"uniform_{k}"] for r in rows])) for k in a.uniform},
           "uniform_field_s": {str(k): round(v[2], 2) for k, v in uni.items()},
           "refine_s": round(time.perf_counter() - t_ref, 1),
           "median_setpoints_last_round": np.median([r["setpoints"][-1] for r in rows], axis=0).tolist(),
           "elapsed_s": round(time.perf_counter() - t0, 1), "rows": rows}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
