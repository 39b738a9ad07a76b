"""Figure of benchmarks/convergence_inputs.py's summary: H of each topology's best design against the input
spacing (1 / (per_joint - 1) of each joint's range), and the topologies' rank at every level.

Usage: python benchmarks/plot_convergence.py CONVERGENCE.jsonl --out docs/figures/planar_input_convergence.png
"""

from __future__ import annotations

import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("jsonl")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    summary = [json.loads(line) for line in open(a.jsonl) if line.strip()][-1]
    per = {t: v for t, v in summary["by_topology"].items() if max(v["H"]) > 0}
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5), constrained_layout=True)
    cmap = plt.get_cmap("tab20")
    for k, (t, v) in enumerate(sorted(per.items(), key=lambda kv: -kv[1]["H"][-1])):
        h = [1.0 / (p - 1) for p in v["per_joint"]]
        ax.plot(h, v["H"], "o-", color=cmap(k % 20), label=f"{t} ({v['id']})")
    ax.set_xscale("log")
    ax.invert_xaxis()
    ax.set_xlabel("input spacing (fraction of each joint's range; per_joint 4, 7, 13, 25)")
    ax.set_ylabel("H")
    ax.set_title("H of each topology's best design (sweep default: per_joint 4)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    levels = sorted(summary["ranking"], key=int)
    topos = summary["ranking"][levels[0]]
    for k, t in enumerate(t for t in topos if t in per):
        ranks = [(int(lv), summary["ranking"][lv].index(t) + 1) for lv in levels if t in summary["ranking"][lv]]
        bx.plot([r[0] for r in ranks], [r[1] for r in ranks], "o-", color=cmap(k % 20))
        bx.annotate(t, (ranks[-1][0], ranks[-1][1]), xytext=(4, 0), textcoords="offset points", fontsize=8,
                    va="center")
    bx.set_xscale("log")
    bx.set_xticks([int(lv) for lv in levels], [lv for lv in levels])
    bx.invert_yaxis()
    bx.set_xlabel("inputs per joint")
    bx.set_ylabel("rank of the topology (by its best design's H)")
    bx.set_title("ranking of the topologies per level")
    bx.grid(alpha=0.3)
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
