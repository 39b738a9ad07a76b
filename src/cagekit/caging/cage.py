"""Planar cage geometry of two-finger hands (docs: The model, Caging and the cage strength), vectorised over configurations.

A configuration is given by the joint points of the two fingers, ``points_a`` (..., na + 1, 2) and
``points_b`` (..., nb + 1, 2) with point 0 at the finger base and the last point at the fingertip
(the layout of :func:`cagekit.kinematics.finger_points`); leading dimensions broadcast.  The
conventions for crossings, the grasp polygon and the minimum opening are stated in
:mod:`cagekit.caging.grasp`.

Sizes.  The cage strength divides by the object's **smallest width** (:attr:`Shape.min_width`: a
circle's diameter, a square's side), the size that must pass the gap (the dissertation's gap rule); the
cage quality of the passive-caging study divides by the diameter (:attr:`Shape.diameter`, its largest
extent; the study's objects are circles, where the two agree).  The caged test asks two things of the object: it
*fits* inside, ``diameter <= L_obj`` with L_obj the diameter of the largest inscribed circle of the
grasp polygon (exact for discs, and for any centrally symmetric object, whose smallest enclosing
circle has its diameter as diameter), and it *cannot pass* the opening, ``L_open < min_width``
(:attr:`Shape.min_width`, the narrowest slot a convex object slides through).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cagekit.caging import kernels
from cagekit.constants import TOL_CONTACT

__all__ = ["CageGeometry", "cage_geometry", "grasp_polygon", "min_opening", "crossed", "inscribed_circle",
           "point_in_polygon", "cage_strength", "cage_quality", "is_caged", "hand_cage_points"]


def _pair(points_a, points_b):
    a = np.asarray(points_a, dtype=float)
    b = np.asarray(points_b, dtype=float)
    if a.ndim < 2 or b.ndim < 2 or a.shape[-1] != 2 or b.shape[-1] != 2 or a.shape[-2] < 2 or b.shape[-2] < 2:
        raise ValueError("finger points must have shape (..., n_joints + 1, 2) with at least one link")
    lead = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    a = np.ascontiguousarray(np.broadcast_to(a, lead + a.shape[-2:]).reshape((-1,) + a.shape[-2:]))
    b = np.ascontiguousarray(np.broadcast_to(b, lead + b.shape[-2:]).reshape((-1,) + b.shape[-2:]))
    return a, b, lead


def min_opening(points_a, points_b, tol: float = TOL_CONTACT) -> np.ndarray:
    """Minimum opening L_open of the grasp polygon.

    Parameters
    ----------
    points_a, points_b : (..., na + 1, 2), (..., nb + 1, 2) float
        Joint points of the two fingers (base first, fingertip last).
    tol : float
        Distances at or below ``tol`` count as contact (opening 0).

    Returns
    -------
    (...) float
        0 when the fingers cross; otherwise the smallest distance from either fingertip to a link of
        the other finger (which includes the fingertip-to-fingertip distance).
    """
    a, b, lead = _pair(points_a, points_b)
    out = np.empty(len(a))
    kernels.batch_min_opening(a, b, float(tol), out)
    return out.reshape(lead)


def crossed(points_a, points_b, tol: float = TOL_CONTACT) -> np.ndarray:
    """(...) bool: the fingers cross (a link of one meets a link of the other off the palm)."""
    return grasp_polygon(points_a, points_b, tol, return_crossed=True)[1]


def grasp_polygon(points_a, points_b, tol: float = TOL_CONTACT, return_crossed: bool = False):
    """The grasp polygon: finger links, the fingertip segment and the palm segment.

    Returns
    -------
    polygon : (..., na + nb + 2, 2) float
        Vertices ``base_A, ..., tip_A, tip_B, ..., base_B`` (closed by the palm edge back to base_A).
        Crossing fingers give the part between the palm and their first crossing X, padded with
        copies of X to the same vertex count.
    crossed : (...) bool, only with ``return_crossed``
    """
    a, b, lead = _pair(points_a, points_b)
    m = a.shape[1] + b.shape[1]
    out = np.empty((len(a), m, 2))
    cross = np.empty(len(a), dtype=np.bool_)
    kernels.batch_grasp_polygon(a, b, float(tol), out, cross)
    poly = out.reshape(lead + (m, 2))
    return (poly, cross.reshape(lead)) if return_crossed else poly


def inscribed_circle(polygon, tol: float = TOL_CONTACT) -> tuple[np.ndarray, np.ndarray]:
    """Largest circle inside a closed polygon, found over triplets of edges and reflex vertices.

    Parameters
    ----------
    polygon : (..., m, 2) float
        Vertices in order (either orientation); copies of a vertex (zero-length edges) are allowed.
        A self-intersecting polygon is read with the even-odd rule.

    Returns
    -------
    centre : (..., 2) float
    radius : (...) float
        0 for a flat polygon (zero area), with the centre at the vertex mean.
    """
    V = np.asarray(polygon, dtype=float)
    if V.ndim < 2 or V.shape[-1] != 2 or V.shape[-2] < 3:
        raise ValueError("a polygon needs shape (..., m, 2) with m >= 3")
    lead = V.shape[:-2]
    flat = np.ascontiguousarray(V.reshape((-1,) + V.shape[-2:]))
    radius = np.empty(len(flat))
    centre = np.empty((len(flat), 2))
    run = kernels.batch_inscribed_circle if len(flat) >= 256 else kernels.batch_inscribed_circle_serial
    run(flat, float(tol), radius, centre)
    return centre.reshape(lead + (2,)), radius.reshape(lead)


def point_in_polygon(polygon, points) -> np.ndarray:
    """(...) bool: points (..., 2) inside polygons (..., m, 2) by the even-odd rule (broadcast)."""
    V = np.asarray(polygon, dtype=float)
    P = np.asarray(points, dtype=float)
    lead = np.broadcast_shapes(V.shape[:-2], P.shape[:-1])
    V = np.ascontiguousarray(np.broadcast_to(V, lead + V.shape[-2:]).reshape((-1,) + V.shape[-2:]))
    P = np.ascontiguousarray(np.broadcast_to(P, lead + (2,)).reshape(-1, 2))
    out = np.empty(len(P), dtype=np.bool_)
    kernels.batch_point_in_polygon(V, P, out)
    return out.reshape(lead)


def cage_strength(l_open, diameter) -> np.ndarray:
    """s = clip(1 - L_open / diameter, 0, 1): 1 with no gap, 0 when the gap is the object's size.

    Examples
    --------
    >>> cage_strength([0.0, 0.15, 0.45], 0.3)
    array([1. , 0.5, 0. ])
    """
    return np.clip(1.0 - np.asarray(l_open, dtype=float) / np.asarray(diameter, dtype=float), 0.0, 1.0)


def cage_quality(l_open, diameter) -> np.ndarray:
    """c_q = L_open / diameter (docs: The model, Caging and the cage strength): at most 1 means caged; smaller is better."""
    return np.asarray(l_open, dtype=float) / np.asarray(diameter, dtype=float)


@dataclass(frozen=True)
class CageGeometry:
    """Cage geometry of a batch of two-finger configurations (leading shape ``...``).

    Attributes
    ----------
    polygon : (..., m, 2) float
        The grasp polygon (see :func:`grasp_polygon`).
    crossed : (...) bool
        The fingers cross.
    l_open : (...) float
        Minimum opening L_open.
    l_obj : (...) float
        Diameter of the largest inscribed circle of the grasp polygon (twice ``radius``).
    centre : (..., 2) float
        Centre of that circle.
    """

    polygon: np.ndarray
    crossed: np.ndarray
    l_open: np.ndarray
    l_obj: np.ndarray
    centre: np.ndarray

    @property
    def radius(self) -> np.ndarray:
        """Radius of the largest inscribed circle, L_obj / 2."""
        return self.l_obj / 2.0

    def strength(self, shape) -> np.ndarray:
        """Cage strength for ``shape`` (a :class:`~cagekit.geometry.Shape`)."""
        return cage_strength(self.l_open, shape.min_width)

    def quality(self, shape) -> np.ndarray:
        """Cage quality c_q for ``shape``."""
        return cage_quality(self.l_open, shape.diameter)

    def caged(self, shape, poses=None) -> np.ndarray:
        """(...) bool: ``shape`` fits inside and cannot pass the opening (see the module docstring).

        With ``poses`` (..., 3) (or (..., 2)), also require the object's reference point inside the
        grasp polygon, so that an object lying outside the hand is never caged.
        """
        ok = (shape.diameter <= self.l_obj) & (self.l_open < shape.min_width)
        if poses is not None:
            p = np.asarray(poses, dtype=float)[..., :2]
            ok = ok & point_in_polygon(self.polygon, p)
        return ok


def cage_geometry(points_a, points_b, tol: float = TOL_CONTACT) -> CageGeometry:
    """Grasp polygon, crossing flag, L_open and largest inscribed circle of each configuration."""
    poly, cross = grasp_polygon(points_a, points_b, tol, return_crossed=True)
    centre, radius = inscribed_circle(poly, tol)
    return CageGeometry(poly, cross, min_opening(points_a, points_b, tol), 2.0 * radius, centre)


def is_caged(points_a, points_b, shape, poses=None, tol: float = TOL_CONTACT) -> np.ndarray:
    """(...) bool: the configurations cage ``shape`` (see :meth:`CageGeometry.caged`)."""
    return cage_geometry(points_a, points_b, tol).caged(shape, poses)


def hand_cage_points(hand, config) -> tuple[np.ndarray, np.ndarray]:
    """Joint points of the two fingers of a two-finger hand at configurations (..., n_actuators)."""
    from cagekit.errors import UserError
    from cagekit.kinematics.fk import hand_points

    if len(hand.fingers) != 2:
        raise UserError(f"the cage geometry is defined for two-finger hands; {hand.name!r} has "
                        f"{len(hand.fingers)} fingers")
    pa, pb = hand_points(hand, config)
    return pa, pb
