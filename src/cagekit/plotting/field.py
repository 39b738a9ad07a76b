"""Figures of energy fields: contours, gradient arrows, fingers, object and palm.

Every ``draw_*`` function takes a matplotlib ``Axes`` and draws one layer, so figures can be
composed freely; :func:`plot_field` draws them all on one Axes and :func:`field_figure` makes a
ready figure.  Figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot, no
global backend switch, no ``show``), so this works headless and inside notebooks alike.

Lengths are in the hand frame (normalised units: total finger length 1, unless the hand file declares
its ``units``, e.g. metres and N m: :func:`length_unit`, :func:`energy_label`); energies in torque x joint
displacement.  Sizes drawn in data units (margins, the palm's hatched body) scale with the hand
(:func:`length_scale`), so a hand in metres looks like one in normalised units.

The *displayed pose* defaults to where the object settles for the chosen input (:func:`settle`):
the minimum-energy valid pose among those where the hand holds the object (:func:`held_mask`:
the object cannot leave without climbing an energy barrier).  The other valid poses are drawn
hatched: the zero energy found outside the hand, where no finger touches the object, is not a grasp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Settled", "settle", "escape_level", "held_mask", "settle_pose", "input_index_for", "input_label",
           "draw_energy", "draw_gradient", "draw_free", "draw_hand", "draw_object", "draw_palm", "plot_field",
           "legend_entries", "share_limits", "field_figure", "save_field_figure", "length_scale", "length_unit",
           "energy_label"]

INVALID_COLOR = "0.88"

#: Size (inches) of :func:`field_figure` (``cagekit plot field``).
FIGSIZE = (7.6, 5.6)

#: Energies within this fraction of U_max of the minimum count as tied minima.
TIE_TOL = 1e-6

COMMANDED_STYLE = {"color": "0.15", "linestyle": (0, (4, 2.5)), "linewidth": 1.6, "marker": "o",
                   "markersize": 3.5, "markerfacecolor": "white", "zorder": 8}
DISPLACED_STYLE = {"color": "#d62728", "linestyle": "-", "linewidth": 3.2, "marker": "o", "markersize": 5,
                   "markerfacecolor": "white", "markeredgewidth": 1.3, "solid_capstyle": "round", "zorder": 7}


# --- units -------------------------------------------------------------------------------------
def length_scale(hand) -> float:
    """The hand's size: its longest finger's summed link lengths (1 for the normalised built-in hands)."""
    return float(max(sum(j.length for j in f.joints) for f in hand.fingers))


def length_unit(hand) -> str:
    """What the hand's lengths are measured in, for axis labels: the hand file's ``units`` length (e.g.
    "m"), else "normalised length" -- or "hand-file length units" when the hand's size
    (:func:`length_scale`) is far from 1, so that a file in millimetres without ``units`` is not
    called normalised."""
    units = getattr(hand, "units", None)
    if units:
        return units[0]
    return "normalised length" if 0.3 <= length_scale(hand) <= 3.0 else "hand-file length units"


def energy_label(hand, name: str = "energy U*") -> str:
    """The colour-bar label of energies: torque x rad in the hand file's units, or normalised."""
    units = getattr(hand, "units", None)
    if units:
        return f"{name} ({units[1]} x rad)"
    return f"{name} (torque x rad, normalised)" if length_unit(hand) == "normalised length" else \
        f"{name} (torque x rad, hand-file units)"


# --- selection ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Settled:
    """Where the object settles for one hand input (see :func:`settle`)."""

    index: tuple[int, int, int] | None
    pose: tuple[float, float, float] | None
    energy: float | None
    held: bool


def escape_level(field, input_index: int) -> np.ndarray:
    """(nx, ny, nb) float: the lowest energy barrier between each valid pose and the outside.

    The object moves toward low energy.  It leaves the hand from an *exit*: a valid pose on the
    outer edge of the grid (its x ends or its far y end; the palm side is a wall) or next to a pose
    out of the fingers' reach (defined but not valid: no finger can touch the object there).  The
    escape level L(q) is the minimum, over grid paths from q to an exit through valid poses
    (neighbours in x, y and, periodically, beta), of the largest energy along the path.  Poses
    that overlap the palm or the open fingers are walls.  NaN at invalid poses; inf where no path
    exits.
    """
    E = field.energy(input_index)[0]
    valid = field.valid
    U = np.where(valid, np.nan_to_num(E, nan=np.inf), np.inf)
    outside = field.defined & ~valid
    near_out = np.zeros_like(valid)
    near_out[1:] |= outside[:-1]
    near_out[:-1] |= outside[1:]
    near_out[:, 1:] |= outside[:, :-1]
    near_out[:, :-1] |= outside[:, 1:]
    exit_ = valid & near_out
    exit_[0] |= valid[0]
    exit_[-1] |= valid[-1]
    exit_[:, -1] |= valid[:, -1]
    periodic = field.grid.beta.size > 1 and math.isfinite(field.shape.period)
    L = np.where(exit_, U, np.inf)
    for _ in range(4 * U.size):
        m = L.copy()
        m[1:] = np.minimum(m[1:], L[:-1])
        m[:-1] = np.minimum(m[:-1], L[1:])
        m[:, 1:] = np.minimum(m[:, 1:], L[:, :-1])
        m[:, :-1] = np.minimum(m[:, :-1], L[:, 1:])
        if U.shape[2] > 1:
            if periodic:
                m = np.minimum(m, np.minimum(np.roll(L, 1, axis=2), np.roll(L, -1, axis=2)))
            else:
                m[:, :, 1:] = np.minimum(m[:, :, 1:], L[:, :, :-1])
                m[:, :, :-1] = np.minimum(m[:, :, :-1], L[:, :, 1:])
        new = np.where(valid, np.maximum(U, m), np.inf)
        if np.array_equal(new, L):
            break
        L = new
    return np.where(valid, L, np.nan)


def held_mask(field, input_index: int, tol: float | None = None) -> np.ndarray:
    """(nx, ny, nb) bool: valid poses where the hand holds the object for this input.

    Held means caged by energy: the object cannot reach the outside without climbing an energy
    barrier, U*(q) < escape level (:func:`escape_level`) - ``tol`` (default ``TIE_TOL * U_max``).
    A region of U* = 0 enclosed by the fingers is held (a loose cage); a slope that leads down to
    the outside is not.
    """
    tol = TIE_TOL * max(field.hand.u_max, 1e-12) if tol is None else tol
    E = field.energy(input_index)[0]
    L = escape_level(field, input_index)
    with np.errstate(invalid="ignore"):
        return field.valid & (np.nan_to_num(E, nan=np.inf) < L - tol)


def settle(field, input_index: int, beta_index: int | None = None) -> Settled:
    """Where the object settles for hand input ``input_index``: the held pose of minimum energy.

    The object moves toward low energy, so the minimum of the field is where it settles -- but the
    global minimum is usually U* = 0 outside the hand, where no finger touches the object.  The
    minimum is therefore taken over the poses where the hand holds the object (:func:`held_mask`;
    ``held`` True): the bottom of the deepest cage.  When the hand holds the object nowhere (an
    open hand), it is taken over all valid poses (``held`` False).  With ``beta_index`` the search
    is restricted to that orientation.  Ties (within ``TIE_TOL * U_max``) go to the largest
    connected tied region and, in it, to the pose nearest the region's centroid in (x, y, rho beta).
    ``index`` is None when the field has no valid pose.
    """
    from scipy import ndimage

    E = field.energy(input_index)[0]
    valid = field.valid.copy()
    if beta_index is not None:
        keep = np.zeros_like(valid)
        keep[:, :, beta_index] = True
        valid &= keep
    if not valid.any():
        return Settled(None, None, None, False)
    held = valid & held_mask(field, input_index)
    is_held = bool(held.any())
    cand = held if is_held else valid
    e = np.where(cand, np.nan_to_num(E, nan=np.inf), np.inf)
    emin = float(e.min())
    tied_mask = e <= emin + TIE_TOL * max(field.hand.u_max, 1e-12)
    labels, n = ndimage.label(tied_mask, structure=ndimage.generate_binary_structure(3, 1))
    if n > 1:
        sizes = ndimage.sum_labels(tied_mask, labels, index=np.arange(1, n + 1))
        tied_mask = labels == 1 + int(np.argmax(sizes))
    tied = np.argwhere(tied_mask)
    g = field.grid
    coords = np.stack([g.x[tied[:, 0]], g.y[tied[:, 1]], field.shape.radius * g.beta[tied[:, 2]]], axis=1)
    d = np.linalg.norm(coords - coords.mean(axis=0), axis=1)
    ix, iy, ib = (int(v) for v in tied[int(np.argmin(d))])
    pose = (float(g.x[ix]), float(g.y[iy]), float(g.beta[ib]))
    return Settled((ix, iy, ib), pose, float(E[ix, iy, ib]), is_held)


def settle_pose(field, input_index: int, beta_index: int | None = None) -> tuple[int, int, int] | None:
    """Grid index (ix, iy, ib) of :func:`settle` (None when the field has no valid pose)."""
    return settle(field, input_index, beta_index).index


def input_index_for(field, setpoint) -> tuple[int, float]:
    """The hand input of ``field`` nearest to ``setpoint`` (max-norm) and that distance."""
    sp = np.asarray(setpoint, dtype=float).reshape(-1)
    d = np.max(np.abs(field.inputs - sp), axis=1)
    i = int(np.argmin(d))
    return i, float(d[i])


def input_label(field, input_index: int, digits: int = 2) -> str:
    """``(t11, t12 | t21, t22)``: the set points of one hand input, finger by finger."""
    parts = field.hand.split(field.inputs[input_index])
    return "(" + " | ".join(", ".join(f"{v:.{digits}f}" for v in p) for p in parts) + ")"


# --- layers ------------------------------------------------------------------------------------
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
    ``depth`` deep: default 5% of the hand's size, :func:`length_scale`)."""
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


# --- composition -------------------------------------------------------------------------------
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


def plot_field(ax, field, input_index: int = 0, beta_index: int | None = None, pose_index=None, *,
               vmax: float | None = None, colorbar: bool = True, title: str | bool = True, arrows: bool = True,
               legend: bool = True, free: bool = True, label: str | None = None) -> dict:
    """Draw a complete energy-field panel on ``ax`` for hand input ``input_index``.

    Layers: filled energy contours over x-y at orientation ``beta_index`` (default: the orientation
    of the settled pose) on the valid poses, the free poses hatched, -grad U* arrows at valid
    poses, the palm, the commanded fingers (dashed, at the set point), and, at the displayed pose
    ``pose_index`` (ix, iy[, ib]; default: :func:`settle`), the displaced fingers (solid) and the
    object outline.

    ``title``: True for the default title (``label`` or "hand, object", the set point, and where
    the object settles), a string for a custom one, False for none.

    Returns a dict with ``pose_index``, ``pose`` (x, y, beta), ``energy`` at that pose,
    ``held`` (for the default pose: whether the hand holds the object) and ``beta_index``.
    """
    g = field.grid
    held = None
    if pose_index is None:
        st = settle(field, input_index, beta_index)
        pose_index, held = st.index, st.held
    elif len(pose_index) == 2:
        pose_index = (int(pose_index[0]), int(pose_index[1]), 0 if beta_index is None else int(beta_index))
    if beta_index is None:
        beta_index = pose_index[2] if pose_index is not None else 0
    if pose_index is not None and beta_index != pose_index[2]:
        pose_index = (pose_index[0], pose_index[1], beta_index)

    hand = field.hand
    scale = length_scale(hand)
    pad = 0.06 * scale
    xlim = (float(g.x[0]) - pad, float(g.x[-1]) + pad)
    draw_energy(ax, field, input_index, beta_index, vmax=vmax, colorbar=colorbar)
    if free:
        draw_free(ax, field, input_index, beta_index)
    # Limits: the grid, the palm and the commanded fingers (before the arrows, which must stay inside them).
    from cagekit.kinematics.fk import hand_points

    setpoint = field.inputs[input_index]
    pts = np.concatenate([p.reshape(-1, 2) for p in hand_points(hand, setpoint)])
    yhi = max(float(g.y[-1]), float(np.nanmax(pts[:, 1]))) + pad
    x0 = min(xlim[0], float(np.nanmin(pts[:, 0])) - pad)
    x1 = max(xlim[1], float(np.nanmax(pts[:, 0])) + pad)
    if arrows:
        draw_gradient(ax, field, input_index, beta_index, bounds=(x0, x1, -0.05 * scale, yhi))
    draw_palm(ax, hand, xlim=xlim)
    draw_hand(ax, hand, setpoint, style=COMMANDED_STYLE, label="commanded (set point)")
    info = {"pose_index": pose_index, "pose": None, "energy": None, "held": held, "beta_index": beta_index}
    if pose_index is not None:
        ix, iy, ib = pose_index
        pose = (float(g.x[ix]), float(g.y[iy]), float(g.beta[ib]))
        info["pose"] = pose
        e = float(field.energy(input_index)[0][ix, iy, ib])
        ok = bool(field.defined[ix, iy, ib]) and math.isfinite(e)  # not overlapping the palm or open fingers
        info["energy"] = e if ok else None
        if field.finger_displaced is not None and ok:
            disp = field.displaced(input_index)[0][ix, iy, ib]
            draw_hand(ax, hand, disp, style=DISPLACED_STYLE, label="displaced (by the object)")
        draw_object(ax, field.shape, pose, label="object")

    ax.set_xlim(x0, x1)
    ax.set_ylim(-0.05 * scale, yhi)
    ax.set_aspect("equal")
    unit = length_unit(hand)
    ax.set_xlabel(f"x, along the palm ({unit})")
    ax.set_ylabel(f"y, out of the palm ({unit})")
    if title:
        if isinstance(title, str):
            ax.set_title(title, fontsize=10)
        else:
            prefix = label if label is not None else f"{hand.name}, {field.shape.spec}"
            unit = " rad" if all(j.type == "R" for f in hand.fingers for j in f.joints) else ""
            t = f"{prefix}: set point {input_label(field, input_index)}{unit}"
            sub = []
            if field.shape.rotational and len(g.beta) > 1:
                sub.append(f"beta = {math.degrees(g.beta[beta_index]):.0f} deg")
            if vmax is None and zero_slice(field, input_index, beta_index):
                sub.append("U* = 0 at every pose (the hand does not touch the object)")
            elif info["pose"] is not None:
                x, y, _ = info["pose"]
                what = {True: "settles at", False: "not held; shown at", None: "object at"}[held]
                e = info["energy"]
                nd = 2 + max(0, -math.floor(math.log10(scale)))  # 2 decimals of the hand's size (0.042 m)
                sub.append(f"{what} ({x:.{nd}f}, {y:.{nd}f}), " + (f"U* = {e:.3f}" if e is not None else
                                                                    "invalid pose"))
            if sub:
                t += "\n" + ", ".join(sub)
            ax.set_title(t, fontsize=10)
    if legend:
        handles, labels = legend_entries(ax, free=free)
        from matplotlib.transforms import offset_copy

        # Below the tick labels and the x label, a fixed distance whatever the panel's height.
        below = offset_copy(ax.transAxes, fig=ax.figure, y=-36, units="points")
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=below, ncol=3,
                  fontsize=8,
                  frameon=False, handlelength=2.6, columnspacing=1.6)
    return info


def legend_entries(ax, *, free: bool = True, invalid: bool = True):
    """Legend handles and labels of a :func:`plot_field` panel, with proxies for the hatched
    not-held poses and the grey invalid background (which have no artist of their own)."""
    from matplotlib.patches import Patch

    handles, labels = ax.get_legend_handles_labels()
    if free:
        handles.append(Patch(facecolor="0.45", edgecolor="0.92", hatch="///", linewidth=0))
        labels.append("not held")
    if invalid:
        handles.append(Patch(facecolor=INVALID_COLOR, edgecolor="0.7", linewidth=0.5))
        labels.append("invalid pose")
    return handles, labels


def share_limits(axes) -> None:
    """Give every Axes of ``axes`` the union of their x and y limits (equal-size panels)."""
    axes = list(np.ravel(axes))
    xs = np.array([a.get_xlim() for a in axes])
    ys = np.array([a.get_ylim() for a in axes])
    for a in axes:
        a.set_xlim(xs[:, 0].min(), xs[:, 1].max())
        a.set_ylim(ys[:, 0].min(), ys[:, 1].max())


def field_figure(field, input_index: int = 0, beta_index: int | None = None, pose_index=None, *,
                 vmax: float | None = None, figsize=FIGSIZE, dpi: int = 120, **kw):
    """A :class:`matplotlib.figure.Figure` with one :func:`plot_field` panel; returns (fig, info)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot()
    info = plot_field(ax, field, input_index, beta_index, pose_index, vmax=vmax, **kw)
    return fig, info


def save_field_figure(field, path, input_index: int = 0, beta_index: int | None = None, pose_index=None,
                      **kw) -> dict:
    """Write :func:`field_figure` to ``path`` (PNG or any format matplotlib knows); returns the info."""
    fig, info = field_figure(field, input_index, beta_index, pose_index, **kw)
    fig.savefig(path, bbox_inches="tight", pad_inches=0.12)
    return info
