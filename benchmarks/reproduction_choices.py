"""How much do the choices the dissertation leaves open move the planar scores?  (#16, docs/reproduction.md.)

For the best screened design of each topology (from a sweep CSV, ``cagekit sweep export``), H is computed at
the screening's resolution under the default definitions and under one change at a time:

* ``per_valid_pose``: divide by each design's own valid poses instead of the workspace;
* ``containment``: also require the object inside the grasp polygon;
* ``raw_beta``: the raw torque -dU/dbeta as the third force component instead of the torque over rho;
* ``wide_grid``: the pose grid x in [-1.5, 1.5] (36 columns, the same spacing) instead of [-1, 1].

Prints JSON: ``{"designs": {id: {variant: H}}, "topology_order": {variant: [topologies by H]},
"seconds": s}``.

    python benchmarks/reproduction_choices.py docs/planar_sweep_2026-12.csv > docs/reproduction_choices.json
"""

from __future__ import annotations

import csv
import json
import sys
import time

import numpy as np

from cagekit.design.planar import PlanarConfig, study_grid
from cagekit.design.refine import per_joint_for
from cagekit.design.topologies import PlanarDesign
from cagekit.energy.field import PoseGrid, compute_field, setpoint_grid
from cagekit.geometry.shapes import parse_object
from cagekit.metrics.scores import field_scores

VARIANTS = ("default", "per_valid_pose", "containment", "raw_beta", "wide_grid")


def best_per_topology(path: str) -> list[str]:
    best: dict[str, tuple[float, str]] = {}
    with open(path) as fh:
        for row in csv.DictReader(fh):
            h = float(row["score"]) if row["score"] else -1.0
            t = row["topology"]
            if t not in best or h > best[t][0]:
                best[t] = (h, row["id"])
    return [best[t][1] for t in sorted(best)]


def design_from_id(did: str) -> PlanarDesign:
    parts = did.split("-")
    topo, p, d = parts[:3]
    phi = [float(v) for v in parts[3][3:].split("_")] if len(parts) > 3 else []
    phi = [min(v, np.pi / 2) for v in phi]  # ids round pi/2 up to 1.571
    return PlanarDesign.from_params({"topology": topo, "p": float(p[1:]), "d": float(d[1:]), "phi": phi})


def scores(design: PlanarDesign, cfg: dict) -> dict:
    hand = design.hand()
    sizes = [tuple(cfg["engine_sizes"][str(f.n_joints)]) for f in hand.fingers]
    sps = setpoint_grid(hand, per_joint_for(cfg["per_joint"], hand))
    acc = {v: [] for v in VARIANTS}
    for spec in cfg["objects"]:
        o = parse_object(spec)
        g = study_grid(o, cfg["nx"], cfg["ny"], cfg["nbeta"])
        f = compute_field(hand, o, g, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False)
        acc["default"].append(field_scores(f).H_O)
        acc["per_valid_pose"].append(field_scores(f, normalisation="per_valid_pose").H_O)
        acc["containment"].append(field_scores(f, containment=True).H_O)
        acc["raw_beta"].append(field_scores(f, rotation="raw").H_O)
        wide = PoseGrid(np.linspace(-1.5, 1.5, 36), g.y, g.beta)
        fw = compute_field(hand, o, wide, finger_setpoints=sps, displaced=True, sizes=sizes, palm_poses=False)
        acc["wide_grid"].append(field_scores(fw).H_O)
    return {v: float(np.mean(h)) for v, h in acc.items()}


def main() -> None:
    cfg = PlanarConfig().to_dict()
    ids = best_per_topology(sys.argv[1])
    t0 = time.perf_counter()
    out = {}
    for did in ids:
        out[did] = scores(design_from_id(did), cfg)
        print(f"{did}: {out[did]}", file=sys.stderr, flush=True)
    order = {v: [did.split("-")[0] for did in sorted(out, key=lambda k: -out[k][v])] for v in VARIANTS}
    print(json.dumps({"designs": out, "topology_order": order, "seconds": round(time.perf_counter() - t0, 1)},
                     indent=1))


if __name__ == "__main__":
    main()
