"""Planar caging analysis of two-finger hands (docs: The model, Caging and the cage strength).

The grasp polygon, the minimum opening L_open, the largest inscribed circle L_obj, the caged test,
the cage strength s and the cage quality c_q, all vectorised over configurations given as the two
fingers' joint points.  Conventions are stated in :mod:`cagekit.caging.grasp` and
:mod:`cagekit.caging.cage`.
"""

from cagekit.caging.cage import (CageGeometry, cage_geometry, cage_quality, cage_strength, crossed, grasp_polygon,
                                 hand_cage_points, inscribed_circle, is_caged, min_opening, point_in_polygon)

__all__ = ["CageGeometry", "cage_geometry", "grasp_polygon", "min_opening", "crossed", "inscribed_circle",
           "point_in_polygon", "cage_strength", "cage_quality", "is_caged", "hand_cage_points"]
