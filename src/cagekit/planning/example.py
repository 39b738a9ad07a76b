"""The dissertation's planning setting as a built-in example (docs: The model, Planning).

A Yale OpenHand T42 manipulating cylinders of radius 18, 22 and 27 mm, in physical units (metres),
with 100 actuation inputs: a 10 x 10 grid over the hand's two actuators.

The real T42 is under-actuated (one tendon per finger): the example uses ``builtin:t42_mm``, with 10
levels of each tendon input, and the dissertation's gradient edges (``cagekit plan example``).
``builtin:t42f_mm`` is the same geometry with one motor per joint, closing both joints of a finger
together (the ``fingers`` input family: one closing parameter per finger, 10 levels each), the
closest fully actuated analogue (``plan example --hand builtin:t42f_mm``).  The hand files say where
their dimensions come from (links 62.5 and 37.5 mm and the 60 mm pivot separation, all read off
the Yale OpenHand CAD); ``docs/t42.md`` has the sources.
"""

from __future__ import annotations

from cagekit.geometry.shapes import circle
from cagekit.kinematics.handfile import builtin_hands, load_hand
from cagekit.planning.library import DEFAULT_GRID, build_library, library_grid

__all__ = ["RADII_M", "example_hand", "example_libraries"]

#: Cylinder radii of the dissertation's planning experiments (m).
RADII_M = (0.018, 0.022, 0.027)


def example_hand():
    """``builtin:t42_mm`` (under-actuated) when it exists, else ``builtin:t42f_mm``."""
    name = "t42_mm" if "t42_mm" in builtin_hands() else "t42f_mm"
    return load_hand(f"builtin:{name}")


def example_libraries(n: int = 10, grid=DEFAULT_GRID, progress: bool = False, hand=None) -> dict:
    """One library per cylinder radius: ``{radius_m: EnergyField}`` (100 maps each by default) of ``hand``
    (default :func:`example_hand`)."""
    hand = example_hand() if hand is None else hand
    out = {}
    for r in RADII_M:
        shape = circle(r)
        out[r] = build_library(hand, shape, library_grid(hand, shape, *grid), n=n, family="fingers",
                               progress=progress)
    return out
