"""Figure of the spatial physics validation (``cagekit validate`` of a spatial hand, ``--out``): settle
error (position and orientation), first-motion direction cosine and ejections against friction."""

from __future__ import annotations

import numpy as np

__all__ = ["spatial_agreement_figure"]


def spatial_agreement_figure(results: list[dict], *, dpi: int = 120):
    """One colour per results file; faint points are trials with a distinct minimum, lines their median."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13.5, 4.8), dpi=dpi)
    ax1, ax2, ax3 = fig.subplots(1, 3)
    rng = np.random.default_rng(0)
    for i, res in enumerate(results):
        color = f"C{i}"
        mus = np.array(res["frictions"], dtype=float)
        span = max(float(np.ptp(mus)), 1e-3)
        summ = res["summary"]
        for k, mu in enumerate(mus):
            sims = [t["sims"][k] for t in res["trials"] if t["distinct"]]
            e = [s["settle_error"] for s in sims]
            c = [s["cosine"] for s in sims if s["cosine"] is not None]
            ax1.plot(mu + rng.uniform(-0.01, 0.01, len(e)) * span, np.maximum(e, 1e-4), "o", color=color, alpha=0.3,
                     markersize=4)
            ax2.plot(mu + rng.uniform(-0.01, 0.01, len(c)) * span, c, "o", color=color, alpha=0.3, markersize=4)

        def med(key):
            return [np.nan if s[key] is None else s[key] for s in summ]

        lab = f"{res['hand']} + {res['object']} ({summ[0]['distinct']} of {summ[0]['trials']} trials distinct)"
        ax1.plot(mus, np.maximum(med("settle_error_median"), 1e-4), "-o", color=color, linewidth=2, label=lab)
        ax1.plot(mus, np.maximum(med("settle_position_error_median"), 1e-4), ":", color=color, linewidth=1.5,
                 label="position part (median)")
        ax2.plot(mus, med("direction_cosine_median"), "-o", color=color, linewidth=2)
        ax3.plot(mus, [s["ejected"] / max(s["trials"], 1) for s in summ], "-o", color=color, linewidth=2)
    for ax in (ax1, ax2, ax3):
        ax.axvspan(-0.02, 0.1, color="0.94", zorder=0)
        ax.set_xlabel("friction coefficient mu")
        ax.grid(alpha=0.3)
    ax1.set_yscale("log")
    ax1.set_ylabel("|rest pose - local minimum| (finger lengths; rotation x rho)")
    ax1.set_title("settle error (distinct minima): median, dotted: position only", fontsize=9.5)
    ax1.legend(fontsize=7.5, loc="upper left")
    ax2.set_ylim(-1.05, 1.05)
    ax2.set_ylabel("cos(first motion, -grad U at the start), 6-D")
    ax2.set_title("first-motion direction (distinct minima): median", fontsize=9.5)
    ax3.set_ylim(-0.03, 1.03)
    ax3.set_ylabel("fraction of trials")
    ax3.set_title("ejected (left, or no finger touching at rest)", fontsize=9.5)
    fig.suptitle("Spatial energy model against MuJoCo across friction (grey band: mu <= 0.1)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig
