"""Length and energy units of a hand, for axis labels and for sizes drawn in data units.

Lengths are in the hand frame: normalised units (total finger length 1) unless the hand file
declares its ``units`` (e.g. metres and N m); energies are torque x joint displacement.
"""

from __future__ import annotations

from cagekit.sim.scales import finger_length

__all__ = ["length_scale", "length_unit", "energy_label"]


def length_scale(hand) -> float:
    """The hand's size: its longest finger's summed link lengths (1 for the normalised built-in hands),
    the physics experiments' L (:func:`cagekit.sim.scales.finger_length`)."""
    return finger_length(hand)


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

