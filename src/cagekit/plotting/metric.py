"""Figures of the manipulation metrics (docs: The model, The metrics).

* :func:`draw_radius_map` -- the manipulability or caging-manipulability radius over the workspace
  (x, y); for non-circular objects the value shown at (x, y) is the mean over the valid orientations.
* :func:`draw_vector_slice` -- at one pose, the generalised forces of every hand input, plain and
  cage-scaled, in a 2-D coordinate plane of (dx, dy, dbeta): the points projected onto the plane,
  the hull's section by the plane (the other component 0) and the inscribed ball, whose section is a
  circle of the same radius.  The ball touches the hull's section only where the nearest facet is
  normal to the plane; elsewhere the circle stays strictly inside.
* :func:`metric_figure` composes both for one field and its :class:`~cagekit.metrics.scores.ObjectScore`.

Every ``draw_*`` takes a matplotlib ``Axes``; figures are built on :class:`matplotlib.figure.Figure`
directly (headless, no pyplot).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["draw_radius_map", "draw_vector_slice", "hull_section", "metric_figure", "save_metric_figure",
           "best_pose_index", "PLAIN_COLOR", "CAGE_COLOR"]

PLAIN_COLOR = "#1f77b4"
CAGE_COLOR = "#d95f02"
AXIS_NAMES = ("dx (force along x, energy / length)", "dy (force along y, energy / length)",
              "dbeta (rotation force at the rim, energy / length)")


def map_values(score, which: str = "cage") -> np.ndarray:
    """(nx, ny) radius for the map: the mean over valid orientations (NaN where none is valid)."""
    R = score.cage_radius if which == "cage" else score.radius
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(R)
        n = ok.sum(axis=2)
        s = np.where(ok, R, 0.0).sum(axis=2)
        return np.where(n > 0, s / np.maximum(n, 1), np.nan)


def best_pose_index(score) -> tuple[int, int, int] | None:
    """Grid index of the valid pose with the largest caging radius (then the largest plain radius)."""
    R = np.nan_to_num(score.cage_radius, nan=-1.0)
    if R.max() <= 0:
        R = np.nan_to_num(score.radius, nan=-1.0)
    if R.max() < 0:
        return None
    return tuple(int(v) for v in np.unravel_index(np.argmax(R), R.shape))


def draw_radius_map(ax, score, *, which: str = "cage", vmax: float | None = None, cmap: str = "magma",
                    colorbar: bool = True, label: str | None = None, unit: str = "normalised length"):
    """Radius over the workspace on the valid positions (others grey); returns the mesh.  ``unit``: the
    length unit of the axis labels (:func:`cagekit.plotting.units.length_unit` of the hand)."""
    g = score.grid
    Z = np.ma.masked_invalid(map_values(score, which))
    top = vmax if vmax is not None else (float(Z.max()) if Z.count() else 1.0)
    top = top if top > 0 else 1.0
    dx = np.diff(g.x).mean() if len(g.x) > 1 else 0.1
    dy = np.diff(g.y).mean() if len(g.y) > 1 else 0.1
    xe = np.concatenate([g.x - dx / 2, g.x[-1:] + dx / 2])
    ye = np.concatenate([g.y - dy / 2, g.y[-1:] + dy / 2])
    ax.set_facecolor("0.82")
    mesh = ax.pcolormesh(xe, ye, Z.T, cmap=cmap, vmin=0.0, vmax=top, shading="flat", zorder=1)
    if colorbar:
        cb = ax.figure.colorbar(mesh, ax=ax, shrink=0.85, pad=0.02)
        cb.set_label(label or ("caging-manipulability radius r_cage" if which == "cage"
                               else "manipulability radius r"), fontsize=8)
        cb.ax.tick_params(labelsize=7)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x, along the palm ({unit})", fontsize=8)
    ax.set_ylabel(f"y, out of the palm ({unit})", fontsize=8)
    ax.tick_params(labelsize=7)
    return mesh


def _clip(poly: np.ndarray, a: float, b: float, c: float) -> np.ndarray:
    """Sutherland-Hodgman: the part of polygon ``poly`` with a x + b y + c <= 0."""
    if len(poly) == 0:
        return poly
    out = []
    v = poly @ np.array([a, b]) + c
    for k in range(len(poly)):
        p, q = poly[k], poly[(k + 1) % len(poly)]
        vp, vq = v[k], v[(k + 1) % len(poly)]
        if vp <= 0:
            out.append(p)
        if (vp < 0 < vq) or (vq < 0 < vp):
            out.append(p + (q - p) * (vp / (vp - vq)))
    return np.array(out).reshape(-1, 2)


def hull_section(points: np.ndarray, axes=(0, 1)) -> np.ndarray:
    """The section of conv(points) (N, d) by the coordinate plane ``axes`` (others 0), as a polygon (m, 2).

    Empty (0, 2) when the hull is degenerate or misses the plane.
    """
    from scipy.spatial import ConvexHull, QhullError

    P = np.asarray(points, dtype=float)
    P = P[np.all(np.isfinite(P), axis=1)]
    i, j = axes
    if P.shape[1] == 2:
        try:
            return P[ConvexHull(P).vertices]
        except (QhullError, ValueError):
            return np.zeros((0, 2))
    try:
        eq = ConvexHull(P).equations
    except (QhullError, ValueError):
        return np.zeros((0, 2))
    big = 10.0 * (np.abs(P).max() + 1e-12)
    poly = np.array([[-big, -big], [big, -big], [big, big], [-big, big]])
    for e in eq:
        poly = _clip(poly, e[i], e[j], e[-1])
        if len(poly) == 0:
            break
    return poly


def _draw_sets(ax, plain, scaled, r_plain, r_cage, axes, secs, max_points, seed, labels: bool):
    from matplotlib.patches import Circle, Polygon

    i, j = axes
    rng = np.random.default_rng(seed)
    for pts, sec, color, name, r in ((plain, secs[0], PLAIN_COLOR, "plain", r_plain),
                                     (scaled, secs[1], CAGE_COLOR, "cage-scaled", r_cage)):
        show = pts if len(pts) <= max_points else pts[rng.choice(len(pts), max_points, replace=False)]
        ax.scatter(show[:, i], show[:, j], s=2.0, color=color, alpha=0.25, linewidths=0, rasterized=True, zorder=2)
        if len(sec) >= 3:
            ax.add_patch(Polygon(sec, closed=True, facecolor=color, alpha=0.10, edgecolor=color, linewidth=1.6,
                                 zorder=3, label=f"hull section, {name}" if labels else None))
        if r > 0:
            ax.add_patch(Circle((0, 0), r, facecolor="none", edgecolor=color, linewidth=2.0, linestyle="--",
                                zorder=4, label=f"inscribed ball, {name}: r = {r:.3g}" if labels else None))
    ax.axhline(0, color="0.8", linewidth=0.6, zorder=1)
    ax.axvline(0, color="0.8", linewidth=0.6, zorder=1)
    ax.plot([0], [0], "+", color="k", markersize=6, zorder=5)


def draw_vector_slice(ax, plain: np.ndarray, scaled: np.ndarray, r_plain: float, r_cage: float, axes=(0, 1), *,
                      legend: bool = True, max_points: int = 4000, seed: int = 0, inset: bool = True):
    """The force sets at one pose in the coordinate plane ``axes`` of (dx, dy, dbeta).

    The view is zoomed on the hull sections (forces far outside are cut off and counted); when the
    balls are small beside the hulls, an inset magnifies the neighbourhood of the origin.
    """
    i, j = axes
    secs = [hull_section(p, axes) for p in (plain, scaled)]
    _draw_sets(ax, plain, scaled, r_plain, r_cage, axes, secs, max_points, seed, labels=True)
    ext = max([r_plain, r_cage] + [float(np.abs(sc).max()) for sc in secs if len(sc)])
    if not ext > 0:
        ext = float(np.abs(np.concatenate([plain[:, [i, j]], scaled[:, [i, j]]])).max()) if len(plain) else 1.0
    ext = 1.3 * (ext if ext > 0 else 1.0)
    outside = int(np.sum(np.any(np.abs(plain[:, [i, j]]) > ext, axis=1)))
    if outside:
        ax.text(0.02, 0.02, f"{outside} plain forces beyond the view", transform=ax.transAxes, ha="left",
                va="bottom", fontsize=6.5, color="0.35")
    ax.set_xlim(-ext, ext)
    ax.set_ylim(-ext, ext)
    ax.set_aspect("equal")
    ax.set_xlabel(AXIS_NAMES[i], fontsize=8)
    ax.set_ylabel(AXIS_NAMES[j], fontsize=8)
    ax.tick_params(labelsize=7)
    zoom = 2.2 * max(r_plain, r_cage)
    if inset and zoom > 0 and zoom < ext / 3:
        sub = ax.inset_axes([0.62, 0.62, 0.36, 0.36])
        _draw_sets(sub, plain, scaled, r_plain, r_cage, axes, secs, max_points, seed, labels=False)
        sub.set_xlim(-zoom, zoom)
        sub.set_ylim(-zoom, zoom)
        sub.set_aspect("equal")
        sub.tick_params(labelsize=5.5, length=2, pad=1)
        ax.indicate_inset_zoom(sub, edgecolor="0.4", linewidth=0.6)
    if legend:
        ax.legend(loc="upper left", fontsize=6.5, frameon=True, framealpha=0.85)


#: Size (inches) of :func:`metric_figure` (``cagekit plot metric``).
FIGSIZE = (13.0, 9.4)


def metric_figure(field, score, pose_index=None, *, containment: bool = True, dpi: int = 120):
    """The metric figure of one object: radius maps and the force sets at one pose.

    Top: maps of the manipulability radius r and of the caging-manipulability radius r_cage (one
    colour scale) with the palm, the finger bases and the chosen pose.  Bottom: the force sets at
    that pose (default :func:`best_pose_index`) in the planes (dx, dy), (dx, dbeta), (dy, dbeta)
    (only (dx, dy) for circles), with the displaced fingers of the input of largest cage strength.

    Returns ``(fig, info)`` with the pose index, pose and the two radii there.
    """
    from matplotlib.figure import Figure

    from cagekit.metrics.ball import inscribed_ball_radius
    from cagekit.metrics.scores import pose_vector_sets
    from cagekit.plotting.layers import DISPLACED_STYLE, draw_hand, draw_object, draw_palm
    from cagekit.plotting.units import length_unit

    g = field.grid
    if pose_index is None:
        pose_index = best_pose_index(score)
    fig = Figure(figsize=FIGSIZE, dpi=dpi)
    d = score.dims
    gs = fig.add_gridspec(2, 6, height_ratios=[1.0, 1.0], hspace=0.32, wspace=0.9)
    ax_r = fig.add_subplot(gs[0, 0:3])
    ax_c = fig.add_subplot(gs[0, 3:6])
    # Separate colour scales: r_cage is several times smaller than r (the titles give the means).
    draw_radius_map(ax_r, score, which="plain", unit=length_unit(field.hand))
    draw_radius_map(ax_c, score, which="cage", unit=length_unit(field.hand))
    orient = " (mean over orientations)" if len(g.beta) > 1 else ""
    ax_r.set_title(f"manipulability radius r{orient}\nmean {score.mean_radius:.3g} over Q = {score.Q} valid poses",
                   fontsize=9)
    ax_c.set_title(f"caging-manipulability radius r_cage{orient}\nmean {score.mean_cage_radius:.3g}, "
                   f"H_O = {score.H_O:.4g}", fontsize=9)
    info = {"pose_index": pose_index, "pose": None, "radius": None, "cage_radius": None}
    xlim = (float(g.x[0]) - 0.08, float(g.x[-1]) + 0.08)
    for ax in (ax_r, ax_c):
        draw_palm(ax, field.hand, xlim=xlim)
        ax.set_xlim(*xlim)
        ax.set_ylim(-0.06, float(g.y[-1]) + 0.08)
    if pose_index is None:
        fig.suptitle(f"{field.hand.name}, {field.shape.spec}: no valid pose", fontsize=11)
        return fig, info
    ix, iy, ib = pose_index
    pose = (float(g.x[ix]), float(g.y[iy]), float(g.beta[ib]))
    plain, scaled, strength = pose_vector_sets(field, pose_index, containment=containment)
    r0 = inscribed_ball_radius(plain)
    r1 = inscribed_ball_radius(scaled)
    info.update(pose=pose, radius=r0, cage_radius=r1)
    for ax in (ax_r, ax_c):
        draw_object(ax, field.shape, pose, facecolor="white", alpha=0.35, label=None)
    # The tightest cage among the inputs that push at this pose.
    force = np.linalg.norm(plain, axis=1)
    cand = np.where(force > 0, strength, -1.0)
    k = int(np.argmax(cand))
    if cand[k] >= 0:
        cfg = field.displaced(k)[0][ix, iy, ib]
        style = dict(DISPLACED_STYLE, linewidth=2.2, markersize=3.5)
        draw_hand(ax_c, field.hand, cfg, style=style, label=f"displaced fingers of the tightest cage at the star "
                                                            f"(cage strength s = {strength[k]:.2f})")
        handles, labels = ax_c.get_legend_handles_labels()
        keep = [n for n, lab in enumerate(labels) if lab != "palm"]
        ax_c.legend([handles[n] for n in keep], [labels[n] for n in keep], loc="upper center",
                    bbox_to_anchor=(0.5, -0.13), fontsize=7, frameon=False)
    planes = [(0, 1), (0, 2), (1, 2)] if d == 3 else [(0, 1)]
    span = 6 // len(planes)
    for n, axes in enumerate(planes):
        ax = fig.add_subplot(gs[1, n * span:(n + 1) * span])
        draw_vector_slice(ax, plain, scaled, r0, r1, axes, legend=False)
        if n == 0:
            handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.065), ncol=4, fontsize=8, frameon=False)
    beta_txt = f", beta = {math.degrees(pose[2]):.0f} deg" if len(g.beta) > 1 else ""
    fig.text(0.5, 0.475, f"At the star, pose ({pose[0]:.2f}, {pose[1]:.2f}{beta_txt}): the {len(plain)} hand inputs' "
             f"forces -grad U* (blue) and the same scaled by their cage strength (orange), r = {r0:.3g}, "
             f"r_cage = {r1:.3g}.\n" + ("Points: the forces; shaded: their convex hull; dashed: the inscribed ball."
                                         if d == 2 else
                                         "Points: the forces projected on each plane; shaded: the section of the "
                                         "3-D convex hull by the plane; dashed: the inscribed ball (its section)."),
             ha="center", va="top", fontsize=8.5)
    fig.suptitle(f"{field.hand.name}, {field.shape.spec}: manipulability over the workspace "
                 f"(U_max = {field.hand.u_max:.3g})", fontsize=11)
    return fig, info


def save_metric_figure(field, score, path, pose_index=None, **kw) -> dict:
    """Write :func:`metric_figure` to ``path``; returns its info."""
    fig, info = metric_figure(field, score, pose_index, **kw)
    fig.savefig(path, bbox_inches="tight", pad_inches=0.15)
    return info
