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

import numpy as np

# The layers, the selection of the displayed pose and the units live in their own modules; their
# names stay importable from here, where the figures' users have always found them.
from cagekit.plotting.layers import (COMMANDED_STYLE, DISPLACED_STYLE, INVALID_COLOR, draw_energy,  # noqa: F401
                                     draw_free, draw_gradient, draw_hand, draw_object, draw_palm, legend_entries,
                                     zero_slice)
from cagekit.energy.basins import (TIE_TOL, Settled, escape_level, held_mask, input_index_for,  # noqa: F401
                                        input_label, settle, settle_pose)
from cagekit.plotting.units import energy_label, length_scale, length_unit  # noqa: F401

__all__ = ["Settled", "settle", "escape_level", "held_mask", "settle_pose", "input_index_for", "input_label",
           "draw_energy", "draw_gradient", "draw_free", "draw_hand", "draw_object", "draw_palm", "plot_field",
           "legend_entries", "share_limits", "field_figure", "save_field_figure", "length_scale", "length_unit",
           "energy_label"]

#: Size (inches) of :func:`field_figure` (``cagekit plot field``).
FIGSIZE = (7.6, 5.6)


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
