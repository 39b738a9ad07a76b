"""Options and checks shared by ``cagekit plan`` and the planning figures (``cagekit plot plan|graph``): the
plant and edge models, the closed-loop run options, the step length, the library grid and file."""

from __future__ import annotations

import argparse
import math


#: Plant names (kept equal to cagekit.planning.plant.PLANTS, which is not imported here so that
#: ``--help`` stays fast).
PLANT_NAMES = ("model", "mujoco")

#: Edge models (kept equal to cagekit.planning.graph.EDGE_KINDS, default first).
EDGE_NAMES = ("settle", "gradient")

EDGES_HELP = ("edge model: settle (default): each (node, map) joins the node to where the model plant lets the "
               "object come to rest, and the planner searches these edges checking every step with the model; "
               "gradient: the neighbour the map's gradient points to, planned with the dissertation's Algorithm 1 "
               "(input chosen by direction)")


def add_library(p) -> None:
    """The positional ``LIB.npz``."""
    p.add_argument("library", metavar="LIB.npz", help="a library written by 'cagekit plan library'")


def edges_options(p) -> None:
    """``--edges`` and ``--step-length`` of the commands that only build a graph."""
    p.add_argument("--edges", choices=EDGE_NAMES, default="settle", help=EDGES_HELP)
    p.add_argument("--step-length", type=step_length, metavar="L|grid",
                   help="settle edges: the object moves at most this far per input (length units, or 'grid' for "
                        "one grid spacing); default: until it rests")


def run_options(p, goals: bool = True) -> None:
    """Options shared by ``plan run`` and ``plot plan`` (``goals``: add ``--goals``; ``plot plan`` runs one
    trial and has none)."""
    if goals:
        p.add_argument("--goals", type=int, default=100, metavar="N", help="number of trials (default 100)")
    p.add_argument("--seed", type=int, default=0, help="seed of the start/goal draws and the plant noise, >= 0 "
                   "(default 0)")
    p.add_argument("--plant", choices=PLANT_NAMES, default="model",
                   help="model: the energy model (the object follows the chosen map downhill until it rests); "
                        "mujoco: the physics engine (needs the cagekit[sim] extra)")
    p.add_argument("--edges", choices=EDGE_NAMES, default="settle", help=EDGES_HELP)
    p.add_argument("--m", type=int, default=5, help="nearest nodes the start and the goal snap to (default 5)")
    p.add_argument("--budget", type=int, default=400, metavar="N",
                   help="settle edges: most simulated inputs (descents) per re-planning step (default 400)")
    p.add_argument("--eta", type=float, metavar="D",
                   help="success radius around the goal (default: one grid spacing, the larger of x and y)")
    p.add_argument("--max-iter", type=int, default=50, metavar="K", help="steps before giving up, >= 1 (default 50)")
    p.add_argument("--position-noise", type=float, default=0.0, metavar="SIGMA",
                   help="model plant: std of the error of each rest position, length units (default 0)")
    p.add_argument("--actuation-noise", type=float, default=0.0, metavar="SIGMA",
                   help="model plant: std of the executed set point's error, fraction of each actuator's range "
                        "(default 0)")
    p.add_argument("--observation-noise", type=float, default=0.0, metavar="SIGMA",
                   help="model plant: std of each position measurement's error, length units (default 0)")
    p.add_argument("--step-length", type=step_length, metavar="L|grid",
                   help="model plant: the object moves at most this far per step before it is observed again "
                        "(a control period), length units, or 'grid' for one grid spacing (about one gradient "
                        "edge); settle edges are built with the same step; default: until it rests")
    p.add_argument("--min-force", type=float, metavar="F", help="force threshold of the graph and the plant "
                   "(default 1%% of U_max per finger length)")


def step_length(text: str):
    """A positive length, or the word ``grid`` (one grid spacing of the library)."""
    if str(text).strip().lower() == "grid":
        return "grid"
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a length > 0 or 'grid', got {text!r}") from None
    if not (v > 0):
        raise argparse.ArgumentTypeError(f"expected a length > 0 or 'grid', got {text!r}")
    return v


def resolve_step(value, field):
    if value == "grid":
        from cagekit.planning.loop import default_eta

        return default_eta(field)
    return value


def check_run_args(args, field) -> dict:
    from cagekit.cli._args import positive_int
    from cagekit.errors import UserError

    positive_int("--m", args.m)
    positive_int("--budget", args.budget)
    positive_int("--max-iter", args.max_iter, 1)
    if getattr(args, "seed", None) is not None:
        positive_int("--seed", args.seed, 0)  # numpy seeds are >= 0
    if getattr(args, "goals", None) is not None:
        positive_int("--goals", args.goals)
    if args.eta is not None and not (math.isfinite(args.eta) and args.eta > 0):
        raise UserError(f"must be a positive number, got {args.eta}", source="--eta")
    if args.min_force is not None and not (math.isfinite(args.min_force) and args.min_force >= 0):
        raise UserError(f"must be a number >= 0, got {args.min_force}", source="--min-force")
    opts = {"observation_noise": args.observation_noise, "actuation_noise": args.actuation_noise}
    if args.plant == "model":
        opts["position_noise"] = args.position_noise
        if args.step_length is not None:
            opts["step_length"] = resolve_step(args.step_length, field)
        if args.min_force is not None:
            opts["min_force"] = args.min_force
        if args.actuation_noise > 0:
            from cagekit.planning.plant import InputInterpolator

            try:
                InputInterpolator(field)
            except ValueError as exc:
                raise UserError(str(exc), source="--actuation-noise") from None
    else:
        if args.step_length is not None:
            raise UserError("applies to the model plant only (a physics plant decides how far the object moves)",
                            source="--step-length")
        if args.position_noise:
            opts["position_noise"] = args.position_noise  # the plant says whether it has one
    return opts


def graph_for(field, args):
    """The graph of ``field`` for ``args`` (--edges, --min-force, --step-length)."""
    from cagekit.errors import UserError
    from cagekit.planning.graph import build_graph

    if args.min_force is not None and not (math.isfinite(args.min_force) and args.min_force >= 0):
        raise UserError(f"must be a number >= 0, got {args.min_force}", source="--min-force")
    kw = {}
    step = getattr(args, "step_length", None)
    if args.edges == "settle" and step is not None and getattr(args, "plant", "model") == "model":
        kw["step_length"] = float(resolve_step(step, field))
    return build_graph(field, args.min_force, edges=args.edges, **kw)


def parse_grid(text: str):
    from cagekit.errors import UserError

    parts = [t.strip() for t in str(text).split(",")]
    if len(parts) != 2:
        raise UserError(f"expected NX,NY or X0:X1:NX,Y0:Y1:NY, got {text!r}", source="--grid")
    counts, bounds = [], []
    for t in parts:
        f = t.split(":")
        try:
            if len(f) == 1:
                counts.append(int(f[0]))
            elif len(f) == 3:
                lo, hi, n = float(f[0]), float(f[1]), int(f[2])
                if not (math.isfinite(lo) and math.isfinite(hi)):
                    raise ValueError
                bounds.append((lo, hi))
                counts.append(n)
            else:
                raise ValueError
        except ValueError:
            raise UserError(f"expected NX,NY or X0:X1:NX,Y0:Y1:NY (integers counts), got {text!r}",
                            source="--grid") from None
    if len(bounds) not in (0, 2):
        raise UserError("give ranges for both x and y, or for neither", source="--grid")
    return counts[0], counts[1], (bounds if bounds else None)


def load_library_arg(path):
    """:func:`cagekit.planning.library.load_library`, after checking that ``path`` is a cagekit .npz
    (a text file gives a clear error instead of numpy's)."""
    from cagekit.cli._checks import check_npz
    from cagekit.planning.library import load_library

    check_npz(path, "library", "cagekit plan library")
    return load_library(path)
