"""Figures of the physics validation (:mod:`cagekit.sim.experiment`).

All functions take the results as written by ``cagekit validate --out`` (the dict of
:meth:`cagekit.sim.experiment.Experiment.to_dict`) and return a :class:`matplotlib.figure.Figure`
built without pyplot, so they work headless:

* :func:`trajectory_figure`: simulated object paths, one colour per friction coefficient, over the
  energy map of the trial's input, with the model's descent path, its local and global minimum,
  the commanded fingers and the object at the start and where it rests;
* :func:`agreement_figure`: settle error, first-motion direction cosine and ejections against
  friction, per trial and as medians, for one or more result sets (objects);
* :func:`frame_figure`: MuJoCo renderings of one trial (needs the ``sim`` extra and an OpenGL
  backend: ``MUJOCO_GL=egl`` headless).

The energy maps are those of the *contact shape* (the object inflated by the link radius), the
object the energy model sees in the comparison.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["trajectory_figure", "agreement_figure", "frame_figure", "render_trial", "load_results"]

TARGET_ERROR = 0.05
TARGET_COSINE = 0.8


def load_results(path) -> dict:
    """Read a ``cagekit validate --out`` file (UserError when it is not one)."""
    import json
    from pathlib import Path

    from cagekit.errors import UserError

    try:
        res = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise UserError(f"cannot read the results: {exc}", source=str(path)) from None
    if not isinstance(res, dict) or "trials" not in res or "summary" not in res:
        raise UserError("not a results file of 'cagekit validate --out'", source=str(path))
    return res


def _setup(res):
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import hand_from_dict
    from cagekit.sim.contact import contact_shape
    from cagekit.sim.scales import finger_length

    hand = hand_from_dict(res["hand"])
    shape = parse_object(res["object"])
    contact = contact_shape(shape, 0.5 * res["thickness"] * finger_length(hand))
    return hand, shape, contact


def _friction_colors(frictions):
    from matplotlib import colormaps

    cmap = colormaps["plasma"]
    n = max(len(frictions) - 1, 1)
    return {float(mu): cmap(0.05 + 0.8 * i / n) for i, mu in enumerate(frictions)}


def commanded_config(hand, setpoint) -> np.ndarray:
    """Joint configuration (n_joints,) the fingers take at ``setpoint`` with nothing in the way: the set
    points themselves, or a tendon-driven finger's unobstructed rest (its free swing)."""
    out = []
    for f, p in zip(hand.fingers, hand.split_inputs(np.asarray(setpoint, dtype=float))):
        if f.coupling is not None:
            from cagekit.underactuated.tendon import unobstructed

            out.append(np.asarray(unobstructed(f, p), dtype=float).reshape(-1))
        else:
            out.append(p)
    return np.concatenate(out)


def draw_trial(ax, res: dict, trial: dict, *, nx: int = 56, ny: int = 32, colorbar: bool = True):
    """One trajectory panel on ``ax`` (see :func:`trajectory_figure`)."""
    from cagekit.energy.field import PoseGrid, compute_field, finger_setpoint_grid
    from cagekit.plotting.layers import COMMANDED_STYLE, draw_energy, draw_hand, draw_object, draw_palm

    hand, shape, contact = _setup(res)
    sp = np.asarray(trial["setpoint"], dtype=float)
    loc = np.asarray(trial["local_min"], dtype=float)
    start = np.asarray(trial["start"], dtype=float)
    g0 = PoseGrid.default(hand, contact, nx, ny, 1)
    beta = float(loc[2]) if contact.rotational else 0.0
    grid = PoseGrid(g0.x, g0.y, np.array([beta]))
    sps = [np.vstack([p[None, :], finger_setpoint_grid(f, 3)]) for f, p in zip(hand.fingers, hand.split_inputs(sp))]
    field = compute_field(hand, contact, grid, finger_setpoints=sps)
    draw_energy(ax, field, 0, 0, colorbar=colorbar, mark_invalid=False)
    pad = 0.06
    draw_palm(ax, hand, xlim=(float(grid.x[0]) - pad, float(grid.x[-1]) + pad))
    draw_hand(ax, hand, commanded_config(hand, sp), style=COMMANDED_STYLE, label="commanded")
    draw_object(ax, shape, start, facecolor="white", edgecolor="0.35", alpha=0.35, label="start", marker=False)
    colors = _friction_colors(res["frictions"])
    for s in trial["sims"]:
        path = np.array([[np.nan if v is None else v for v in p] for p in s["path"]])
        c = colors[float(s["friction"])]
        ax.plot(path[:, 0], path[:, 1], "-", color=c, linewidth=2.0, zorder=9, label=f"MuJoCo, mu = {s['friction']:g}")
        ax.plot(path[-1, 0], path[-1, 1], "o", color=c, markeredgecolor="white", markersize=7, zorder=10)
    from matplotlib import patheffects

    lp = np.array(trial["local_path"], dtype=float)
    ax.plot(lp[:, 0], lp[:, 1], "--", color="white", linewidth=1.6, zorder=11, label="model: descent",
            path_effects=[patheffects.withStroke(linewidth=3.0, foreground="0.15")])
    ax.plot(loc[0], loc[1], marker="*", color="white", markeredgecolor="k", markersize=15, zorder=12,
            linestyle="none", label="model: local minimum")
    if trial.get("global_min") is not None:
        gm = trial["global_min"]
        ax.plot(gm[0], gm[1], marker="D", color="none", markeredgecolor="white", markersize=9, markeredgewidth=1.6,
                zorder=12, linestyle="none", label="model: global minimum",
                path_effects=[patheffects.withStroke(linewidth=3.2, foreground="0.15")])
    first = trial["sims"][0]
    draw_object(ax, shape, first["final"], facecolor="white", edgecolor=colors[float(first["friction"])],
                alpha=0.25, label=None, marker=False)
    ax.plot(start[0], start[1], "o", color="0.2", markersize=5, zorder=12)
    ax.set_xlim(float(grid.x[0]) - pad, float(grid.x[-1]) + pad)
    ax.set_ylim(-0.05, float(grid.y[-1]) + pad)
    ax.set_aspect("equal")
    errs = ", ".join(f"{s['settle_error']:.3f}" if s["settle_error"] is not None else "-" for s in trial["sims"])
    title = (f"trial {trial['index']}: set point ({', '.join(f'{v:.2f}' for v in sp)})\n"
             f"{'distinct' if trial['distinct'] else 'no distinct'} minimum; settle errors {errs}")
    if contact.rotational:
        title += f"\nmap at beta = {math.degrees(beta):.0f} deg (the local minimum's)"
    ax.set_title(title, fontsize=8.5)
    ax.tick_params(labelsize=7)
    return field


def trajectory_figure(res: dict, trials=None, *, max_panels: int = 4, dpi: int = 120):
    """Simulated object paths over the energy maps of up to ``max_panels`` trials (default: the
    trials with a distinct minimum first, then the others, in order)."""
    from matplotlib.figure import Figure

    ts = res["trials"]
    if trials is None:
        order = [t for t in ts if t["distinct"]] + [t for t in ts if not t["distinct"]]
        chosen = order[:max_panels]
    else:
        by = {t["index"]: t for t in ts}
        chosen = [by[i] for i in trials]
    n = len(chosen)
    cols = min(n, 2)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(6.4 * cols, 5.0 * rows + 0.9), dpi=dpi)
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax, t in zip(axes.flat, chosen):
        draw_trial(ax, res, t)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    keep = {lab: h for h, lab in zip(handles, labels) if lab}
    fig.legend(list(keep.values()), list(keep.keys()), loc="lower center", ncol=4, fontsize=8, frameon=False)
    hand, shape, _ = _setup(res)
    fig.suptitle(f"{hand.name} + {shape.spec}: MuJoCo trajectories over the energy map (thickness "
                 f"{res['thickness']:g}, protocol {res.get('protocol', 'held')})", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    return fig


def _per_friction(res, key):
    out = []
    for k, mu in enumerate(res["frictions"]):
        vals = [t["sims"][k][key] for t in res["trials"] if t["distinct"]]
        out.append([v for v in vals if v is not None])
    return out


def agreement_figure(results: list[dict], labels=None, *, dpi: int = 120):
    """Settle error, direction cosine and ejections against friction for one or more result sets.

    Per result set (one colour and marker): faint points are the trials with a distinct minimum,
    solid lines their median, dashed lines the 90th percentile (settle error); in the third panel
    solid lines are the fraction of all trials ejected, dotted lines the fraction of distinct
    trials whose object never moved.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(13.5, 4.8), dpi=dpi)
    ax1, ax2, ax3 = fig.subplots(1, 3)
    markers = "osD^v"
    rng = np.random.default_rng(0)
    handles = []
    lowest_cos = 0.5
    for i, res in enumerate(results):
        hand, shape, _ = _setup(res)
        summ = res["summary"]
        lab = labels[i] if labels else f"{hand.name} + {shape.spec}"
        lab += (f" ({summ[0]['distinct']} of {summ[0]['trials']} trials distinct, "
                f"protocol {res.get('protocol', 'held')})")
        mus = np.array(res["frictions"], dtype=float)
        span = max(float(np.ptp(mus)), 1e-3)
        off = (i - (len(results) - 1) / 2) * 0.012 * span
        color, mk = f"C{i}", markers[i % 5]
        for mu, e, c in zip(mus, _per_friction(res, "settle_error"), _per_friction(res, "cosine")):
            ax1.plot(mu + off + rng.uniform(-0.006, 0.006, len(e)) * span, np.maximum(e, 1e-4), mk, color=color,
                     alpha=0.25, markersize=4)
            ax2.plot(mu + off + rng.uniform(-0.006, 0.006, len(c)) * span, c, mk, color=color, alpha=0.25,
                     markersize=4)
            if len(c):
                lowest_cos = min(lowest_cos, float(np.min(c)))
        val = lambda v, lo=-np.inf: np.nan if v is None else max(v, lo)  # noqa: E731
        ax1.plot(mus + off, [val(s["settle_error_median"], 1e-4) for s in summ], "-" + mk, color=color, linewidth=2)
        ax1.plot(mus + off, [val(s["settle_error_p90"], 1e-4) for s in summ], "--", color=color, linewidth=1.2)
        ax2.plot(mus + off, [val(s["direction_cosine_median"]) for s in summ], "-" + mk, color=color, linewidth=2)
        n = summ[0]["trials"]
        ax3.plot(mus + off, [s["ejected"] / n for s in summ], "-" + mk, color=color, linewidth=2)
        ax3.plot(mus + off, [s["stuck"] / max(s["distinct"], 1) for s in summ], ":" + mk, color=color, linewidth=1.5)
        handles.append(Line2D([], [], color=color, marker=mk, linewidth=2, label=lab))
    for ax in (ax1, ax2, ax3):
        ax.axvspan(-0.02, 0.1, color="0.94", zorder=0)
        ax.set_xlabel("friction coefficient mu")
        ax.grid(alpha=0.3)
    ax1.set_yscale("log")
    ax1.axhline(TARGET_ERROR, color="k", linewidth=0.8, linestyle=":")
    ax1.set_ylabel("|rest pose - local minimum| (finger lengths)")
    ax1.set_title("settle error (distinct minima)\nsolid: median, dashed: 90th percentile", fontsize=9.5)
    ax2.axhline(TARGET_COSINE, color="k", linewidth=0.8, linestyle=":")
    ax2.set_ylim(min(0.0, lowest_cos) - 0.05, 1.03)
    ax2.set_ylabel("cos(first motion, -grad U at the start)")
    ax2.set_title("first-motion direction (distinct minima)\nsolid: median", fontsize=9.5)
    ax3.set_ylim(-0.03, 1.03)
    ax3.set_ylabel("fraction of trials")
    ax3.set_title("solid: ejected (all trials)\ndotted: never moved (distinct trials)", fontsize=9.5)
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 2), fontsize=8, frameon=False)
    fig.suptitle("Energy model against MuJoCo across friction (grey band: mu <= 0.1; dotted lines: the targets "
                 "0.05 and 0.8)", fontsize=10)
    fig.tight_layout(rect=(0, 0.04 + 0.035 * math.ceil(len(handles) / 2), 1, 0.95))
    return fig


def render_trial(res: dict, trial: dict, friction: float, times=(0.0, None), width: int = 640, height: int = 480):
    """Re-simulate one trial at ``friction`` (the results' protocol) and render the scene from the top
    camera at the given seconds after release (None: the end).  Returns a list of (t, image)."""
    from cagekit.sim import require_mujoco
    from cagekit.sim.engine import HandSim
    from cagekit.sim.params import SimParams

    mujoco = require_mujoco()
    hand, shape, _ = _setup(res)
    params = SimParams(**{k: tuple(v) if isinstance(v, list) else v for k, v in res["params"].items()}) \
        if "params" in res else SimParams(thickness=res["thickness"])
    sim = HandSim(hand, shape, params.with_friction(float(friction)))
    sp = np.asarray(trial["setpoint"], dtype=float)
    sim.place(np.asarray(trial["start"], dtype=float))
    protocol = res.get("protocol", "held")
    if protocol == "held":
        sim.close(sp)
    try:
        renderer = mujoco.Renderer(sim.model, height, width)
    except Exception as exc:  # noqa: BLE001 - the GL backend's errors have no common type
        from cagekit.errors import UserError

        raise UserError(f"MuJoCo cannot render here ({exc}); headless, set MUJOCO_GL=egl (or osmesa)",
                        source="MUJOCO_GL") from None
    frames = []
    t_done = 0.0
    ramp = sp if protocol == "free" else None
    for t in sorted(times, key=lambda v: math.inf if v is None else v):
        if t is None or t > t_done:
            dur = 8.0 if t is None else t - t_done
            r = sim.release(max_time=dur, ramp_to=ramp)
            ramp = None
            t_done += float(r.times[-1])
        renderer.update_scene(sim.data, camera="top")
        frames.append((t_done, renderer.render().copy()))
    renderer.close()
    return frames


def frame_figure(res: dict, trial: dict, friction: float, times=(0.0, 0.5, None), dpi: int = 120):
    """MuJoCo renderings of one trial at ``times`` after release (None: at rest), side by side."""
    from matplotlib.figure import Figure

    frames = render_trial(res, trial, friction, times)
    fig = Figure(figsize=(4.2 * len(frames), 3.6), dpi=dpi)
    axes = fig.subplots(1, len(frames), squeeze=False)[0]
    for ax, (t, img) in zip(axes, frames):
        ax.imshow(img)
        ax.set_axis_off()
        ax.set_title(f"t = {t:.2f} s after release", fontsize=9)
    hand, shape, _ = _setup(res)
    fig.suptitle(f"MuJoCo: {hand.name} + {shape.spec}, trial {trial['index']}, friction {friction:g} "
                 "(top view; palm at the bottom)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig
