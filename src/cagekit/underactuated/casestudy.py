"""The dissertation's case study: a tendon finger closing against a static thumb, with a circle.

The hand is ``builtin:t42b``: a two-link under-actuated finger (right) opposite a one-link thumb
(left).  The thumb is *static*: its servo holds one set point (default pi/2, upright, a wall at
x = -0.25) and, being back-drivable like every servo of the model, stores energy if the object
pushes it.  The finger's tendon input u runs through a few values; for each, the energy map
U*(u, q) over circle positions q shows where the object is driven: as the finger closes, the
low-energy region where the hand holds the object shrinks and moves toward the thumb and the palm,
the circle being squeezed into the corner between them (:func:`closing_study`; figure:
:func:`cagekit.plotting.underactuated.plot_closing_study`).

The maps use the field conventions of ``cagekit plot field`` (:mod:`cagekit.plotting.field`, computed by :mod:`cagekit.energy.basins`):
the field also holds a library of thumb set points (``library`` per range), so that its valid
poses are those every finger can reach; the object **settles** at the minimum-energy pose among
those where the hand **holds** it (:func:`~cagekit.energy.basins.settle`,
:func:`~cagekit.energy.basins.held_mask`: it cannot leave without climbing an energy barrier).
The **low-energy region** of an input is the held poses with U* <= U*_settled + ``band`` times the
finger's U_max; its centroid summarises where it lies.

A caveat of the model, not of the study: admissibility is membership of the open component
(docs: The model, The energy forward model), which ignores the order in which a tendon finger closes, so at high inputs an
object high above the palm that the free swing would hit can be circumvented (the distal link
curls first and the finger passes under it) and then counts as untouched.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cagekit.energy.field import EnergyField, PoseGrid, compute_field
from cagekit.geometry.shapes import Shape, circle
from cagekit.kinematics.handfile import load_hand

__all__ = ["ClosingStudy", "closing_study", "DEFAULT_TENDON_INPUTS"]

DEFAULT_TENDON_INPUTS = (0.2, 0.4, 0.6, 0.8, 1.0)


@dataclass(frozen=True, eq=False)
class ClosingStudy:
    """Energy maps of the case study (see the module docstring).

    Attributes
    ----------
    field : EnergyField
        Finger inputs ``tendon_inputs`` (one column); thumb inputs a library plus ``thumb``;
        displaced configurations kept.
    tendon_inputs : (n,) float
    thumb : float
        The thumb's set point (rad).
    inputs : (n,) int
        Hand-input index of (tendon input k, thumb) in ``field``.
    held : (n, nx, ny) bool
        Poses where the hand holds the circle at each input.
    settled : (n, 2) float
        Where the circle settles (x, y); NaN when the field has no valid pose.
    settled_held : (n,) bool
        Whether that pose is held (False: the hand holds the circle nowhere at that input).
    low : (n, nx, ny) bool
        The low-energy region of each input.
    centroid : (n, 2) float
        Its centroid (NaN when empty).
    band : float
    """

    field: EnergyField
    tendon_inputs: np.ndarray
    thumb: float
    inputs: np.ndarray
    held: np.ndarray
    settled: np.ndarray
    settled_held: np.ndarray
    low: np.ndarray
    centroid: np.ndarray
    band: float

    def energy(self, k: int) -> np.ndarray:
        """(nx, ny) hand energy of tendon input k, NaN off the valid poses."""
        E = self.field.energy(int(self.inputs[k]))[0][:, :, 0]
        return np.where(self.field.valid[:, :, 0], E, np.nan)


def closing_study(hand="builtin:t42b", shape: Shape | None = None, tendon_inputs=DEFAULT_TENDON_INPUTS, *,
                  thumb: float = math.pi / 2, grid: PoseGrid | None = None, nx: int = 41, ny: int = 25,
                  band: float = 0.05, library: int = 10) -> ClosingStudy:
    """Energy maps of a tendon finger closing on a circle against a static thumb.

    Parameters
    ----------
    hand : str or Hand
        A two-finger hand whose first finger is coupled (tendon) and second is the thumb.
    shape : Shape, optional
        Default ``circle(0.15)``.
    tendon_inputs : sequence of float in [0, 1]
    thumb : float
        The thumb's set point (rad, within its range).
    grid : PoseGrid, optional
        Default: ``PoseGrid.default(hand, shape, nx, ny)``.
    band : float
        Width of the low-energy region, as a fraction of the finger's U_max.
    library : int
        Thumb set points per joint range added to the field (they set the valid poses only).
    """
    from cagekit.energy.field import finger_setpoint_grid
    from cagekit.energy.basins import held_mask, settle

    h = load_hand(hand)
    if len(h.fingers) != 2 or h.fingers[0].coupling is None:
        raise ValueError("the case study needs a coupled finger first and a thumb second (e.g. builtin:t42b)")
    shape = circle(0.15) if shape is None else shape
    grid = PoseGrid.default(h, shape, nx, ny) if grid is None else grid
    u = np.asarray(tendon_inputs, dtype=float).reshape(-1, 1)
    thumb_sp = np.vstack([finger_setpoint_grid(h.fingers[1], library),
                          np.full((1, h.fingers[1].n_actuators), float(thumb))])
    field = compute_field(h, shape, grid, finger_setpoints=[u, thumb_sp], displaced=True)
    inputs = np.array([int(np.flatnonzero((field.index[:, 0] == k) & (field.index[:, 1] == len(thumb_sp) - 1))[0])
                       for k in range(len(u))])
    n = len(u)
    X, Y = np.meshgrid(grid.x, grid.y, indexing="ij")
    held = np.zeros((n,) + X.shape, dtype=bool)
    low = np.zeros_like(held)
    settled = np.full((n, 2), np.nan)
    settled_held = np.zeros(n, dtype=bool)
    centroid = np.full((n, 2), np.nan)
    finger_umax = h.fingers[0].u_max
    for k, i in enumerate(inputs):
        held[k] = held_mask(field, int(i))[:, :, 0]
        st = settle(field, int(i))
        if st.pose is None:
            continue
        settled[k] = st.pose[:2]
        settled_held[k] = st.held
        if st.held:
            E = field.energy(int(i))[0][:, :, 0]
            low[k] = held[k] & (E <= st.energy + band * finger_umax)
            centroid[k] = (X[low[k]].mean(), Y[low[k]].mean())
    return ClosingStudy(field, u[:, 0], float(thumb), inputs, held, settled, settled_held, low, centroid, float(band))
