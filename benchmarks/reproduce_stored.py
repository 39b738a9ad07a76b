"""Recompute stored study results with the installed code and say whether they reproduce bit for bit.

Prints one JSON object.  Parts (each optional):

- ``--passive``: the best design of every palm width of the passive sweep (``docs/passive_sweep_2026-12.json``),
  scored again; compared exactly with the stored ``best_c_T``.
- ``--spatial NAME ...``: the spatial M_avg of those hands at the stored run's preset and workspace
  (``docs/spatial_rank_fast_2026-12.json``), per cube and averaged; compared exactly.
- ``--fingerprint OUT.json``: every built-in spatial hand with the fast preset's positions and inputs, one
  orientation and one cube (side 0.3): M_avg and every pose's radius written as exact hex floats.  Run it with two
  versions of the code (e.g. ``PYTHONPATH=/old/checkout/src``) and compare with ``--compare A.json B.json``.

The planar sweep's stored results are re-checked by ``benchmarks/recheck_sweep.py STORE``.

Usage: python benchmarks/reproduce_stored.py [--passive] [--spatial model_qf t42f] [--fingerprint F.json]
       python benchmarks/reproduce_stored.py --compare A.json B.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"
HANDS = ["t42", "t42f", "model_o", "model_of", "model_q", "model_qf", "h1", "h2", "model_b", "allegro"]


def passive() -> dict:
    from cagekit.underactuated.passive import passive_config, score_passive_many

    stored = json.loads((DOCS / "passive_sweep_2026-12.json").read_text())
    config = passive_config(palm=stored["palm"])
    rows = stored["by_palm"]
    got = score_passive_many([(r["best_id"], r["params"]) for r in rows], config)
    diffs = [abs(g["c_T"] - r["best_c_T"]) for g, r in zip(got, rows)]
    # the sweep scored these among 40,000 designs in worker batches; alone, the sums may round differently
    return {"designs": len(rows), "identical": all(d == 0.0 for d in diffs), "max_abs_diff": max(diffs),
            "max_rel_diff": max(d / abs(r["best_c_T"]) for d, r in zip(diffs, rows)),
            "c_T_hex": [float(g["c_T"]).hex() for g in got]}


def spatial(names: list[str]) -> dict:
    from cagekit.spatial.metric import hand_m_avg

    stored = json.loads((DOCS / "spatial_rank_fast_2026-12.json").read_text())
    by_name = {h["name"]: h for h in stored["hands"]}
    out = {}
    for name in names:
        ref = by_name[name]
        t0 = time.perf_counter()
        res = hand_m_avg(f"spatial:{name}", stored["objects"], preset=stored["preset"], workspace=stored["workspace"])
        per = [o.m_avg for o in res.objects]
        out[name] = {"M_avg": res.m_avg, "stored": ref["M_avg"],
                     "identical": res.m_avg == ref["M_avg"] and per == [o["M_avg"] for o in ref["objects"]],
                     "seconds": round(time.perf_counter() - t0, 1)}
    return out


def fingerprint(path: str) -> dict:
    from cagekit.spatial.metric import hand_m_avg

    out = {}
    for name in HANDS:
        res = hand_m_avg(f"spatial:{name}", ["cube:side=0.3"], preset="fast", n_orient=1)
        radii = [float(x).hex() for o in res.objects for x in o.radius.ravel()]
        out[name] = {"M_avg": float(res.m_avg).hex(), "positive": sum(float.fromhex(r) > 0 for r in radii),
                     "radius": radii}
    Path(path).write_text(json.dumps(out, indent=1))
    return {"written": path, "hands": len(out)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--passive", action="store_true")
    ap.add_argument("--spatial", nargs="*", default=[])
    ap.add_argument("--fingerprint")
    ap.add_argument("--compare", nargs=2)
    a = ap.parse_args()
    result: dict = {}
    if a.compare:
        x, y = (json.loads(Path(p).read_text()) for p in a.compare)
        result["compare"] = {"identical": x == y, "differ": sorted(k for k in x if x.get(k) != y.get(k))}
    if a.passive:
        result["passive"] = passive()
    if a.spatial:
        result["spatial"] = spatial(a.spatial)
    if a.fingerprint:
        result["fingerprint"] = fingerprint(a.fingerprint)
    json.dump(result, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
