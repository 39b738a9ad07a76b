"""Design-space figures of sweeps (planar topologies), in the spirit of the dissertation's figure."""

from __future__ import annotations


import numpy as np

__all__ = ["planar_design_space", "passive_design_space", "planar_definition", "passive_definition", "draw_hand"]


def draw_hand(ax, hand, alpha=None, **kw):
    """Draw a planar hand's fingers (default: at their open configuration) and its palm."""
    from cagekit.kinematics.fk import finger_points

    xs = []
    for k, f in enumerate(hand.fingers):
        a = f.lo if alpha is None else hand.split(alpha)[k]
        pts = finger_points(f, a)
        ax.plot(pts[:, 0], pts[:, 1], "-o", ms=2, lw=kw.get("lw", 1.5), color=kw.get("color", "k"))
        xs += [f.base[0]]
    ax.plot([min(xs), max(xs)], [0, 0], color="0.4", lw=3, solid_capstyle="butt")
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _layout(rows, topology, p_vals, d_vals, phi_vals):
    """Image (rows over p x phi2, cols over d x phi1 x phi3) of each design's value; NaN where absent."""
    n_p = topology.count("P")
    nphi = len(phi_vals)
    sub_c = nphi ** (1 if n_p >= 1 else 0) * (nphi if n_p >= 3 else 1)
    sub_r = nphi if n_p >= 2 else 1
    nd = len(d_vals) if len(topology) > 1 else 1
    img = {k: np.full((len(p_vals) * sub_r, nd * sub_c), np.nan) for k in ("H", "H_free")}
    for r in rows:
        pr = r["params"]
        ip = int(np.argmin(np.abs(np.array(p_vals) - pr["p"])))
        idd = int(np.argmin(np.abs(np.array(d_vals) - pr["d"]))) if nd > 1 else 0
        ph = [int(np.argmin(np.abs(np.array(phi_vals) - v))) for v in pr.get("phi", [])]
        c1 = ph[0] if n_p >= 1 else 0
        rr = ph[1] if n_p >= 2 else 0
        c3 = ph[2] if n_p >= 3 else 0
        row = ip * sub_r + rr
        col = idd * sub_c + c3 * nphi + c1 if n_p >= 3 else idd * sub_c + c1
        img["H"][row, col] = r["score"] if r["score"] is not None else np.nan
        img["H_free"][row, col] = r["extra"].get("H_free", np.nan)
    return img, sub_r, sub_c, nd


#: Font sizes of the design-space figures (points): readable when the PNG is shown at its size.
FONT = {"tick": 8.5, "label": 9.5, "title": 10.5, "block": 12.0, "suptitle": 13.0}


def _tick_labels(values, max_labels: int = 6) -> list[str]:
    """Labels for ``values`` with at most ``max_labels`` shown (every k-th, the others blank), so they do not
    run together on a narrow axis."""
    k = max(1, -(-len(values) // max_labels))
    return [f"{v:.3g}" if i % k == 0 else "" for i, v in enumerate(values)]


def planar_definition(config: dict) -> str:
    """One line stating how a planar sweep's H is normalised and which cage rule it uses (stores written
    before 2026-12 have neither key: per valid pose, with containment)."""
    norm = config.get("normalisation", "per_valid_pose")
    q = "Q = palm-free grid poses, same for every design" if norm == "workspace" else "Q = each design's valid poses"
    rule = "gap + containment" if config.get("containment", True) else "gap rule (smallest width)"
    return f"H = sum r_cage / (U_max Q), {q}; cage: {rule}"


def passive_definition(config: dict) -> str:
    """One line stating the reading of the passive study's palm width (before 2026-12: the whole palm)."""
    if config.get("palm", "full") == "half":
        return "p_w = palm centre to each finger base (bases at x = +-p_w)"
    return "p_w = the whole palm (bases at x = +-p_w / 2)"


def planar_design_space(rows: list[dict], config: dict, path=None, *, title: str | None = None,
                        subtitle: str | None = None, dpi: int = 110):
    """One block per topology: H over (p, d) (phi sub-cells for prismatic joints), the no-caging
    analogue beside it on the same scale, and the best design drawn open.  Returns the figure.

    Blocks are laid out up to two across (one topology: one block, the figure as wide as it);
    ``title`` replaces the default title, ``subtitle`` adds a line under it (default: how H is normalised
    and the cage rule, from ``config``; :func:`planar_definition`)."""
    import matplotlib

    if subtitle is None:
        subtitle = planar_definition(config)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cagekit.design.topologies import PlanarDesign

    topologies = [t for t in config["topologies"] if any(r["params"].get("topology") == t for r in rows)]
    ncol = max(1, min(2, len(topologies)))  # two across: readable when the page shows the PNG at its width
    nrow = int(np.ceil(len(topologies) / ncol))
    head = 0.9 + (0.3 if subtitle else 0.0) + (0.25 if ncol == 1 else 0.0)
    fig = plt.figure(figsize=(6.6 * ncol, 3.1 * nrow + head), layout="constrained")
    subs = fig.subfigures(nrow, ncol, squeeze=False)
    vmax = max((r["score"] or 0.0) for r in rows) or 1.0
    vmax_f = max((r["extra"].get("H_free") or 0.0) for r in rows) or 1.0
    for k, t in enumerate(topologies):
        sf = subs[k // ncol][k % ncol]
        trows = [r for r in rows if r["params"].get("topology") == t]
        img, sub_r, sub_c, nd = _layout(trows, t, config["p_values"], config["d_values"], config["phi_values"])
        axs = sf.subplots(1, 3, gridspec_kw={"width_ratios": [1, 1, 0.9]})
        for ax, key, vm, name, cl in ((axs[0], "H", vmax, "H (caging)", "H, caging manipulability"),
                                      (axs[1], "H_free", vmax_f, "no caging", "H without caging")):
            m = ax.imshow(img[key], origin="lower", cmap="viridis", vmin=0, vmax=vm, aspect="auto",
                          extent=(0, nd, 0, len(config["p_values"])), interpolation="nearest")
            cb = sf.colorbar(m, ax=ax, shrink=0.9, pad=0.02)
            cb.ax.tick_params(labelsize=FONT["tick"])
            cb.set_label(cl, fontsize=FONT["label"])
            ax.set_xticks(np.arange(nd) + 0.5)
            ax.set_xticklabels(_tick_labels(config["d_values"][:nd]) if nd > 1 else ["-"], fontsize=FONT["tick"])
            ax.set_yticks(np.arange(len(config["p_values"])) + 0.5)
            ax.set_yticklabels(_tick_labels(config["p_values"], 8), fontsize=FONT["tick"])
            for g in range(1, nd):
                ax.axvline(g, color="w", lw=0.6)
            for g in range(1, len(config["p_values"])):
                ax.axhline(g, color="w", lw=0.6)
            ax.set_xlabel("d" + (" (phi sub-cells)" if "P" in t else ""), fontsize=FONT["label"])
            ax.set_title(name, fontsize=FONT["title"])
        axs[0].set_ylabel("p (half palm)", fontsize=FONT["label"])
        best = max(trows, key=lambda r: (r["score"] if r["score"] is not None else -1.0))
        design = PlanarDesign.from_params(best["params"])
        hd = design.hand()
        draw_hand(axs[2], hd, hd.lo + 0.5 * (hd.hi - hd.lo))  # half closed: shows the chain's shape
        axs[2].set_title(f"best H = {best['score']:.3g}\n(half closed)", fontsize=FONT["title"])
        sf.suptitle(t, fontsize=FONT["block"], fontweight="bold")
    shared = (f"scales shared across topologies: H to {vmax:.3g}, no caging to {vmax_f:.3g}" if len(topologies) > 1
              else f"H to {vmax:.3g}, no caging to {vmax_f:.3g}")
    if title is None:
        title = "Planar design space: H over half palm width p and distal length d"
        title += f"\n({shared})"
    fig.suptitle(title + (f"\n{subtitle}" if subtitle else ""), fontsize=FONT["suptitle"])
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


def _cell_edges(values) -> tuple[float, float]:
    """Outer edges of image cells centred on the sorted ``values`` (a single value gets a cell of 10%
    of its size, or 0.1), so that each cell sits on its parameter value and no axis range is empty."""
    v = np.asarray(values, dtype=float)
    step = (v[-1] - v[0]) / (len(v) - 1) if len(v) > 1 else max(0.1 * abs(v[0]), 0.1)
    return float(v[0] - step / 2), float(v[-1] + step / 2)


def passive_design_space(rows: list[dict], config: dict, path=None, *, title: str | None = None,
                         subtitle: str | None = None, dpi: int = 110):
    """The dissertation-style grid of the passive sweep: rows palm width, columns pulley ratio
    r_d / r_p, each panel proximal link length (x) against stiffness ratio k_d / k_p (y), colour c_T.

    Panels are at least 1.9 x 1.6 inches and text 8.5 pt or more; ``title`` replaces the default title,
    ``subtitle`` adds a line under it (default: the reading of the palm width p_w, from ``config``)."""
    import matplotlib

    if subtitle is None:
        subtitle = passive_definition(config)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = config["table"]
    pw, rd, kd, lp = (np.array(t[k]) for k in ("p_w", "r_d", "k_d", "l_p"))
    rp, kp = t["r_p"][0], t["k_p"][0]
    img = np.full((len(pw), len(rd), len(kd), len(lp)), np.nan)
    for r in rows:
        p = r["params"]
        i = (int(np.argmin(abs(pw - p["p_w"]))), int(np.argmin(abs(rd - p["r_d"]))),
             int(np.argmin(abs(kd - p["k_d"]))), int(np.argmin(abs(lp - p["l_p"]))))
        img[i] = np.nan if r["score"] is None else r["score"]
    vmax = np.nanmax(img) if np.isfinite(img).any() else 1.0
    fig, axs = plt.subplots(len(pw), len(rd), figsize=(1.9 * len(rd) + 2.4, 1.6 * len(pw) + 1.6),
                            sharex=True, sharey=True, squeeze=False, layout="constrained")
    best = max(rows, key=lambda r: r["score"] if r["score"] is not None else -1.0)
    for a in range(len(pw)):
        for b in range(len(rd)):
            ax = axs[len(pw) - 1 - a, b]  # palm width grows upward
            m = ax.imshow(img[a, b], origin="lower", aspect="auto", cmap="magma", vmin=0, vmax=vmax,
                          extent=(*_cell_edges(lp), *_cell_edges(kd / kp)), interpolation="nearest")
            bp = best["params"]
            if abs(bp["p_w"] - pw[a]) < 1e-12 and abs(bp["r_d"] - rd[b]) < 1e-12:
                ax.plot(bp["l_p"], bp["k_d"] / kp, "c*", ms=12, mec="k")
            ax.tick_params(labelsize=FONT["tick"])
            if a == len(pw) - 1:
                ax.set_title(f"r_d/r_p = {rd[b] / rp:.2f}", fontsize=FONT["title"])
            if b == 0:
                ax.set_ylabel(f"p_w = {pw[a]:.2f}", fontsize=FONT["title"])
    fig.supxlabel("proximal link length l_p", fontsize=FONT["label"] + 0.5)
    fig.supylabel("stiffness ratio k_d/k_p (rows: palm width p_w)", fontsize=FONT["label"] + 0.5)
    cb = fig.colorbar(m, ax=axs, shrink=0.7)
    cb.set_label("total cage score c_T", fontsize=FONT["label"] + 0.5)
    cb.ax.tick_params(labelsize=FONT["tick"])
    if title is None:
        title = (f"Passive caging design space\n({len(rows)} designs; columns: pulley ratio; * best c_T = "
                 f"{best['score']:.4g})")
    fig.suptitle(title + (f"\n{subtitle}" if subtitle else ""), fontsize=FONT["suptitle"])
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig
