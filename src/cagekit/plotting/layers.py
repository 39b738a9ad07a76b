"""The layers of an energy-field figure: each ``draw_*`` takes a matplotlib ``Axes`` and draws one
(energy contours, gradient arrows, the not-held poses, fingers, object, palm), so figures can be
composed freely (:func:`cagekit.plotting.field.plot_field` draws them all).

Lengths are in the hand frame; sizes drawn in data units scale with the hand
(:func:`cagekit.plotting.units.length_scale`).  Grids are an
:class:`~cagekit.energy.field.EnergyField`'s, arrays (nx, ny, nb) over x, y and beta.
"""

from __future__ import annotations

import math

import numpy as np

from cagekit.energy.basins import held_mask
from cagekit.plotting.units import energy_label, length_scale

__all__ = ["INVALID_COLOR", "COMMANDED_STYLE", "DISPLACED_STYLE", "draw_energy", "zero_slice", "draw_gradient",
           "draw_hand", "draw_object", "draw_palm", "draw_free", "legend_entries"]

INVALID_COLOR = "0.88"

COMMANDED_STYLE = {"color": "0.15", "linestyle": (0, (4, 2.5)), "linewidth": 1.6, "marker": "o",
                   "markersize": 3.5, "markerfacecolor": "white", "zorder": 8}
DISPLACED_STYLE = {"color": "#d62728", "linestyle": "-", "linewidth": 3.2, "marker": "o", "markersize": 5,
                   "markerfacecolor": "white", "markeredgewidth": 1.3, "solid_capstyle": "round", "zorder": 7}


def _slice(field, input_index: int, beta_index: int):
    E = field.energy(input_index)[0][:, :, beta_index]
    valid = field.valid[:, :, beta_index]
    return E, valid


def draw_energy(ax, field, input_index: int, beta_index: int = 0, *, levels=14, vmax: float | None = None,
                cmap: str = "viridis", colorbar: bool = True, mark_invalid: bool = True):
    """Filled energy contours over x-y at one orientation, on the valid poses.

    ``levels``: number of levels or explicit level values; ``vmax``: top of the colour scale (to
    share one scale between figures).  With ``mark_invalid`` the Axes background is grey, so the
area left uncovered -- the invalid poses -- reads as such.
    Returns the contour set.
    """
    g = field.grid
    E, valid = _slice(field, input_index, beta_index)
    Z = np.ma.masked_where(~valid | ~np.isfinite(E), E)
    top = vmax if vmax is not None else (float(Z.max()) if Z.count() else 0.0)
    if top <= 0:
        # U* = 0 at every pose shown (e.g. the open hand): a fixed 0-1 scale, not one stretched over
        # rounding noise (plot_field says so in its title).
        top = 1.0
    if np.isscalar(levels):
        from matplotlib.ticker import MaxNLocator

        levels = MaxNLocator(nbins=int(levels), min_n_ticks=4).tick_values(0.0, top)
        levels = levels[levels >= 0]
    cs = ax.contourf(g.x, g.y, Z.T, levels=levels, cmap=cmap, extend="max" if vmax is not None else "neither",
                     zorder=1)
    if mark_invalid:
        ax.set_facecolor(INVALID_COLOR)
    if colorbar:
        cax = ax.inset_axes([1.025, 0.0, 0.03, 1.0])  # exactly as tall as the (equal-aspect) axes
        cb = ax.figure.colorbar(cs, cax=cax)
        cb.set_label(energy_label(field.hand))
    return cs


def zero_slice(field, input_index: int, beta_index: int = 0) -> bool:
    """True when U* is 0 (or undefined) at every valid pose of the x-y slice: :func:`draw_energy` then uses
    a fixed 0-1 colour scale."""
    E, valid = _slice(field, input_index, beta_index)
    vals = E[valid & np.isfinite(E)]
    return not (vals > 0).any()


def draw_gradient(ax, field, input_index: int, beta_index: int = 0, *, color: str = "white",
                  length: float = 1.3, min_fraction: float = 0.04, max_arrows: int = 26,
                  clip_percentile: float = 90.0, bounds=None):
    """Arrows of the generalised force -grad U* (x and y components) at the valid poses.

    Arrow lengths are proportional to the force up to its ``clip_percentile`` percentile over the
    valid poses, drawn ``length`` arrow spacings long; the few stronger forces (typically at the
    edge of reach, where U* drops to 0 within one grid step) are drawn at that length, so that
    they do not shrink all others to dots.  Forces below ``min_fraction`` of that reference are not
    drawn (flat regions).  On fine grids every k-th
    pose is used so that there are at most ``max_arrows`` arrows across.  With ``bounds`` (x0, x1, y0, y1:
    the axes limits) an arrow that would leave them -- on the grid's outer rows, pointing out -- is
    shortened to end inside (drawn whole, not cut into a box by the axes edge).  Returns the quiver or None.
    """
    g = field.grid
    W = field.gradient(input_index)[0][:, :, beta_index, :2]
    valid = field.valid[:, :, beta_index] & np.all(np.isfinite(W), axis=-1)
    mag = np.hypot(W[..., 0], W[..., 1])
    if not valid.any() or not np.any(mag[valid] > 0):
        return None
    top = float(np.percentile(mag[valid], clip_percentile))
    if top <= 0:
        top = float(mag[valid].max())
    stride = max(1, math.ceil(len(g.x) / max_arrows))
    sub = np.zeros_like(valid)
    sub[::stride, ::stride] = True
    show = valid & sub & (mag > min_fraction * top)
    X, Y = np.meshgrid(g.x, g.y, indexing="ij")
    step = stride * min(np.min(np.diff(g.x)) if len(g.x) > 1 else 1.0,
                        np.min(np.diff(g.y)) if len(g.y) > 1 else 1.0)
    scale = top / (length * step)
    U, V = W[..., 0][show], W[..., 1][show]
    m = np.hypot(U, V)
    shrink = np.minimum(1.0, top / np.maximum(m, 1e-300))  # clip the few longest arrows to ``length``
    if bounds is not None:
        x0, x1, y0, y1 = bounds
        xs, ys = X[show], Y[show]
        dx, dy = U * shrink / scale, V * shrink / scale  # the arrows' extents in data units
        room = np.ones_like(dx)
        with np.errstate(divide="ignore", invalid="ignore"):
            for d, lo, hi, c in ((dx, x0, x1, xs), (dy, y0, y1, ys)):
                lim = np.where(d > 0, (hi - c) / d, np.where(d < 0, (lo - c) / d, np.inf))
                room = np.minimum(room, np.clip(np.nan_to_num(lim, nan=1.0, posinf=1.0), 0.0, 1.0))
        # a little inside the edge, so the head (which is drawn a bit wider than the shaft) is not cut either
        shrink = shrink * np.where(room < 1.0, 0.92 * room, 1.0)
    q = ax.quiver(X[show], Y[show], U * shrink, V * shrink, angles="xy", scale_units="xy", scale=scale,
                  color=color, width=0.0032, headwidth=3.8, headlength=4.2, headaxislength=3.8, pivot="tail",
                  edgecolor="0.15", linewidth=0.5, zorder=4)
    return q


def draw_hand(ax, hand, config, *, style: dict | None = None, label: str | None = None):
    """Draw every finger of ``hand`` at the hand configuration ``config`` (n_actuators,)."""
    from cagekit.kinematics.fk import finger_points

    style = dict(DISPLACED_STYLE if style is None else style)
    lines = []
    for k, (f, a) in enumerate(zip(hand.fingers, hand.split(np.asarray(config, dtype=float)))):
        if not np.all(np.isfinite(a)):
            continue
        p = finger_points(f, a)
        lines += ax.plot(p[:, 0], p[:, 1], label=label if k == 0 else None, **style)
    return lines


def draw_object(ax, shape, pose, *, facecolor: str = "white", edgecolor: str = "#d62728", alpha: float = 0.7,
                label: str | None = "object", marker: bool = True):
    """The object outline at ``pose`` (x, y, beta), lightly filled, with its reference point."""
    from matplotlib.patches import Polygon

    pts = shape.outline(180, pose=pose)
    patch = Polygon(pts, closed=True, facecolor=facecolor, edgecolor="none", alpha=alpha, zorder=5)
    ax.add_patch(patch)
    closed = np.vstack([pts, pts[:1]])
    ax.plot(closed[:, 0], closed[:, 1], color=edgecolor, linewidth=2.0, zorder=5, label=label)
    if marker:
        ax.plot([pose[0]], [pose[1]], marker="*", color=edgecolor, markersize=9, markeredgecolor="white",
                markeredgewidth=0.6, zorder=8)
    return patch


def draw_palm(ax, hand, *, xlim=None, depth: float | None = None):
    """The palm: a thick line between the finger bases on y = 0 and the hand body below it (hatched,
    ``depth`` deep: default 5% of the hand's size, :func:`~cagekit.plotting.units.length_scale`)."""
    from matplotlib.patches import Rectangle

    bx = [f.base[0] for f in hand.fingers]
    by = [f.base[1] for f in hand.fingers]
    if hand.palm_width:
        lo, hi = -hand.palm_width / 2, hand.palm_width / 2
    else:
        lo, hi = min(bx), max(bx)
    s = length_scale(hand)
    depth = 0.05 * s if depth is None else depth
    x0, x1 = xlim if xlim is not None else (lo - 0.1 * s, hi + 0.1 * s)
    span = x1 - x0  # the body band runs well past the limits so that wider axes stay covered
    ax.add_patch(Rectangle((x0 - 5 * span, -depth), 11 * span, depth, facecolor="0.85", edgecolor="none",
                           hatch="///", zorder=0.5))
    ax.axhline(0.0, color="0.55", linewidth=1.0, zorder=3)
    ax.plot([lo, hi], [0, 0], color="0.25", linewidth=5, solid_capstyle="butt", zorder=3, label="palm")
    ax.plot(bx, by, "o", color="0.25", markersize=6, zorder=3)


def draw_free(ax, field, input_index: int, beta_index: int = 0, *, hatch: str = "///",
              color: str = "0.92"):
    """Hatch the valid poses of one orientation where the hand does not hold the object
    (not :func:`held_mask`: from there it can slide out without climbing an energy barrier)."""
    g = field.grid
    free = (field.valid & ~held_mask(field, input_index))[:, :, beta_index]
    if not free.any():
        return None
    import matplotlib as mpl

    Z = np.ma.masked_where(~free, np.ones(free.shape))
    with mpl.rc_context({"hatch.color": color, "hatch.linewidth": 0.6}):
        cs = ax.contourf(g.x, g.y, Z.T, levels=[0.5, 1.5], colors="none", hatches=[hatch], zorder=1.5)
    return cs


def legend_entries(ax, *, free: bool = True, invalid: bool = True):
    """Legend handles and labels of a :func:`~cagekit.plotting.field.plot_field` panel, with proxies for
    the hatched not-held poses and the grey invalid background (which have no artist of their own)."""
    from matplotlib.patches import Patch

    handles, labels = ax.get_legend_handles_labels()
    if free:
        handles.append(Patch(facecolor="0.45", edgecolor="0.92", hatch="///", linewidth=0))
        labels.append("not held")
    if invalid:
        handles.append(Patch(facecolor=INVALID_COLOR, edgecolor="0.7", linewidth=0.5))
        labels.append("invalid pose")
    return handles, labels

