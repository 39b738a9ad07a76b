"""Spatial (3-D) hands, objects and the 6-D energy model and manipulability ranking (docs: The model, The metrics; Spatial hands).

* :mod:`.model` -- DH fingers and hands; :mod:`.fk` -- vectorised forward kinematics;
  :mod:`.handfile` -- YAML hand files and the built-in library (``spatial:NAME``);
* :mod:`.objects` -- cubes, boxes, spheres and the 6-D pose (position + rotation vector);
  :mod:`.kernels`, :mod:`.distance` -- exact segment / capsule distances and overlap tests;
* :mod:`.engine` -- the shared fast engine bound to DH chains; :mod:`.tendon` -- under-actuated fingers;
  :mod:`.reference` -- the SLSQP reference solver;
* :mod:`.field` -- workspace grids, 6-D energy fields and gradients; :mod:`.metric` -- the 6-D
  manipulability radius, M_avg and the ranking;
* :mod:`.envelope` -- exact contact forces at a pose (the polished configuration's contact multipliers);
  :mod:`.refine`, :mod:`.refine_pose` -- M_avg of the continuous actuation space with an error estimate.
"""

from cagekit.spatial.envelope import envelope_forces
from cagekit.spatial.field import compute_spatial_field
from cagekit.spatial.handfile import builtin_spatial_hands, is_spatial_ref, load_spatial_hand
from cagekit.spatial.metric import hand_m_avg
from cagekit.spatial.model import DHJoint, SpatialFinger, SpatialHand
from cagekit.spatial.objects import Solid, box, cube, parse_solid, sphere

__all__ = ["DHJoint", "SpatialFinger", "SpatialHand", "Solid", "cube", "box", "sphere", "parse_solid",
           "load_spatial_hand", "builtin_spatial_hands", "is_spatial_ref", "hand_m_avg", "compute_spatial_field",
           "envelope_forces"]
