"""Figure of benchmarks/convergence_refine.py's summary: each topology's best candidate H at the screening,
the refinement stage and the refined-again level, and the topologies' rank at each.

Usage: python benchmarks/plot_refine_convergence.py docs/planar_refine_convergence.json docs/planar_sweep.csv
       --out docs/figures/planar_refine_convergence.png
"""

from __future__ import annotations

import argparse
import csv
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("summary", help="the JSON summary of convergence_refine.py")
    ap.add_argument("screening", help="the screening as CSV (cagekit sweep export)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    s = json.load(open(a.summary))
    screen = {r["id"]: float(r["score"]) for r in csv.DictReader(open(a.screening))}
    levels = s["levels"]
    topos = [t for t in levels[-1]["ranking"] if levels[-1]["by_topology"][t]["best_H"] > 1e-3]
    names = ["screening\n(4 per joint)"] + ["refinement stage\n(" if k == 0 else "refined again\n("
                                            for k in range(len(levels))]
    names = [names[0]] + [n + " / ".join(str(lv["levels"][j]) for j in ("1", "2", "3")) + ")"
                          for n, lv in zip(names[1:], levels)]
    H = {t: [max(screen[c] for c in levels[0]["by_topology"][t]["candidates"])]
         + [lv["by_topology"][t]["best_H"] for lv in levels] for t in topos}
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 5.5), constrained_layout=True)
    cmap = plt.get_cmap("tab20")
    color = {t: cmap(k % 20) for k, t in enumerate(topos)}
    x = list(range(len(names)))
    for t in topos:
        ax.plot(x, H[t], "o-", color=color[t], label=t)
    ax.set_xticks(x, names, fontsize=8)
    ax.set_ylabel("H of the topology's best candidate")
    ax.set_title(f"the {s['top']} best screened designs of each topology, re-scored")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.grid(alpha=0.3)
    for t in topos:
        ranks = [sorted(topos, key=lambda u: -H[u][k]).index(t) + 1 for k in x]
        bx.plot(x, ranks, "o-", color=color[t])
        bx.annotate(t, (x[-1], ranks[-1]), xytext=(6, 0), textcoords="offset points", fontsize=8, va="center",
                    color=color[t])
    bx.set_xticks(x, names, fontsize=8)
    bx.invert_yaxis()
    bx.set_ylabel("rank (topologies with H > 0.001)")
    bx.set_title("ranking of the topologies per level")
    bx.grid(alpha=0.3)
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
