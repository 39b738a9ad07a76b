"""Read a URDF model into a :class:`~cagekit.spatial.importers.tree.Tree` with ``yourdfpy``.

No meshes are loaded (mesh files may be absent; collision geometry comes from box, sphere and cylinder
collision elements only).  URDF is already in the tree's form: the child link frame is the parent link
frame times the joint origin times the motion about (revolute, continuous) or along (prismatic) the axis.
Torques: the joint's ``effort`` limit when it is > 0.  Mimic joints become couplings (rule 3 of
:mod:`.tree`); floating and planar joints are refused.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cagekit.errors import UserError
from cagekit.spatial.importers.tree import Geom, Joint, Link, Tree

__all__ = ["read_urdf"]


def _yourdfpy():
    try:
        import yourdfpy
    except ImportError:  # pragma: no cover - the import extra
        raise UserError("reading URDF files needs yourdfpy: pip install 'cagekit[import]'") from None
    return yourdfpy


def read_urdf(path: str) -> Tree:
    """The kinematic tree of a URDF file (module docstring)."""
    yourdfpy = _yourdfpy()
    src = str(path)
    p = Path(path)
    if not p.is_file():
        raise UserError("URDF file not found" if not p.is_dir() else "is a directory, not a URDF file", source=src)
    try:
        from lxml import etree

        etree.parse(str(p))  # strict: yourdfpy itself would recover a truncated file
        u = yourdfpy.URDF.load(str(p), build_scene_graph=False, load_meshes=False, build_collision_scene_graph=False,
                               load_collision_meshes=False)
    except Exception as exc:  # lxml / yourdfpy raise several types for a malformed file
        msg = " ".join(str(exc).split())
        raise UserError(f"not a valid URDF model: {msg}", source=src) from None
    links = {}
    for name, link in u.link_map.items():
        L = Link(name)
        for c in link.collisions or []:
            T = np.eye(4) if c.origin is None else np.asarray(c.origin, dtype=float)
            g = c.geometry
            if g.box is not None:
                L.geoms.append(Geom("box", T, tuple(float(v) / 2 for v in g.box.size)))
            elif g.sphere is not None:
                L.geoms.append(Geom("sphere", T, (float(g.sphere.radius),)))
            elif g.cylinder is not None:
                L.geoms.append(Geom("cylinder", T, (float(g.cylinder.radius), float(g.cylinder.length) / 2)))
        links[name] = L
    joints, couplings = [], []
    children = set()
    for name, j in u.joint_map.items():
        if j.parent not in links or j.child not in links:
            raise UserError(f"joint {name!r} names a link that does not exist ({j.parent} -> {j.child})", source=src)
        if j.child in children:
            raise UserError(f"link {j.child!r} has two parent joints (a closed loop); cagekit models serial chains",
                            source=src)
        children.add(j.child)
        T = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
        if j.type == "fixed":
            joints.append(Joint(name, "F", j.parent, j.child, T))
            continue
        if j.type not in ("revolute", "continuous", "prismatic"):
            raise UserError(f"joint {name!r} is a {j.type} joint; cagekit imports revolute, continuous, prismatic "
                            "and fixed joints", source=src)
        lim = j.limit
        rng = None
        if j.type != "continuous" and lim is not None and lim.lower is not None and lim.upper is not None \
                and lim.lower < lim.upper:
            rng = (float(lim.lower), float(lim.upper))
        torque = float(lim.effort) if lim is not None and lim.effort and lim.effort > 0 else None
        joints.append(Joint(name, "R" if j.type in ("revolute", "continuous") else "P", j.parent, j.child, T, axis,
                            rng, torque))
        if j.mimic is not None:
            couplings.append((name, j.mimic.joint, float(j.mimic.multiplier or 1.0), float(j.mimic.offset or 0.0)))
    roots = [n for n in links if n not in children]
    root = roots[0] if len(roots) == 1 else None
    if root is None:
        raise UserError(f"the URDF has {len(roots)} root links ({', '.join(roots)}); expected one", source=src)
    return Tree(links, joints, root, couplings, [], src)
