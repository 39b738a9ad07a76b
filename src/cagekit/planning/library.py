"""Energy-map libraries: one energy map and gradient field per actuation input (docs: The model, Planning).

A library is an :class:`~cagekit.energy.field.EnergyField` over a grid of object *positions* (x, y;
one orientation), computed for a family of actuation inputs and saved as a field file (``.npz``,
with the hand, the object and the grid), plus a ``library`` entry in its metadata that records how
the inputs were made.  Any field file of a circular object therefore also works as a library, and
``cagekit plot field`` draws the maps of a library.

Input families (``n`` levels each):

``fingers`` (default)
    One closing parameter ``s`` in [0, 1] per finger: every joint of finger k is commanded to
    ``lo + s_k (hi - lo)`` (all joints close together, from fully open to fully closed).  A hand of
    F fingers gets ``n ** F`` inputs: for a two-finger hand and ``n = 10`` the dissertation's
    "10 x 10 over two actuators".  For a hand with one actuator per finger (the under-actuated T42,
    inputs normalised to [0, 1]) this is simply ``n`` levels per actuator.
``joints``
    ``n`` levels on every actuator's range, all combinations (``n ** n_actuators`` inputs), as
    :func:`cagekit.energy.field.setpoint_grid` for fully actuated hands.

Only the x-y positions are planned over, so the object must be circular (its energy does not
depend on its rotation); other shapes are refused with a message rather than silently sliced.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from cagekit.energy.field import EnergyField, PoseGrid, compute_field, load_field
from cagekit.errors import UserError

__all__ = ["FAMILIES", "DEFAULT_GRID", "input_family", "actuator_range", "library_grid", "build_library",
           "load_library", "check_library", "finger_reach"]

#: Input families (see the module docstring).
FAMILIES = ("fingers", "joints")

#: Default position grid of a library (nx, ny): at least the 40 x 20 of the planning benchmark, and
#: nearly square cells over the default extents (1.5 x 0.95 finger lengths for the built-in hands), so
#: that the eight neighbour directions of the graph are close to multiples of 45 degrees.  Unlike the
#: field's default (25 columns, :meth:`PoseGrid.default`) it keeps an even column count, so x = 0 is
#: not a node: the planning benchmark and the README's planning numbers (benchmarks/bench_planning.py,
#: docs/bench_planning.json) were measured on 40 x 25, and planning uses the object's settled positions
#: between nodes, not a grid column; give ``--grid 41,25`` for a node on the axis.
DEFAULT_GRID = (40, 25)


def finger_reach(hand) -> float:
    """The longest finger (sum of its link lengths): the length scale of the planning tolerances."""
    return float(max(sum(j.length for j in f.joints) for f in hand.fingers))


def input_family(hand, n: int = 10, family: str = "fingers") -> list[np.ndarray]:
    """Per-finger set points of an input family; the hand inputs are their Cartesian product.

    Parameters
    ----------
    hand : Hand
    n : int
        Levels per closing parameter (``fingers``) or per joint (``joints``), at least 2.
    family : {"fingers", "joints"}

    Returns
    -------
    list of (S_k, n_joints_k) float
        Finger k's set points, ``S_k = n`` (``fingers``) or ``n ** n_joints_k`` (``joints``).
    """
    if n < 2:
        raise UserError(f"must be at least 2 levels, got {n}", source="--inputs")
    if family not in FAMILIES:
        raise UserError(f"unknown input family {family!r}; allowed: {', '.join(FAMILIES)}", source="--family")
    out = []
    for f in hand.fingers:
        lo, hi = actuator_range(f)
        if family == "fingers":
            s = np.linspace(0.0, 1.0, n)[:, None]
            out.append(lo + s * (hi - lo))
        else:
            axes = [np.linspace(a, b, n) for a, b in zip(lo, hi)]
            out.append(np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, len(lo)))
    return out


def actuator_range(finger) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) of a finger's actuator inputs: its joint ranges, or [0, 1] for a tendon-driven
    (coupled) finger, whose single input is normalised (docs: The model, Under-actuated fingers and passive caging)."""
    lo = getattr(finger, "input_lo", None)
    hi = getattr(finger, "input_hi", None)
    if lo is None or hi is None:
        return np.asarray(finger.lo, dtype=float), np.asarray(finger.hi, dtype=float)
    return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)


def library_grid(hand, shape, nx: int = DEFAULT_GRID[0], ny: int = DEFAULT_GRID[1], bounds=None) -> PoseGrid:
    """Position grid of a library: :meth:`PoseGrid.default` extents, or explicit ``bounds``.

    ``bounds`` = ((xmin, xmax), (ymin, ymax)) in the hand's length unit.
    """
    if nx < 2 or ny < 2:
        raise UserError(f"needs at least 2 x 2 positions, got {nx} x {ny}", source="--grid")
    if bounds is None:
        return PoseGrid.default(hand, shape, nx, ny, 1)
    (x0, x1), (y0, y1) = bounds
    if not (x0 < x1 and y0 < y1):
        raise UserError(f"needs xmin < xmax and ymin < ymax, got x {x0}..{x1}, y {y0}..{y1}", source="--grid")
    return PoseGrid(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny), np.zeros(1))


def _check_shape(shape) -> None:
    if shape.rotational:
        raise UserError(f"planning works on x-y positions and needs a circular object, got {shape.spec!r} "
                        "(its energy depends on its rotation)", source="--object")


def build_library(hand, shape, grid: PoseGrid | None = None, *, n: int = 10, family: str = "fingers",
                  progress: bool = False) -> EnergyField:
    """Compute a planning library: the energy maps of an input family over a position grid.

    Parameters
    ----------
    hand : Hand
    shape : Shape
        A circle (see the module docstring).
    grid : PoseGrid, optional
        Default :func:`library_grid` (40 x 20 positions).
    n, family
        The input family (:func:`input_family`).
    progress : bool
        Show a progress bar (one tick per x column of the grid).

    Returns
    -------
    EnergyField
        With ``meta["library"] = {"family", "levels", "n_inputs"}``; save it with ``.save(path)``.
    """
    _check_shape(shape)
    grid = library_grid(hand, shape) if grid is None else grid
    if len(grid.beta) != 1:
        raise UserError(f"a planning library has one orientation, got {len(grid.beta)}", source="--grid")
    sps = input_family(hand, n, family)
    meta = {"library": {"family": family, "levels": int(n), "n_inputs": int(np.prod([len(s) for s in sps]))}}
    if progress:
        from cagekit.energy.fieldrows import compute_field_progress

        return compute_field_progress(hand, shape, grid, finger_setpoints=sps, displaced=True, progress=True,
                                      description="energy maps", meta=meta)
    # The displaced configurations are kept (small for one orientation) so that figures can draw the
    # fingers holding the object.
    f = compute_field(hand, shape, grid, finger_setpoints=sps, displaced=True)
    return EnergyField(f.hand, f.shape, f.grid, f.finger_setpoints, f.finger_energy, f.index, f.finger_displaced,
                       f.engine, f.version, meta)


def check_library(field: EnergyField, source: str = "library") -> EnergyField:
    """UserError unless ``field`` can serve as a planning library (one orientation, a circle)."""
    if len(field.grid.beta) != 1 or field.shape.rotational:
        raise UserError(f"a planning library needs a circular object on one orientation; this field has "
                        f"{field.shape.spec!r} on {len(field.grid.beta)} orientation(s)", source=source)
    if len(field.grid.x) < 2 or len(field.grid.y) < 2:
        raise UserError("a planning library needs at least 2 x 2 positions", source=source)
    if not field.valid.any():
        raise UserError("the library has no valid positions (the hand cannot reach the object anywhere)",
                        source=source)
    return field


def load_library(path: str | Path) -> EnergyField:
    """Read a library (or any field file of a circular object) written by ``cagekit plan library``."""
    path = Path(path)
    if not path.is_file():
        raise UserError("library file not found (write one with 'cagekit plan library')", source=str(path))
    return check_library(load_field(path), source=str(path))
