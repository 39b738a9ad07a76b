"""The planar statements of docs/reproduction.md from a sweep store (#16).

Reads a planar sweep store (``cagekit sweep planar --out STORE``) and prints JSON: per topology the best
screened and refined design with H (the default, workspace-normalised) and H_per_valid, and for every
topology the best H at each palm half-width p (the "RRR perform well for small palm widths" check).

    python benchmarks/reproduction_planar.py STORE.sqlite > docs/planar_rfirst_2026-12.json
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict

from cagekit.design.store import read_store


def main() -> None:
    path = sys.argv[1]
    meta, rows = read_store(path)
    _, refined = read_store(path, "refine")  # ({}, []) without a refinement stage
    out = {"store": path, "designs": len(rows), "refined": len(refined), "by_topology": {}}
    by_t = defaultdict(list)
    for r in rows:
        by_t[r["params"]["topology"]].append(r)
    ref_t = defaultdict(list)
    for r in refined:
        ref_t[r["params"]["topology"]].append(r)
    for t, rs in by_t.items():
        best = max(rs, key=lambda r: r["score"] or 0.0)
        by_p = defaultdict(float)
        for r in rs:
            by_p[r["params"]["p"]] = max(by_p[r["params"]["p"]], r["score"] or 0.0)
        item = {"designs": len(rs), "best_id": best["id"], "best_H": best["score"],
                "best_H_per_valid": best["extra"].get("H_per_valid"),
                "best_H_by_p": {f"{p:.3f}": h for p, h in sorted(by_p.items())}}
        if ref_t.get(t):
            rb = max(ref_t[t], key=lambda r: r["score"] or 0.0)
            item.update({"refined_best_id": rb["id"], "refined_best_H": rb["score"],
                         "refined_best_H_per_valid": rb["extra"].get("H_per_valid")})
        out["by_topology"][t] = item
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
