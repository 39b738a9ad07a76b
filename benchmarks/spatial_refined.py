"""Refined spatial M_avg with error estimates (issues #17, #18): :func:`cagekit.spatial.refine.refined_object` per hand
and cube.  Prints and appends one JSON line per (hand, cube); resumable (lines already in ``--out`` are skipped).

Hands: built-in references (``allegro``), ``mjcf:PATH`` (normalised) or ``mjcf@UNIT:PATH`` (imported in units of
UNIT metres, e.g. ``mjcf@0.1:right_hand.xml``, the built-in Allegro's scale).  The workspace is the ranking's
fixed one (:meth:`~cagekit.spatial.field.Workspace.study`) at ``--n`` positions and ``--orient`` orientations; the
engine sizes are the ``fast`` preset's (budget 6000).

Usage: python benchmarks/spatial_refined.py --hands allegro mjcf@0.1:../shared/hands/wonik_allegro/right_hand.xml
       [--n 3,3,2] [--orient 2] [--per-joint 3] [--tol 0.02] [--rounds 32] [--out runs/spatial_refined.jsonl]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from cagekit.spatial.engine import default_sizes  # noqa: E402
from cagekit.spatial.field import Workspace  # noqa: E402
from cagekit.spatial.metric import DEFAULT_OBJECTS  # noqa: E402
from cagekit.spatial.objects import parse_solid  # noqa: E402
from cagekit.spatial.refine import MAX_ROUNDS, refined_object  # noqa: E402


def load(ref: str):
    if ref.startswith("mjcf@") or ref.startswith("urdf@"):
        from cagekit.spatial.handschema import spatial_hand_from_dict
        from cagekit.spatial.importers import import_model

        head, path = ref.split(":", 1)
        fmt, unit = head.split("@")
        return spatial_hand_from_dict(import_model(path, fmt, unit=float(unit)), source=ref)
    from cagekit.spatial.handfile import load_spatial_hand

    return load_spatial_hand(ref)


def rows_done(out: Path, key) -> set:
    """The keys ``key(row)`` of the JSON lines already in ``out`` (a resumable benchmark's finished rows); creates
    ``out``'s folder."""
    out.parent.mkdir(parents=True, exist_ok=True)
    if not out.exists():
        return set()
    return {key(json.loads(line)) for line in out.read_text().splitlines()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hands", nargs="+", default=["allegro"])
    ap.add_argument("--objects", nargs="+", default=list(DEFAULT_OBJECTS))
    ap.add_argument("--n", default="3,3,2")
    ap.add_argument("--orient", type=int, default=2)
    ap.add_argument("--per-joint", type=int, default=3)
    ap.add_argument("--tol", type=float, default=0.02)
    ap.add_argument("--rounds", type=int, default=MAX_ROUNDS)
    ap.add_argument("--out", default="runs/spatial_refined.jsonl")
    a = ap.parse_args()
    out = Path(a.out)
    done = rows_done(out, lambda d: (d["hand"], d["object"], tuple(d["n"]), d["orient"], d["start_per_joint"], d["tol"],
                                     d["max_rounds"]))
    n = tuple(int(x) for x in a.n.split(","))
    for ref in a.hands:
        hand = load(ref)
        sizes = [default_sizes(f, 6000) for f in hand.fingers]
        for spec in a.objects:
            solid = parse_solid(spec)
            if (ref, solid.spec, n, a.orient, a.per_joint, a.tol, a.rounds) in done:
                continue
            ws = Workspace.study(solid, n=n, n_orient=a.orient)
            t0 = time.perf_counter()
            res = refined_object(hand, solid, ws, tol=a.tol, per_joint=a.per_joint, sizes=sizes, max_rounds=a.rounds)
            row = {"hand": ref, "name": hand.name, "n": list(n), "orient": a.orient, "max_rounds": a.rounds,
                   **res.to_dict(), "positive_poses": int((res.radius > 0).sum()),
                   "max_rounds_used": int(res.rounds.max()), "wall_s": round(time.perf_counter() - t0, 1)}
            print(json.dumps(row), flush=True)
            with out.open("a") as fh:
                fh.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
