"""Diagnosis (session 17): the caging radius of PRP's best at the honesty check's pose (1, 1, 0), refined and from
uniform grids of 5, 9 and 17 set points per joint (verified by the polish), alone and in union with the refined
inputs.  A 3 x 3 window of the 12 x 6 study grid (x 3..5, y 0..2) gives that pose the check's stencil.

Usage: python benchmarks/diag_prp_caging.py   (about 8 minutes on one core; prints one JSON line per radius)
"""

from __future__ import annotations

import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from cagekit.design.planar import PlanarConfig, study_grid  # noqa: E402
from cagekit.energy.field import PoseGrid  # noqa: E402
from cagekit.geometry.shapes import parse_object  # noqa: E402
from cagekit.metrics.adaptive import refined_scores  # noqa: E402
from cagekit.metrics.adaptive_reference import uniform_radii  # noqa: E402
from cagekit.metrics.radii import gradient_dims  # noqa: E402

DESIGN = "PRP-p0.250-d0.400-phi0.785_1.178"


def main() -> None:
    cfg = PlanarConfig()
    hand = {d.id: d for d in cfg.designs()}[DESIGN].hand()
    shape = parse_object("circle:radius=0.275")
    sizes = [tuple(cfg.engine_sizes[str(f.n_joints)]) for f in hand.fingers]
    g = study_grid(shape, 12, 6, 3)
    grid = PoseGrid(g.x[3:6], g.y[0:3], g.beta)
    d = gradient_dims(shape, grid)
    refs = []
    t0 = time.perf_counter()
    res = refined_scores(hand, shape, grid, tol=0.01, sizes=sizes, keep_refiners=refs)
    pr = next(p for p in refs if p.pose[:2] == (1, 1))
    print(json.dumps({"what": "refined", "r_cage": pr.rc[-1], "r_cage_err": float(res.cage_radius_err[pr.pose]),
                      "seconds": round(time.perf_counter() - t0, 1)}), flush=True)
    for union in (False, True):
        for n in (5, 9, 17):
            t0 = time.perf_counter()
            rc = uniform_radii(pr.field, pr.pose, n, d=d, sizes=sizes, union=pr if union else None,
                               verify=res.verify, band=0.01)[1]
            print(json.dumps({"what": ("union with " if union else "") + f"uniform {n} per joint", "r_cage": rc,
                              "seconds": round(time.perf_counter() - t0, 1)}), flush=True)


if __name__ == "__main__":
    main()
