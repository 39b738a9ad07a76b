"""``cagekit plot spatial VIEW ...``: figures of spatial hands (docs: The model, Spatial hands).

Views:

* ``hand HAND``: a 3-D view of the hand and an object at a pose, the commanded fingers (dashed) beside
  the displaced ones (solid) for one hand input;
* ``slices HAND``: energy slices through the 6-D field of one input (x-y maps per workspace height at one
  orientation, and the energy along the rotation and translation stencil at the centre);
* ``ranking RANK.json``: the ranking chart from the JSON written by ``cagekit rank spatial --json``
  (hands sorted by actuator count, and by M_avg).
"""

from __future__ import annotations

import json

from cagekit.cli._args import add_command


#: Figure sizes (inches) of the views, for the --dpi bound (the slices of a 3-height workspace).
FIGSIZES = {"hand": (10.4, 5.2), "slices": (14.0, 3.6), "ranking": (12.0, 4.6)}


def register(subparsers) -> None:
    p = add_command(
        subparsers, "spatial",
        help="spatial hands: 3-D hand and cube view, 6-D energy slices, the M_avg ranking chart",
        description="Figures of spatial hands. VIEW is 'hand' (3-D view of a hand and an object: commanded fingers "
                    "dashed, displaced fingers solid), 'slices' (energy slices through the 6-D field of one input) "
                    "or 'ranking' (the chart of a 'cagekit rank spatial --json' result).",
        epilog="examples:\n"
               "  cagekit plot spatial hand allegro --object cube:side=0.3 --pose 0.1,0,0.35,0,0,0.4 --out hand.png\n"
               "  cagekit plot spatial slices model_qf --out slices.png\n"
               "  cagekit rank spatial --json > rank.json && cagekit plot spatial ranking rank.json --out rank.png")
    p.add_argument("view", choices=("hand", "slices", "ranking"))
    p.add_argument("source", metavar="HAND|RANK.json",
                   help="a spatial hand (built-in name such as allegro, spatial:NAME or a file), or for 'ranking' "
                        "the JSON of 'cagekit rank spatial --json'")
    p.add_argument("--object", default="cube:side=0.3", metavar="SPEC",
                   help="cube:side=S, box:x=X,y=Y,z=Z or sphere:radius=R (default cube:side=0.3)")
    p.add_argument("--pose", metavar="X,Y,Z[,RX,RY,RZ]",
                   help="hand view: object pose, position and rotation vector (default: over the palm centre, "
                        "0.2 above the resting height)")
    p.add_argument("--input", metavar="U1,U2,...",
                   help="hand input, actuator by actuator (default: each actuator at 70%% of its range)")
    p.add_argument("--orientation", type=int, default=0, metavar="K", help="slices: orientation index (default 0)")
    p.add_argument("--out", required=True, metavar="FIG.png", help="where to write the figure (PNG, or another "
                   "format matplotlib knows by its extension)")
    p.add_argument("--dpi", type=int, default=110, help="resolution in dots per inch (default 110)")
    p.set_defaults(func=run)


def _inputs(hand, text):
    import numpy as np

    from cagekit.cli._args import parse_floats
    from cagekit.errors import UserError

    lo, hi = hand.lo, hand.hi
    if text is None:
        return lo + 0.7 * (hi - lo)
    v = np.array(parse_floats(text, "--input"))
    if len(v) != hand.n_actuators:
        raise UserError(f"expected {hand.n_actuators} inputs (finger by finger, actuator by actuator), got {len(v)}",
                        source="--input")
    bad = np.flatnonzero((v < lo - 1e-12) | (v > hi + 1e-12))
    if len(bad):
        j = int(bad[0])
        raise UserError(f"input {j + 1} = {v[j]:.6g} is outside [{lo[j]:.6g}, {hi[j]:.6g}]", source="--input")
    return v


def _hand(ref):
    from cagekit.cli.cmd_rank import _hand_refs
    from cagekit.spatial.handfile import load_spatial_hand

    return load_spatial_hand(_hand_refs([ref])[0])


def _commanded(finger, u):
    """Joint configuration drawn for a finger's input: the set points, or the tendon's unobstructed rest."""
    import numpy as np

    if finger.coupling is None:
        return np.asarray(u, dtype=float)
    from cagekit.spatial.tendon import tendon_rest

    return np.concatenate([u[:-1], tendon_rest(finger, u[-1:])[0]])


def ranking_from_json(path):
    """(figure, rows, preset) of a ``cagekit rank spatial --json`` file (errors name the file); the preset
    (:func:`ranking_preset`) is in the chart's title."""
    from pathlib import Path

    from cagekit.errors import UserError
    from cagekit.plotting.spatial import ranking_figure

    try:
        data = json.loads(Path(path).read_text())
        rows = data["hands"]
        if not isinstance(rows, list) or not all("name" in r and "M_avg" in r and "actuators" in r for r in rows):
            raise KeyError("hands: name, actuators, M_avg")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise UserError(f"not a 'cagekit rank spatial --json' result ({exc})", source=str(path)) from None
    preset = ranking_preset(data)
    return ranking_figure(rows, preset=preset), rows, preset


def ranking_preset(data) -> str | None:
    """The resolution preset of a ``cagekit rank spatial --json`` result: its ``preset`` (always written now)
    or the hands' ``settings.preset`` (``--detail``); None when the JSON does not record it (older files)."""
    if isinstance(data.get("preset"), str):
        return data["preset"]
    found = {h["settings"].get("preset") for h in data.get("hands", ())
             if isinstance(h, dict) and isinstance(h.get("settings"), dict)}
    found.discard(None)
    return ", ".join(sorted(found)) if found else None


def hand_view(hand, solid, u, pose=None):
    """The 3-D view of ``hand`` and ``solid`` at ``pose`` (default: over the palm) for hand input ``u``."""
    import numpy as np

    from cagekit.errors import UserError
    from cagekit.plotting.spatial import hand_figure
    from cagekit.spatial.engine import finger_energy

    from cagekit.spatial.objects import solid_min_z

    if pose is None:
        pose = np.array([0.0, 0.0, 0.5 * solid.side + 0.2, 0.0, 0.0, 0.0])
    # An invalid pose has no energy (as for 'cagekit energy', which reports "invalid pose"): say so
    # instead of drawing a figure with U* = 0.
    zmin = float(solid_min_z(solid, pose))
    if zmin < -1e-9:
        raise UserError(f"invalid pose: the object overlaps the palm (its lowest point is at z = {zmin:.3g}; the "
                        "palm is the plane z = 0, objects live at z >= 0): choose a pose above the palm",
                        source="--pose")
    commanded, displaced, energy = [], [], 0.0
    for f, uf in zip(hand.fingers, hand.split(u)):
        e, d = finger_energy(f, solid, pose[None], uf[None])
        if not np.isfinite(e[0, 0]):
            raise UserError(f"invalid pose: the object overlaps the open finger {f.name!r} at this pose (no "
                            "energy): choose another pose", source="--pose")
        commanded.append(_commanded(f, uf))
        displaced.append(d[0, 0])
        energy += float(e[0, 0])
    return hand_figure(hand, solid, pose, commanded, displaced, energy=energy,
                       title=f"{hand.name}, {solid.spec}: commanded (dashed) and displaced (solid) fingers")


class Stages:
    """A progress bar of named stages on stderr (:func:`cagekit.progress.progress_bar`: count, rate, elapsed
    time and ETA), for the spatial figures whose energies take a minute or more: ``doing(what)`` names the
    stage being worked on, ``done()`` counts it.  Use as a context manager."""

    def __init__(self, title: str, total: int, disable: bool = False):
        from cagekit.progress import progress_bar

        self.title = title
        self.prog = progress_bar(disable)
        self.task = self.prog.add_task(title, total=total)

    def __enter__(self):
        self.prog.start()
        return self

    def __exit__(self, *exc):
        self.prog.stop()
        return False

    def doing(self, what: str) -> None:
        self.prog.update(self.task, description=f"{self.title}: {what}")

    def done(self, what: str | None = None) -> None:
        self.prog.update(self.task, advance=1, **({"description": f"{self.title}: {what}"} if what else {}))


def slice_stages(hand) -> int:
    """How many :class:`Stages` :func:`energy_slices` counts: one per finger's field, then the rotations."""
    return len(hand.fingers) + 1


def energy_slices(hand, solid, u, orientation: int = 0, stages: Stages | None = None):
    """Energy slices through the 6-D field of hand input ``u`` (x-y maps per height, rotation stencil).

    ``stages``: a :class:`Stages` bar advanced once per finger's field and once for the rotations
    (:func:`slice_stages`); the field of a four-finger hand takes a minute or two."""
    import numpy as np

    from cagekit.errors import UserError
    from cagekit.plotting.spatial import slices_figure
    from cagekit.spatial.engine import finger_energy
    from cagekit.spatial.field import Workspace, compute_spatial_field
    from cagekit.spatial.objects import compose_rotvec

    ws = Workspace.for_hand(hand, solid, n=(7, 7, 3), n_orient=2)
    if not 0 <= orientation < len(ws.orientations):
        raise UserError(f"must be 0 to {len(ws.orientations) - 1}", source="--orientation")
    n = len(hand.fingers)

    def finger_done(k, _n):
        if stages is not None:
            stages.done()
            stages.doing(f"energy field, finger {k + 1}/{n}" if k < n else "energies along the rotations")

    if stages is not None:
        stages.doing(f"energy field, finger 1/{n}")
    fld = compute_spatial_field(hand, solid, ws, inputs=[uf[None] for uf in hand.split(u)], progress=finger_done)
    # rotation slices about the hand axes at the centre position, middle height
    centre = np.array([0.0, 0.0, ws.z[len(ws.z) // 2]])
    ang = np.linspace(-np.pi / 4, np.pi / 4, 25)
    rot = np.zeros((3, len(ang), 6))
    for k in range(3):
        d = np.zeros((len(ang), 3))
        d[:, k] = ang
        rot[k, :, :3] = centre
        rot[k, :, 3:] = compose_rotvec(d, np.repeat(ws.orientations[orientation][None], len(ang), 0))
    Er = np.zeros((3, len(ang)))
    for f, uf in zip(hand.fingers, hand.split(u)):
        e, _ = finger_energy(f, solid, rot.reshape(-1, 6), uf[None])
        Er += e[0].reshape(3, len(ang))
    if stages is not None:
        stages.done("drawing")
    return slices_figure(fld, [0] * len(hand.fingers), orientation=orientation, rotations=(ang, Er),
                         title=f"{hand.name}, {solid.spec}: U* of input {np.round(u, 2).tolist()}")


def run(args) -> int:
    import numpy as np

    from cagekit.cli._args import parse_floats
    from cagekit.cli._figures import check_dpi, save_figure
    from cagekit.cli.plot_field import check_figure_path
    from cagekit.spatial.objects import parse_solid

    check_dpi(args.dpi, FIGSIZES[args.view])
    check_figure_path(args.out)
    if args.view == "ranking":
        fig, _, _ = ranking_from_json(args.source)
    else:
        hand = _hand(args.source)
        solid = parse_solid(args.object)
        u = _inputs(hand, args.input)
        if args.view == "hand":
            pose = None
            if args.pose is not None:
                v = parse_floats(args.pose, "--pose", counts=(3, 6))
                pose = np.array(v + [0.0] * (6 - len(v)))
            fig = hand_view(hand, solid, u, pose)
        else:
            with Stages("plot spatial slices", slice_stages(hand)) as st:
                fig = energy_slices(hand, solid, u, args.orientation, stages=st)
    import matplotlib.pyplot as plt

    try:
        save_figure(fig, args.out, dpi=args.dpi)
    finally:
        plt.close(fig)
    print(f"wrote {args.out}")
    return 0
