"""``cagekit demo``: the main job on the built-in default hand.

Energy maps of ``builtin:t42f`` (a fully actuated two-finger, two-link hand in T42 proportions)
for a circle of radius 0.15, at four representative actuation inputs, as PNG figures and a JSON
summary in an output folder (default ``./cagekit-out``):

* ``energy_<k>_<name>.png``: one field figure per input (see :mod:`cagekit.plotting.field`);
* ``overview.png``: the four maps side by side on one colour scale;
* ``field.npz``: the whole field (10 x 10 set points per finger, 10,000 hand inputs) for
  ``cagekit plot field``;
* ``summary.json``: per input its set point, where the object settles (the minimum-energy pose
  among those where the hand holds it) and that energy, and the counts of valid, held and
  contact poses.

The representative inputs are points of the set-point library (so the saved field holds them
exactly): an open-ish hand, a symmetric loose cage, a symmetric squeeze against the palm and an
asymmetric closing that shifts the object sideways.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from cagekit.cli._args import add_command, add_quiet

HAND = "builtin:t42f"
OBJECT = "circle:radius=0.15"
GRID = (49, 24)
PER_JOINT = 10

#: (file name, description, set point as library indices per joint: finger 1 (j1, j2), finger 2 (j1, j2)).
#: Library values: joint 1 = k * pi / 9 (k = 0..9), joint 2 = k * pi / 18.
INPUTS = [
    ("open", "open-ish hand: fingers spread, the object is held nowhere", (2, 2, 2, 2)),
    ("symmetric_cage", "symmetric closing: a loose cage, the object rests untouched in its middle", (4, 6, 4, 6)),
    ("symmetric_squeeze", "symmetric closing past the object: the fingers press it onto the palm", (7, 4, 7, 4)),
    ("asymmetric", "asymmetric closing: the right finger sweeps further, the cage and the object shift left",
     (6, 3, 4, 6)),
]


def register(subparsers) -> None:
    p = add_command(
        subparsers, "demo",
        help=f"the main job: energy maps of {HAND} for a circle at four actuation inputs (figures + JSON)",
        description=f"Compute the energy field of the built-in hand {HAND} (fully actuated, two fingers of two "
                    f"links, T42 proportions) for the object {OBJECT} over a {GRID[0]} x {GRID[1]} grid of "
                    f"positions and a library of {PER_JOINT} x {PER_JOINT} set points per finger, then draw the "
                    "energy maps of four representative inputs (open-ish, symmetric loose cage, symmetric "
                    "squeeze, asymmetric). Writes one PNG per input (energy_K_NAME.png), overview.png (the four "
                    "maps on one scale), metric.png (the manipulation metrics of the same field: radius maps and "
                    "the force hulls at the best pose), field.npz and summary.json (per input: set point, where "
                    "the object settles and its energy, valid / held / contact pose counts; the metric scores) "
                    "into the output folder and prints where they are.")
    p.add_argument("--out", default="cagekit-out", metavar="DIR",
                   help="output folder, created if needed (default ./cagekit-out)")
    p.add_argument("--json", action="store_true", help="print summary.json on stdout instead of the file list")
    add_quiet(p, "no progress bars")
    p.set_defaults(func=run)


def _setpoint(hand, idx) -> list[float]:
    from cagekit.energy.field import setpoint_grid

    lib = setpoint_grid(hand, PER_JOINT)
    out, k = [], 0
    for f, sp in zip(hand.fingers, lib):
        axes = [sorted(set(sp[:, j])) for j in range(f.n_joints)]
        out += [float(axes[j][idx[k + j]]) for j in range(f.n_joints)]
        k += f.n_joints
    return out


def _rounded(v, nd: int = 6):
    if v is None:
        return None
    if isinstance(v, (list, tuple)):
        return [_rounded(x, nd) for x in v]
    return round(float(v), nd) if math.isfinite(v) else None


def run(args) -> int:
    import numpy as np

    from cagekit import __version__
    from cagekit.energy.fieldrows import compute_field_progress
    from cagekit.energy.field import PoseGrid, setpoint_grid
    from cagekit.errors import UserError
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand
    from cagekit.plotting.field import (held_mask, input_index_for, legend_entries, plot_field, settle,
                                        share_limits)
    from cagekit.progress import progress_bar

    t0 = time.perf_counter()
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot create the output folder: {exc.strerror or exc}", source=str(out)) from None
    hand = load_hand(HAND)
    shape = parse_object(OBJECT)
    grid = PoseGrid.default(hand, shape, *GRID)
    field = compute_field_progress(hand, shape, grid, finger_setpoints=setpoint_grid(hand, PER_JOINT),
                                   progress=not args.quiet, description="energy field",
                                   meta={"per_joint": PER_JOINT, "made_by": "cagekit demo"})
    t_field = time.perf_counter() - t0
    field.save(out / "field.npz")

    from matplotlib.figure import Figure

    entries = []
    chosen = []
    for name, desc, idx in INPUTS:
        sp = _setpoint(hand, idx)
        i, dist = input_index_for(field, sp)
        assert dist < 1e-9, (name, sp, dist)
        chosen.append((name, desc, i))
    # One colour scale for the overview: the largest valid energy over the chosen inputs.
    E = field.energy([i for _, _, i in chosen])
    vmax = float(np.nanmax(np.where(field.valid[None], E, np.nan)))

    with progress_bar(disable=args.quiet) as bar:
        task = bar.add_task("figures", total=len(chosen) + 1)
        for k, (name, desc, i) in enumerate(chosen, start=1):
            st = settle(field, i)
            fig = Figure(figsize=(7.6, 5.8), dpi=120)
            ax = fig.add_subplot()
            plot_field(ax, field, i, label=f"{hand.name}, {shape.spec}")
            ax.text(0.5, 1.16, f"demo {k}/{len(chosen)}: {desc}", transform=ax.transAxes, ha="center",
                    va="bottom", fontsize=10, fontweight="bold")
            fname = f"energy_{k}_{name}.png"
            fig.savefig(out / fname, bbox_inches="tight", pad_inches=0.12)
            e_i = field.energy(i)[0]
            entries.append({
                "name": name,
                "description": desc,
                "input": int(i),
                "setpoint": _rounded(field.inputs[i].tolist()),
                "min_energy_pose": _rounded(list(st.pose)) if st.pose is not None else None,
                "min_energy": _rounded(st.energy),
                "held": bool(st.held),
                "valid_poses": int(field.valid.sum()),
                "held_poses": int(held_mask(field, i).sum()),
                "contact_poses": int((field.valid & (np.nan_to_num(e_i) > 1e-9 * hand.u_max)).sum()),
                "figure": fname,
            })
            bar.advance(task)
        fig = Figure(figsize=(13.5, 9.2), dpi=110, layout="constrained")
        axes = fig.subplots(2, 2)
        for k, (ax, (name, desc, i)) in enumerate(zip(axes.ravel(), chosen), start=1):
            plot_field(ax, field, i, vmax=vmax, colorbar=False, legend=False, label=f"{k}. {name.replace('_', ' ')}")
        share_limits(axes)
        import matplotlib as mpl

        sm = mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(0.0, vmax), cmap="viridis")
        cb = fig.colorbar(sm, ax=axes, shrink=0.6, pad=0.01)
        cb.set_label("energy U* (torque x rad, normalised)")
        handles, labels = legend_entries(axes[0, 0])
        fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=9, frameon=False)
        fig.suptitle(f"{hand.name} energy maps, {shape.spec}: solid = displaced fingers where the object settles, "
                     "dashed = commanded", fontsize=11)
        fig.savefig(out / "overview.png")
        bar.advance(task)

    # The manipulation metrics of the same field (docs: The model, The metrics) and their figure.
    from cagekit.metrics.scores import field_scores
    from cagekit.plotting.metric import save_metric_figure

    # Two steps under one bar, so that the scores (otherwise silent seconds) and the figure show progress.
    with progress_bar(disable=args.quiet) as bar:
        task = bar.add_task("metric (H_O, radii)", total=2)
        score = field_scores(field)
        bar.advance(task)
        save_metric_figure(field, score, out / "metric.png")
        bar.advance(task)
    # The scores depend on the pose grid (this one is finer than metric's default 24 x 12): report it.
    metric = dict(score.to_dict(), U_max=float(hand.u_max), figure="metric.png",
                  grid={"nx": len(grid.x), "ny": len(grid.y), "nbeta": len(grid.beta), "per_joint": PER_JOINT})

    elapsed = time.perf_counter() - t0
    summary = {
        "hand": HAND,
        "object": shape.spec,
        "engine": field.engine,
        "version": __version__,
        "grid": {"nx": len(grid.x), "ny": len(grid.y), "nbeta": len(grid.beta),
                 "x": _rounded([grid.x[0], grid.x[-1]]), "y": _rounded([grid.y[0], grid.y[-1]])},
        "poses": int(grid.size),
        "valid_poses": int(field.valid.sum()),
        "library": {"per_joint": PER_JOINT, "inputs": int(field.n_inputs)},
        "field": "field.npz",
        "overview": "overview.png",
        "inputs": entries,
        "metric": metric,
        "field_time_s": round(t_field, 3),
        "elapsed_s": round(elapsed, 3),
        "notes": "Set points are rad, finger by finger (right finger first), joint by joint. min_energy_pose "
                 "(x, y, beta) is where the object settles: the minimum-energy valid pose among those where the "
                 "hand holds it (it cannot leave without climbing an energy barrier); held is false when the "
                 "hand holds it nowhere, and the pose is then the middle of the zero-energy region. Energies "
                 "are torque x rad in normalised units (U_max of the hand = "
                 f"{hand.u_max:.6g}).",
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    files = [e["figure"] for e in entries] + ["overview.png", "metric.png", "field.npz", "summary.json"]
    print(f"cagekit demo: {HAND} with {shape.spec}, {field.n_inputs} inputs x {grid.size} poses "
          f"({summary['valid_poses']} valid) in {elapsed:.1f} s")
    print(f"  metric: H_O = {metric['H_O']:.4g}, mean caging radius {metric['mean_cage_radius']:.4g} over "
          f"{metric['Q']} poses of the {len(grid.x)} x {len(grid.y)} grid (scores depend on the grid)")
    for e in entries:
        where = ("settles at (" + ", ".join(f"{v:.2f}" for v in e["min_energy_pose"][:2]) + ")"
                 if e["min_energy_pose"] else "no valid pose")
        print(f"  {e['name']:<18} set point {', '.join(f'{v:.2f}' for v in e['setpoint'])}: "
              f"{where if e['held'] else 'not held'}, U* = {e['min_energy']:.3f}")
    print(f"wrote {len(files)} files to {out.resolve()}:")
    for f in files:
        print(f"  {out / f}")
    return 0
