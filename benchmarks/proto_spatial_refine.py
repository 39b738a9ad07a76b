"""Prototype: per-pose refinement of the actuation inputs for the spatial manipulability (issue 9).  Prints JSON.

An experiment, not part of the product.  For each valid workspace pose of one fully actuated spatial
hand and the cube, start from the uniform inputs (``--per-joint``), take each finger's support
inputs in the directions of the nearest facets of the Minkowski-sum hull (or, for a flat sum, its
normals; :func:`cagekit.spatial.metric.minkowski_radius` with ``return_normals``), add inputs around
each at half the spacing, evaluate them on that pose's 13-pose stencil (the field's own finite
differences) and repeat ``--rounds`` times.  Compares the mean radius with the uniform grid of
``--uniform`` inputs per joint.

Usage: python benchmarks/proto_spatial_refine.py [--hand h1] [--per-joint 5] [--rounds 2] [--uniform 9]
"""

from __future__ import annotations

import argparse
import itertools
import json
import time

import numpy as np

from cagekit.spatial import load_spatial_hand
from cagekit.spatial.engine import default_sizes, finger_energy
from cagekit.spatial.field import gradient6, stencil_poses
from cagekit.spatial.metric import PRESETS, hand_m_avg, minkowski_radius, pose_sets


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hand", default="h1")
    ap.add_argument("--per-joint", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--uniform", type=int, default=9)
    a = ap.parse_args()
    hand = load_spatial_hand(f"spatial:{a.hand}")
    if any(f.coupling is not None for f in hand.fingers):
        raise SystemExit("fully actuated hands only")
    t0 = time.perf_counter()
    base = hand_m_avg(hand, per_joint=a.per_joint)
    uni = hand_m_avg(hand, per_joint=a.uniform)
    t_uni = time.perf_counter() - t0
    # Rebuild the base field to get at its per-finger inputs and stencil energies.
    from cagekit.spatial.field import Workspace, compute_spatial_field
    from cagekit.spatial.objects import parse_solid

    cfg = PRESETS["standard"]
    solid = parse_solid(base.settings["objects"][0])
    ws = Workspace.for_hand(hand, solid, n=cfg["n"], n_orient=cfg["n_orient"])
    sizes = [default_sizes(f, cfg["budget"]) for f in hand.fingers]
    fld = compute_spatial_field(hand, solid, ws, per_joint=a.per_joint, h=0.025, sizes=sizes)
    st = stencil_poses(ws.flat, fld.h, solid.radius)
    steps0 = [(f.input_hi - f.input_lo) / (a.per_joint - 1) for f in hand.fingers]
    r_uni = uni.objects[0].radius
    rows = []
    t1 = time.perf_counter()
    for p in np.flatnonzero(fld.valid):
        defined = fld.defined[p:p + 1]
        sps = [s.copy() for s in fld.finger_inputs]
        vecs = [g[:, p] for g in fld.finger_gradients]
        steps = [s.copy() for s in steps0]
        radii, counts = [], []
        for rnd in range(a.rounds + 1):
            sets = pose_sets([v[:, None, :] for v in vecs], 0)
            if any(len(s) == 0 for s in sets):
                r, normals = 0.0, np.zeros((0, 6))
            else:
                r, normals = minkowski_radius(sets, return_normals=True)
            radii.append(float(r))
            counts.append([len(s) for s in sps])
            if rnd == a.rounds or len(normals) == 0:
                break
            steps = [s / 2 for s in steps]
            for k, f in enumerate(hand.fingers):
                v = np.nan_to_num(vecs[k], nan=-np.inf)
                act = {int(np.argmax(v @ n)) for n in normals}
                offs = np.array([o for o in itertools.product((-1, 0, 1), repeat=sps[k].shape[1]) if any(o)], float)
                new = np.vstack([np.clip(sps[k][i] + offs * steps[k], f.input_lo, f.input_hi) for i in act])
                new = np.unique(np.round(new, 12), axis=0)
                have = {tuple(x) for x in np.round(sps[k], 12)}
                new = np.array([x for x in new if tuple(x) not in have])
                if not len(new):
                    continue
                e, _ = finger_energy(f, solid, st[p], new, sizes=sizes[k])
                g = gradient6(e.reshape(len(new), 1, 13), defined, fld.h)[:, 0]
                sps[k] = np.vstack([sps[k], new])
                vecs[k] = np.vstack([vecs[k], g])
        rows.append({"pose": int(p), "rounds": radii, "inputs": counts, "uniform": float(r_uni[p])})
    R = [r["rounds"] + [r["rounds"][-1]] * (a.rounds + 1 - len(r["rounds"])) for r in rows]
    R = np.array(R)
    out = {"benchmark": "spatial_pose_refine_prototype", "hand": a.hand, "per_joint": a.per_joint,
           "valid_poses": len(rows), "M_avg_base": base.m_avg, f"M_avg_uniform_{a.uniform}": uni.m_avg,
           "mean_radius_by_round": R.mean(axis=0).tolist(), f"mean_radius_uniform_{a.uniform}":
           float(np.mean([r["uniform"] for r in rows])), "positive_by_round": (R > 0).sum(axis=0).tolist(),
           f"positive_uniform_{a.uniform}": int(sum(r["uniform"] > 0 for r in rows)),
           "median_inputs_last_round": np.median([r["inputs"][-1] for r in rows], axis=0).tolist(),
           "uniform_s": round(t_uni, 1), "refine_s": round(time.perf_counter() - t1, 1), "rows": rows}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
