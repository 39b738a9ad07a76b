"""Spatial hands from MJCF (MuJoCo) and URDF (ROS) model files.

* :mod:`.mjcf` -- MuJoCo's own parser (``mujoco.MjSpec``, mesh geoms removed);
* :mod:`.urdf` -- ``yourdfpy``;
* :mod:`.tree` -- the kinematic tree both produce and the import rules (palm, fingers, joints, couplings,
  loops, torques, capsules, fingertips, hand frame, units).  The rules' parts: :mod:`.couplings` (couplings, loops),
  :mod:`.tendons` (fixed tendons, DH form of tendon fingers), :mod:`.geometry` (capsules, fingertips, hand
  frame), :mod:`.warning` (:class:`~.tree.ModelImportWarning`).

``import_model(path, fmt)`` returns the hand-file dict (:mod:`cagekit.spatial.handschema`), so an import
written to YAML and read back is the same hand; hand references ``mjcf:FILE.xml`` and ``urdf:FILE.urdf``
(:func:`load_model_ref`) import normalised to a unit finger length, the units of cagekit's defaults
(objects, workspace, stencil step).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["import_model", "load_model_ref", "read_tree"]


def read_tree(path: str, fmt: str):
    """The :class:`~.tree.Tree` of ``path`` (``fmt``: ``mjcf`` or ``urdf``)."""
    if fmt == "mjcf":
        from cagekit.spatial.importers.mjcf import read_mjcf

        return read_mjcf(path)
    if fmt == "urdf":
        from cagekit.spatial.importers.urdf import read_urdf

        return read_urdf(path)
    raise ValueError(f"unknown model format {fmt!r}")


def import_model(path: str, fmt: str, *, palm: str | None = None, normalise: bool = False,
                 unit: float | None = None, name: str | None = None) -> dict:
    """The spatial hand-file dict of the model file ``path`` (rules: :mod:`cagekit.spatial.importers.tree`)."""
    from cagekit.spatial.importers.tree import hand_dict

    tree = read_tree(path, fmt)
    return hand_dict(tree, palm=palm, normalise=normalise, unit=unit, name=name or Path(path).stem)


def load_model_ref(ref: str):
    """The :class:`~cagekit.spatial.model.SpatialHand` of ``mjcf:PATH`` or ``urdf:PATH``, normalised."""
    import warnings

    from cagekit.spatial.handschema import spatial_hand_from_dict
    from cagekit.spatial.importers.tree import ModelImportWarning

    fmt, path = ref.split(":", 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelImportWarning)  # defaults are stated by 'cagekit import'
        d = import_model(path, fmt, normalise=True)
    return spatial_hand_from_dict(d, source=ref)
