"""The grasp-polygon cage test of a two-finger tendon hand in its free-swing configuration space.

Each finger of a passive tendon hand (:func:`~cagekit.underactuated.tendon.tendon_hand`) can only
be on its free-swing path, so a hand configuration is the pair of proximal angles
(theta_R, theta_L) in [0, pi]^2 (the left finger is the mirror image of the right one).  For a
circle of radius r:

* **Caging configurations** (:func:`caging_configurations`): the configurations whose grasp polygon
  cages the circle, the test of the documentation (The model, Caging and the cage strength) as :meth:`cagekit.caging.CageGeometry.caged` states
  it: the circle fits inside (L_obj >= 2 r, largest inscribed circle) and cannot pass the opening
  (L_open < 2 r).  A property of the configuration alone.
* **Object-contact space** (:func:`contact_space`): the configurations in which the circle touches
  both fingers.  Closing on a circle held at a starting position ends in one of them (or with a
  finger at its stop), so it is sampled as the image of a grid of starting positions under the
  closing map of :mod:`cagekit.underactuated.passive`; each sample keeps its starting position.
  The **caged object-contact space** is the part where the closed hand cages the circle: the
  passive-caging test (c_q = L_open / 2 r <= 1, centre inside the cage region cut off by the
  minimum opening, :mod:`cagekit.underactuated.passive`).  The circle is physically there, so the
  test does not ask it to fit inside the polygon; 97 % of caged contacts do, the rest protrude a
  little through the opening (L_obj >= 0.84 x 2 r on a 150-design sample).

The passive score c_T of a design counts the starting positions whose closing lands in the caged
object-contact space, weighted by 1 - c_q.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cagekit.caging.cage import cage_geometry
from cagekit.geometry.shapes import circle
from cagekit.underactuated.passive import PassiveGrid, passive_cage_map
from cagekit.underactuated.tendon import free_swing_config, tendon_finger

__all__ = ["CagingConfigurations", "ContactSpace", "free_swing_points", "caging_configurations", "contact_space"]


def free_swing_points(l_p, l_d, r_p, r_d, k_p, k_d, p_w, theta_p, side: str = "right") -> np.ndarray:
    """Joint points (..., 3, 2) of one finger of a passive design along its free-swing path."""
    from cagekit.kinematics.fk import finger_points

    f = tendon_finger(l_p, l_d, r_p, r_d, k_p, k_d, base=(p_w / 2, 0.0))
    if side == "left":
        f = f.mirrored()
    return finger_points(f, free_swing_config(f, theta_p))


@dataclass(frozen=True)
class CagingConfigurations:
    """Caging test over the free-swing configuration grid (theta_R along axis 0, theta_L axis 1).

    Attributes
    ----------
    theta : (n,) float
        Proximal angles of both fingers.
    caged : (n, n) bool
        The configuration cages the circle (fits: ``l_obj >= 2 r``; cannot escape: ``l_open < 2 r``).
    l_open, l_obj : (n, n) float
        Minimum opening and largest inscribed diameter of the grasp polygon.
    crossed : (n, n) bool
        The fingers cross.
    radius : float
    """

    theta: np.ndarray
    caged: np.ndarray
    l_open: np.ndarray
    l_obj: np.ndarray
    crossed: np.ndarray
    radius: float


def caging_configurations(l_p, l_d, r_p, r_d, k_p, k_d, p_w, radius: float, n: int = 91) -> CagingConfigurations:
    """The caging test of every (theta_R, theta_L) on an n x n grid of [0, pi]^2 (module docstring)."""
    theta = np.linspace(0.0, math.pi, int(n))
    A = free_swing_points(l_p, l_d, r_p, r_d, k_p, k_d, p_w, theta, "right")
    B = free_swing_points(l_p, l_d, r_p, r_d, k_p, k_d, p_w, theta, "left")
    geo = cage_geometry(A[:, None], B[None, :])
    shape = circle(float(radius))
    return CagingConfigurations(theta, geo.caged(shape), geo.l_open, geo.l_obj, geo.crossed, float(radius))


@dataclass(frozen=True)
class ContactSpace:
    """Where closing from each starting position ends (samples of the object-contact space).

    Attributes
    ----------
    centre : (m, 2) float
        Starting positions (circle centres), both halves of the grid.
    theta : (m, 2) float
        (theta_R, theta_L) where the fingers stop (pi for a finger at its stop).
    both_touch : (m,) bool
        The circle touches both fingers: the sample lies in the object-contact space.
    caged : (m,) bool
        The closed hand cages the circle (the passive-caging test): the caged part.
    c_q : (m,) float
        Cage quality L_open / 2 r (inf where the centre lies outside the cage region; NaN where a
        finger did not touch the circle).
    radius : float
    """

    centre: np.ndarray
    theta: np.ndarray
    both_touch: np.ndarray
    caged: np.ndarray
    c_q: np.ndarray
    radius: float


def contact_space(l_p, l_d, r_p, r_d, k_p, k_d, p_w, radius: float, grid: PassiveGrid | None = None, *,
                  require_contact: bool = True) -> ContactSpace:
    """Close the hand on a circle at every starting position of ``grid`` and its mirror image.

    The mirror image (-x, y) of a starting position ends in the mirrored configuration
    (theta_L, theta_R), so both halves come from one computation.  Starting positions where the
    circle overlaps the palm are left out.
    """
    g = PassiveGrid(spacing=0.02, nx=50, ny=50) if grid is None else grid
    m = passive_cage_map(r_p, r_d, k_p, k_d, l_p, l_d, p_w, radius, g, require_contact=require_contact)
    X, Y = np.meshgrid(m["x"], m["y"], indexing="ij")
    ok = Y >= radius
    tr, tl = m["theta_right"][ok], m["theta_left"][ok]
    both = (m["touched_right"] & m["touched_left"])[ok]
    caged = m["caged"][ok]
    cq = m["c_q"][ok]
    centre = np.concatenate([np.stack([X[ok], Y[ok]], -1), np.stack([-X[ok], Y[ok]], -1)])
    theta = np.concatenate([np.stack([tr, tl], -1), np.stack([tl, tr], -1)])
    return ContactSpace(centre, theta, np.concatenate([both, both]), np.concatenate([caged, caged]),
                        np.concatenate([cq, cq]), float(radius))
