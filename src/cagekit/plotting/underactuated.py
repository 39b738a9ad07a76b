"""Figures of under-actuated tendon hands (docs: The model, Under-actuated fingers and passive caging).

* :func:`plot_free_swing`: a gripper's free-swing closing, finger poses along the path.
* :func:`plot_closing_study`: the case study (:func:`cagekit.underactuated.casestudy.closing_study`),
  energy maps of a tendon finger closing on a circle against a static thumb, one panel per input.
* :func:`plot_cage_space`: the grasp-polygon cage test of a passive design for one circle: the
  caging configurations and the caged object-contact space in (theta_R, theta_L), and the passive
  caging map over the starting positions.

Like :mod:`cagekit.plotting.field`, figures are :class:`matplotlib.figure.Figure` objects (no
pyplot, headless); each function returns the figure and writes it when given ``path``.
"""

from __future__ import annotations


import numpy as np

__all__ = ["plot_free_swing", "plot_closing_study", "plot_cage_space", "design_hand"]


def _figure(w: float, h: float):
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), constrained_layout=True)


def _save(fig, path, dpi: int):
    if path is not None:
        fig.savefig(path, dpi=dpi, bbox_inches="tight", pad_inches=0.12)  # no label cut at the edges
    return fig


def design_hand(design):
    """A :class:`~cagekit.kinematics.model.Hand` from a Hand, a hand reference, a
    :class:`~cagekit.underactuated.passive.PassiveDesign` or a dict of its parameters."""
    from cagekit.kinematics.model import Hand
    from cagekit.underactuated.passive import PassiveDesign
    from cagekit.underactuated.tendon import tendon_hand

    if isinstance(design, Hand):
        return design
    if isinstance(design, str):
        from cagekit.kinematics.handfile import load_hand

        return load_hand(design)
    p = design.params() if isinstance(design, PassiveDesign) else dict(design)
    name = design.id if isinstance(design, PassiveDesign) else "design"
    return tendon_hand(p["l_p"], p["l_d"], p["r_p"], p["r_d"], p["k_p"], p["k_d"], p["p_w"], name=name)


def _palm(ax, hand, pad=0.08):
    xs = [f.base[0] for f in hand.fingers]
    lo, hi = min(xs) - pad, max(xs) + pad
    ax.fill_between([lo, hi], [-0.05, -0.05], [0, 0], color="0.55", zorder=2, linewidth=0)


def plot_free_swing(design, n_poses: int = 9, *, ax=None, path=None, dpi: int = 120, title: str | None = None):
    """Finger poses along the free-swing closing path (proximal angle 0 to pi), both fingers.

    ``design``: a hand with coupled fingers (``builtin:t42``), a passive design or its parameters.
    Poses are coloured from open (light) to closed (dark); the fingertip path is dashed.
    """
    from matplotlib import colormaps

    from cagekit.kinematics.fk import finger_points
    from cagekit.underactuated.tendon import free_swing_config

    hand = design_hand(design)
    fig = None
    if ax is None:
        fig = _figure(5.6, 4.2)
        ax = fig.add_subplot()
    cmap = colormaps["viridis_r"]
    _palm(ax, hand)
    for f in hand.fingers:
        if f.coupling is None:
            continue
        th = np.linspace(f.lo[0], f.hi[0], 400)
        tip = finger_points(f, free_swing_config(f, th))[:, -1]
        ax.plot(tip[:, 0], tip[:, 1], color="0.4", linestyle="--", linewidth=0.9, zorder=3)
        for k, t in enumerate(np.linspace(f.lo[0], f.hi[0], n_poses)):
            p = finger_points(f, free_swing_config(f, t))
            ax.plot(p[:, 0], p[:, 1], "-o", color=cmap(0.15 + 0.8 * k / max(n_poses - 1, 1)), linewidth=2.0,
                    markersize=3, zorder=4)
    cps = [f.coupling for f in hand.fingers if f.coupling is not None]
    if title is None and cps:
        cp = cps[0]
        title = (f"{hand.name}: free swing, theta_d = {cp.ratio:.3g} theta_p (distal stop pi/2)\n"
                 f"r_p, r_d = {cp.pulley_radii[0]:.3g}, {cp.pulley_radii[1]:.3g}; k_p, k_d = {cp.stiffness[0]:.3g}, "
                 f"{cp.stiffness[1]:.3g}")
    if title:
        ax.set_title(title, fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("x (finger lengths)")
    ax.set_ylabel("y (finger lengths)")
    return _save(fig, path, dpi) if fig is not None else ax


def plot_closing_study(study, *, path=None, dpi: int = 120, arrows: bool = False):
    """One panel per tendon input: the energy map, the hand, where the circle settles and the
    low-energy region (outlined), on one colour scale."""
    from cagekit.plotting.field import plot_field

    field = study.field
    n = len(study.tendon_inputs)
    vmax = 0.0
    for k in range(n):
        E = study.energy(k)
        if np.isfinite(E).any():
            vmax = max(vmax, float(np.nanmax(E)))
    vmax = vmax if vmax > 0 else None
    fig = _figure(3.6 * n + 0.8, 4.6)
    axes = fig.subplots(1, n, sharey=True, squeeze=False)[0]
    g = field.grid
    for k, ax in enumerate(axes):
        u = study.tendon_inputs[k]
        if study.settled_held[k]:
            x, y = study.settled[k]
            what = f"held, settles at ({x:.2f}, {y:.2f})"
        else:
            what = "not held"
        plot_field(ax, field, int(study.inputs[k]), 0, vmax=vmax, colorbar=k == n - 1, arrows=arrows,
                   legend=False, title=f"tendon input u = {u:.2f}, thumb {study.thumb:.2f} rad\n{what}")
        if study.low[k].any():
            ax.contour(g.x, g.y, study.low[k].T.astype(float), levels=[0.5], colors="white", linewidths=1.6,
                       linestyles="-", zorder=6)
            ax.plot(*study.centroid[k], marker="+", color="white", markersize=10, markeredgewidth=2, zorder=9)
        if k > 0:
            ax.set_ylabel("")
    from cagekit.plotting.layers import legend_entries

    handles, labels = legend_entries(axes[0])
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.get_layout_engine().set(rect=(0, 0.06, 1, 0.94))
    fig.suptitle(f"{field.hand.name}, {field.shape.spec}: closing the tendon finger against a static thumb "
                 f"(white: low-energy region, + its centroid)", fontsize=10)
    return _save(fig, path, dpi)


def plot_cage_space(design, radius: float, *, n: int = 91, grid=None, path=None, dpi: int = 120):
    """The cage test of a passive design for a circle of radius ``radius``.

    Left: the free-swing configuration space (theta_R, theta_L), caging configurations shaded,
    samples of the object-contact space (closing from a grid of starting positions; circle touching
    both fingers) as dots, the caged ones coloured by c_q.  Right: the starting positions coloured
    by 1 - c_q where closing cages the circle, with the open hand and one caging closure drawn.
    """
    from matplotlib.colors import ListedColormap

    from cagekit.underactuated.cagespace import caging_configurations, contact_space, free_swing_points
    from cagekit.underactuated.passive import PassiveDesign

    p = design.params() if isinstance(design, PassiveDesign) else dict(design)
    args = (p["l_p"], p["l_d"], p["r_p"], p["r_d"], p["k_p"], p["k_d"], p["p_w"])
    cc = caging_configurations(*args, radius=radius, n=n)
    cs = contact_space(*args, radius=radius, grid=grid)
    fig = _figure(11.8, 5.2)
    fig.get_layout_engine().set(w_pad=0.12, wspace=0.12, h_pad=0.1)  # colour bar label clear of the right panel
    a1, a2 = fig.subplots(1, 2)
    th = np.degrees(cc.theta)
    a1.imshow(cc.caged.T, origin="lower", extent=(th[0], th[-1], th[0], th[-1]), cmap=ListedColormap(["white",
              "#cfe3f5"]), interpolation="nearest", aspect="equal", zorder=1)
    if cc.caged.any() and not cc.caged.all():
        a1.contour(th, th, cc.caged.T.astype(float), levels=[0.5], colors="#1f77b4", linewidths=1.2, zorder=5)
    d = np.degrees(cs.theta)
    touch = cs.both_touch & ~cs.caged
    a1.scatter(d[touch, 0], d[touch, 1], s=2, color="0.55", label="touches both, not caged", zorder=3)
    sc = a1.scatter(d[cs.caged, 0], d[cs.caged, 1], s=3, c=cs.c_q[cs.caged], cmap="magma_r", vmin=0, vmax=1,
                    label="caged (colour: c_q)", zorder=4)
    fig.colorbar(sc, ax=a1, label="cage quality c_q = L_open / 2r", shrink=0.8)
    a1.set_xlabel("theta_R (deg)")
    a1.set_ylabel("theta_L (deg)")
    a1.set_title("free-swing configurations: caging (shaded, outlined),\nobject-contact space (dots)", fontsize=9)
    leg = a1.legend(loc="upper left", fontsize=7, markerscale=2)
    for h in leg.legend_handles:   # the pale end of magma_r is nearly invisible on white without an edge
        if hasattr(h, "set_edgecolor"):
            h.set_edgecolor("0.2")
            h.set_linewidth(0.6)
    # Starting positions.
    score = np.where(cs.caged, 1.0 - cs.c_q, np.nan)
    a2.scatter(cs.centre[~cs.caged, 0], cs.centre[~cs.caged, 1], s=3, color="0.85", zorder=1)
    sc2 = a2.scatter(cs.centre[cs.caged, 0], cs.centre[cs.caged, 1], s=5, c=score[cs.caged], cmap="viridis",
                     vmin=0, vmax=1, zorder=2)
    fig.colorbar(sc2, ax=a2, label="1 - c_q where closing cages the circle", shrink=0.8)
    hand = design_hand(p)
    _palm(a2, hand)
    for side in ("right", "left"):
        q = free_swing_points(*args, theta_p=0.0, side=side)
        a2.plot(q[:, 0], q[:, 1], "-o", color="0.2", markersize=3, linewidth=2, zorder=4)
    if cs.caged.any():
        # A representative caging closure: the caged start nearest the centroid of the caged starts.
        idx = np.flatnonzero(cs.caged)
        best = int(idx[np.argmin(np.linalg.norm(cs.centre[idx] - cs.centre[idx].mean(axis=0), axis=1))])
        from matplotlib.patches import Circle

        for side, t in (("right", cs.theta[best, 0]), ("left", cs.theta[best, 1])):
            q = free_swing_points(*args, theta_p=t, side=side)
            a2.plot(q[:, 0], q[:, 1], "-o", color="#d62728", markersize=3, linewidth=2.4, zorder=5)
        a2.add_patch(Circle(cs.centre[best], radius, fill=False, edgecolor="#d62728", linewidth=1.5, zorder=5))
    a2.set_aspect("equal")
    a2.set_xlabel("x (finger lengths)")
    a2.set_ylabel("y (finger lengths)")
    a2.set_title(f"starting positions (circle r = {radius:.3g}); red: one caging closure", fontsize=9)
    name = design.id if isinstance(design, PassiveDesign) else "design"
    fig.suptitle(f"{name}: l_p = {p['l_p']:.3g}, p_w = {p['p_w']:.3g}, r_d/r_p = {p['r_d'] / p['r_p']:.3g}, "
                 f"k_d/k_p = {p['k_d'] / p['k_p']:.3g}", fontsize=10)
    return _save(fig, path, dpi)
