"""Markdown tables of docs/reproduction.md's planar section from ``reproduction_planar.py``'s JSON (#16).

Prints two tables: per topology the best design now (refinement stage, else screening) against the best of
the earlier definitions' refinement stage (``docs/planar_refine_stage.csv``), and the best screened H at
each palm half-width p now and before (``docs/planar_sweep.csv``, the earlier full sweep).

    python benchmarks/reproduction_planar_table.py docs/planar_sweep_2026-12.json
"""

from __future__ import annotations

import csv
import json
import sys
from collections import defaultdict
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"
P_VALUES = (0.0, 0.125, 0.25, 0.375, 0.5)


def _fmt(x) -> str:
    if x is None:
        return "-"
    if x == 0:
        return "0"
    return f"{x:.2g}" if x < 1e-4 else f"{x:.5f}"


def main() -> None:
    now = json.loads(Path(sys.argv[1]).read_text())["by_topology"]
    before_stage = defaultdict(list)
    with open(DOCS / "planar_refine_stage.csv") as fh:
        for r in csv.DictReader(fh):
            before_stage[r["topology"]].append(r)
    before_screen = defaultdict(lambda: defaultdict(float))
    with open(DOCS / "planar_sweep.csv") as fh:
        for r in csv.DictReader(fh):
            t, p = r["topology"], float(r["p"])
            before_screen[t][p] = max(before_screen[t][p], float(r["score"] or 0.0))

    def key(item):
        it = item[1]
        return -(it.get("refined_best_H") or it["best_H"] or 0.0)

    rows = sorted(now.items(), key=key)
    print("| rank | topology | best now (refinement stage) | H now | H per valid pose (same design) "
          "| best before (stage) | H before |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for i, (t, it) in enumerate(rows, 1):
        ob = max(before_stage[t], key=lambda r: float(r["score"])) if before_stage[t] else None
        best = it.get("refined_best_id", it["best_id"])
        h = it.get("refined_best_H", it["best_H"])
        hv = it.get("refined_best_H_per_valid", it.get("best_H_per_valid"))
        print(f"| {i} | {t} | {best} | {_fmt(h)} | {_fmt(hv)} | {ob['id'] if ob else '-'} "
              f"| {_fmt(float(ob['score'])) if ob else '-'} |")
    print()
    print("Best screened H x 1000 at each palm half-width p (bold: the topology's best):")
    print()
    print("| topology | " + " | ".join(f"p = {p:g}" for p in P_VALUES) + " |")
    print("| --- |" + " --- |" * len(P_VALUES))
    for t, it in rows:
        cur = [it["best_H_by_p"].get(f"{p:.3f}", 0.0) for p in P_VALUES]
        bef = [before_screen[t].get(p, 0.0) for p in P_VALUES]
        for label, v in (("now", cur), ("before", bef)):
            m = max(v)
            cells = " | ".join(f"**{x * 1000:.2f}**" if x == m and m > 0 else f"{x * 1000:.2f}" for x in v)
            print(f"| {t} {label} | {cells} |")


if __name__ == "__main__":
    main()
