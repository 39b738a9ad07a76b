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
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 5.5), constrained_layout=True)
    cmap = plt.get_cmap("tab20")
    order = sorted(per, key=lambda t: -per[t]["H"][-1])
    color = {t: cmap(k % 20) for k, t in enumerate(order)}
    spacings = sorted({1.0 / (p - 1) for v in per.values() for p in v["per_joint"]}, reverse=True)
    for t in order:
        v = per[t]
        h = [1.0 / (p - 1) for p in v["per_joint"]]
        ax.plot(h, v["H"], "o-", color=color[t], label=f"{t} ({v['id']})")
    ax.set_xscale("log")
    ax.invert_xaxis()
    ax.set_xticks(spacings, [f"1/{round(1 / h)}" for h in spacings])
    ax.minorticks_off()
    ax.set_xlabel("input spacing, fraction of each joint's range (per_joint 4, 7, 13, 25)")
    ax.set_ylabel("H")
    ax.set_title("H of each topology's best design at the sweep's default (per_joint 4)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.grid(alpha=0.3)
    # ranks only over the levels that every topology has (1-2 joint fingers also have a finer one)
    levels = sorted((lv for lv in summary["ranking"] if all(int(lv) in per[t]["per_joint"] for t in per)), key=int)
    for t in order:
        ranks = [(int(lv), [x for x in summary["ranking"][lv] if x in per].index(t) + 1) for lv in levels]
        bx.plot([r[0] for r in ranks], [r[1] for r in ranks], "o-", color=color[t])
        bx.annotate(t, (ranks[-1][0], ranks[-1][1]), xytext=(5, 0), textcoords="offset points", fontsize=8,
                    va="center", color=color[t])
    bx.set_xscale("log")
    bx.set_xticks([int(lv) for lv in levels], levels)
    bx.minorticks_off()
    bx.invert_yaxis()
    bx.set_xlabel("inputs per joint")
    bx.set_ylabel("rank of the topology (by the H of its default-best design)")
    bx.set_title("ranking of the topologies per level")
    bx.grid(alpha=0.3)
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
