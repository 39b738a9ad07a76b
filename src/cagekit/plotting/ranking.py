"""The ranking of a refined planar sweep (``cagekit sweep planar --tol``): each topology's best H with its error bar."""

from __future__ import annotations

__all__ = ["topology_ranking"]


def topology_ranking(rows: list[dict], path=None, *, title: str | None = None):
    """Each topology's best design, H +- H_err (the rows' ``extra["H_err"]``), best first.

    Bars whose intervals overlap the one above them are drawn hatched and labelled "tied": the data do not order
    them.  Returns the figure (and writes it to ``path`` when given).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    best: dict = {}
    for r in rows:
        t = r["params"].get("topology", r["params"].get("pair", "?"))
        if r["score"] is not None and (t not in best or r["score"] > best[t]["score"]):
            best[t] = r
    order = sorted(best.values(), key=lambda r: -r["score"])
    H = [r["score"] for r in order]
    E = [r["extra"].get("H_err") or 0.0 for r in order]
    fig, ax = plt.subplots(figsize=(7.0, 0.45 * len(order) + 1.4), constrained_layout=True)
    y = list(range(len(order)))[::-1]
    tied = [k > 0 and H[k] + E[k] >= H[k - 1] - E[k - 1] for k in range(len(order))]
    ax.barh(y, H, xerr=E, color=["0.75" if t else "C0" for t in tied], capsize=3, edgecolor="k",
            linewidth=0.5)
    for k, (yy, r) in enumerate(zip(y, order)):
        ax.text(H[k] + E[k], yy, f"  {r['id']}" + ("  (tied with the one above)" if tied[k] else ""),
                va="center", fontsize=7)
    ax.set_yticks(y, [r["params"].get("topology", "?") for r in order])
    ax.set_xlabel("H (best design of the topology), error bar: H_err")
    ax.set_xlim(0, max((h + e for h, e in zip(H, E)), default=1.0) * 1.9 or 1.0)
    tol = order[0]["extra"].get("tol") if order else None
    ax.set_title(title or f"refined planar sweep, tol {tol}: topology bests (grey: interval overlaps the one above)",
                 fontsize=9)
    if path is not None:
        fig.savefig(path, dpi=130)
    return fig
