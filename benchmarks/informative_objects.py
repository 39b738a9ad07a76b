"""Which of the planar study's objects give a design a positive refined score (input to the honesty check).

For one study design: :func:`cagekit.metrics.adaptive.refined_scores` at ``--tol`` on the study's full pose grid
(24 x 12, 6 orientations for squares; the study's engine sizes) with each of the study's ten objects.  Prints one
JSON line per object: H_O and H_O_err, the mean plain radius, the count of poses of positive caging radius and the
first few of them (pose indices), seconds.  ``benchmarks/adaptive_honesty.py --object SPEC`` then checks the
design with an object on which it is informative.

Usage: python benchmarks/informative_objects.py P-p0.375-d0.062-phi1.178 [--tol 0.01] [--nx 24 --ny 12]
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from cagekit.design.planar import PlanarConfig, default_objects, study_grid  # noqa: E402
from cagekit.geometry.shapes import parse_object  # noqa: E402
from cagekit.metrics.adaptive import refined_scores  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("design", help="a design id of the planar study, e.g. P-p0.375-d0.062-phi1.178")
    ap.add_argument("--tol", type=float, default=0.01)
    ap.add_argument("--nx", type=int, default=24)
    ap.add_argument("--ny", type=int, default=12)
    args = ap.parse_args()
    cfg = PlanarConfig()
    designs = {d.id: d for d in cfg.designs()}
    if args.design not in designs:
        ap.error(f"not a design of the planar study: {args.design!r} (ids look like P-p0.375-d0.062-phi1.178)")
    hand = designs[args.design].hand()
    sizes = [tuple(cfg.engine_sizes[str(f.n_joints)]) for f in hand.fingers]
    for spec in default_objects():
        shape = parse_object(spec)
        t0 = time.perf_counter()
        res = refined_scores(hand, shape, study_grid(shape, args.nx, args.ny), tol=args.tol, sizes=sizes)
        positive = np.argwhere(np.nan_to_num(res.cage_radius) > 0)
        print(json.dumps({"design": args.design, "object": spec, "H_O": res.H_O, "H_O_err": res.H_O_err,
                          "mean_radius": res.mean_radius, "poses_cage_positive": len(positive),
                          "first_poses": positive[:8].tolist(), "seconds": round(time.perf_counter() - t0, 1)}),
              flush=True)


if __name__ == "__main__":
    main()
