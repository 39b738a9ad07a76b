"""Spatial hand files (YAML) and the built-in spatial hands (docs: The model, Spatial hands).

A spatial hand file, in the style of the planar ones::

    kind: spatial                 # marks a spatial hand file
    name: t42f
    description: ...
    palm: [0.35, 0.2]             # palm half-extents (x, y), both > 0 (for figures and the workspace)
    link_radius: 0.0              # capsule radius of every link (default 0: segments); per finger too
    fingers:
      - name: right
        base:                     # frame 0 of the DH chain (joint 1 turns about its z axis)
          origin: [0.25, 0.0, 0.0]
          x: [1, 0, 0]            # its x and z axes in the hand frame (y = z cross x)
          z: [0, -1, 0]
        mirror: false             # true: the mirror image (y -> -y) of the chain described
        joints:
          - {type: R, a: 0.63, alpha: 0, d: 0, theta: 0, range: [0, pi], torque: 1.0}
          - {type: R, a: 0.37, range: [0, pi/2]}
        joint_names: [rp, rd]     # optional: one distinct non-empty name per joint, base to tip
        coupling:                 # optional: the last two joints tendon-driven (cagekit.underactuated)
          pulley_radii: [0.10, 0.075]
          stiffness: [0.025, 0.025]
          tension: 1.57           # optional (default: twice the largest free-swing tension)

Numbers may be written as short expressions of ``pi`` (``pi/2``, ``-pi/6``, ``2*pi/3``).  Joint keys:
``type`` (R or P), ``a``, ``alpha``, ``d``, ``theta`` (DH, default 0; for a P joint ``d`` is the nominal
slider length and is required), ``range`` (default [0, pi/2] for R; [d/2, d] for P, [0, d] for a
proximal P), ``torque`` (> 0, default 1), ``transmission`` (> 0; default 1 for R, 1 / pinion_radius for
P), ``pinion_radius`` (P only, default 0.15), ``collide`` (default true; false for a link that is part of
the palm and never touches objects).  Built-in hands are named ``spatial:NAME``.
A finger may instead be written as a general chain (joints with a ``frame`` and an ``axis``, and a finger
``tip``; :mod:`cagekit.spatial.chainfile`), and ``mjcf:FILE.xml`` / ``urdf:FILE.urdf`` load model files
(:mod:`cagekit.spatial.importers`).

A finger needs at least one link of non-zero length (some joint with ``a`` or ``d`` not 0); a
revolute range spans at most 2 pi.  A file without ``kind: spatial`` that has the planar keys
(``finger``, ``palm_width``, or fingers with ``side`` or joints with ``length``) is reported as a
planar hand file.  Numbers follow YAML 1.2 (``1e-3`` is a number).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml

from cagekit.kinematics.filefields import load_yaml, read_hand_yaml
from cagekit.spatial.handschema import spatial_hand_from_dict
from cagekit.spatial.model import SpatialHand

__all__ = ["load_spatial_hand", "spatial_hand_from_dict", "builtin_spatial_hands", "is_spatial_ref"]


def builtin_spatial_hands() -> list[str]:
    """Names of the built-in spatial hands (use as ``spatial:NAME``)."""
    files = resources.files("cagekit.spatial") / "hands"
    return sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".yaml"))


def is_spatial_ref(ref) -> bool:
    """True for ``spatial:NAME`` or a YAML file declaring ``kind: spatial``."""
    if isinstance(ref, SpatialHand) or str(ref).startswith(("spatial:", "mjcf:", "urdf:")):
        return True
    p = Path(str(ref))
    if p.is_file() and p.suffix in (".yaml", ".yml"):
        try:
            d = load_yaml(p.read_text())
        except (OSError, yaml.YAMLError, UnicodeDecodeError):
            return False
        return isinstance(d, dict) and d.get("kind") == "spatial"
    return False


def load_spatial_hand(ref) -> SpatialHand:
    """Load a spatial hand from ``spatial:NAME`` or a YAML file (``kind: spatial``).

    Examples
    --------
    >>> allegro = load_spatial_hand("spatial:allegro")
    >>> len(allegro.fingers), allegro.n_actuators
    (4, 16)
    """
    if isinstance(ref, SpatialHand):
        return ref
    ref = str(ref)
    if ref.startswith(("mjcf:", "urdf:")):  # a MuJoCo / URDF model, normalised (cagekit.spatial.importers)
        from cagekit.spatial.importers import load_model_ref

        return load_model_ref(ref)
    return spatial_hand_from_dict(read_hand_yaml(ref, "spatial", "cagekit.spatial", builtin_spatial_hands,
                                                 "spatial hand"), source=ref)
