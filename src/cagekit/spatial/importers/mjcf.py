"""Read an MJCF (MuJoCo XML) model into a :class:`~cagekit.spatial.importers.tree.Tree`, with MuJoCo's own
parser (``mujoco.MjSpec``).

Mesh geoms and mesh assets are removed before compiling (the mesh files may be absent; collision
geometry is taken from primitive geoms only, rule 5 of :mod:`.tree`); everything else (defaults,
classes, frames, ``autolimits``) is resolved by the MuJoCo compiler and read from the compiled model.

A body's joints turn about (hinge) or slide along (slide) their axes through their anchors (``jnt_pos``),
in order, as ``mj_kinematics`` applies them; the tree's link frame of a jointed body is its body frame
moved to the anchor of its last joint, so that its joint's motion is about the link origin.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cagekit.errors import UserError
from cagekit.spatial.importers.tree import Geom, Joint, Link, Tree

__all__ = ["read_mjcf", "compile_without_meshes"]


def _mujoco():
    try:
        import mujoco
    except ImportError:  # pragma: no cover - the sim extra
        raise UserError("reading MJCF files needs MuJoCo: pip install 'cagekit[sim]'") from None
    return mujoco


def compile_without_meshes(path: str):
    """(mujoco module, compiled MjModel) of the MJCF file ``path`` with its mesh geoms and assets removed."""
    mujoco = _mujoco()
    p = Path(path)
    if not p.is_file():
        raise UserError("MJCF file not found" if not p.is_dir() else "is a directory, not an MJCF file",
                        source=str(path))
    try:
        spec = mujoco.MjSpec.from_file(str(p))
        for g in list(spec.geoms):
            if g.type == mujoco.mjtGeom.mjGEOM_MESH:
                spec.delete(g)
        for m in list(spec.meshes):
            spec.delete(m)
        # the removed meshes may have carried the bodies' mass: bound it so that moving bodies compile
        spec.compiler.boundmass = max(spec.compiler.boundmass, 1e-3)
        spec.compiler.boundinertia = max(spec.compiler.boundinertia, 1e-7)
        model = spec.compile()
    except Exception as exc:  # MuJoCo reports every parse / compile error as one exception type or another
        msg = " ".join(str(exc).split())
        raise UserError(f"not a valid MJCF model: {msg}", source=str(path)) from None
    return mujoco, model


def _T(pos, quat=None) -> np.ndarray:
    T = np.eye(4)
    if quat is not None:
        w, x, y, z = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
        T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = pos
    return T


def read_mjcf(path: str) -> Tree:
    """The kinematic tree of an MJCF file (module docstring)."""
    mujoco, m = compile_without_meshes(path)
    src = str(path)

    def name(kind, i):
        return mujoco.mj_id2name(m, kind, i) or f"{'body' if kind == mujoco.mjtObj.mjOBJ_BODY else 'joint'}{i}"

    OB, OJ = mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_JOINT
    tops = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0]
    if len(tops) != 1:
        root = None
    else:
        root = name(OB, tops[0])
    # torques from actuators on joints (rule 4)
    torque = {}
    for a in range(m.nu):
        if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and m.actuator_forcelimited[a]:
            j = int(m.actuator_trnid[a, 0])
            torque[j] = abs(float(m.actuator_gear[a, 0])) * float(np.max(np.abs(m.actuator_forcerange[a])))
        elif m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_TENDON:
            t = int(m.actuator_trnid[a, 0])
            adr, num = m.tendon_adr[t], m.tendon_num[t]
            js = [name(OJ, int(m.wrap_objid[w])) for w in range(adr, adr + num)
                  if m.wrap_type[w] == mujoco.mjtWrap.mjWRAP_JOINT]
            tname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_TENDON, t) or f"tendon{t}"
            tendon_msg = (f"actuator {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or a} drives the fixed "
                          f"tendon {tname} over joints {', '.join(js)}: tendon-driven couplings are not imported")
            torque.setdefault("tendons", []).append(tendon_msg)
    for j in range(m.njnt):
        if j not in torque and m.jnt_actfrclimited[j]:
            torque[j] = float(np.max(np.abs(m.jnt_actfrcrange[j])))
    links = {}
    joints = []
    last_anchor = {0: np.zeros(3)}
    link_of = {}  # body id -> name of its last link
    for b in range(1, m.nbody):
        bname = name(OB, b)
        parent = int(m.body_parentid[b])
        T_body = _T(m.body_pos[b], m.body_quat[b])
        prev = link_of.get(parent, name(OB, parent) if parent else "world")
        if parent == 0:
            links.setdefault("world", Link("world"))
        pre = _T(-last_anchor.get(parent, np.zeros(3))) @ T_body
        adr, num = int(m.body_jntadr[b]), int(m.body_jntnum[b])
        anchor = np.zeros(3)
        if num == 0:
            links[bname] = Link(bname)
            joints.append(Joint(f"{bname}(fixed)", "F", prev, bname, pre))
            cur = bname
        else:
            cur = prev
            for k in range(num):
                j = adr + k
                jt = int(m.jnt_type[j])
                jname = name(OJ, j)
                if jt not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                    kind = {0: "free", 1: "ball"}.get(jt, str(jt))
                    raise UserError(f"joint {jname!r} is a {kind} joint; cagekit imports hinge and slide joints",
                                    source=src)
                p = np.asarray(m.jnt_pos[j], dtype=float)
                origin = (pre if k == 0 else _T(-anchor)) @ _T(p)
                lname = bname if k == num - 1 else f"{bname}#{k}"
                links[lname] = Link(lname)
                rng = tuple(float(v) for v in m.jnt_range[j]) if m.jnt_limited[j] else None
                joints.append(Joint(jname, "R" if jt == mujoco.mjtJoint.mjJNT_HINGE else "P", cur, lname, origin,
                                    np.asarray(m.jnt_axis[j], dtype=float), rng, torque.get(j)))
                cur, anchor = lname, p
        last_anchor[b] = anchor
        link_of[b] = cur
        for g in range(int(m.body_geomadr[b]), int(m.body_geomadr[b] + m.body_geomnum[b])):
            if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
                continue  # visual only
            gt = int(m.geom_type[g])
            kind = {mujoco.mjtGeom.mjGEOM_BOX: "box", mujoco.mjtGeom.mjGEOM_SPHERE: "sphere",
                    mujoco.mjtGeom.mjGEOM_CAPSULE: "capsule", mujoco.mjtGeom.mjGEOM_CYLINDER: "cylinder"}.get(gt)
            if kind is None:
                continue
            size = tuple(float(v) for v in m.geom_size[g][: {"box": 3, "sphere": 1}.get(kind, 2)])
            links[cur].geoms.append(Geom(kind, _T(-anchor) @ _T(m.geom_pos[g], m.geom_quat[g]), size))
    # closed loops and couplings (rule 3)
    loops, couplings = [], []

    def path_joints(b):
        out = []
        while b > 0:
            out += [name(OJ, j) for j in range(int(m.body_jntadr[b]), int(m.body_jntadr[b] + m.body_jntnum[b]))]
            b = int(m.body_parentid[b])
        return out

    for e in range(m.neq):
        if not m.eq_active0[e]:
            continue
        et = int(m.eq_type[e])
        ename = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_EQUALITY, e) or f"equality {e}"
        if et in (mujoco.mjtEq.mjEQ_CONNECT, mujoco.mjtEq.mjEQ_WELD):
            b1, b2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
            p1, p2 = path_joints(b1), path_joints(b2)
            loop = [j for j in p1 if j not in p2] + [j for j in p2 if j not in p1]
            kind = "connect" if et == mujoco.mjtEq.mjEQ_CONNECT else "weld"
            loops.append((f"{kind} equality {ename!r} joins bodies {name(OB, b1)} and {name(OB, b2)}", loop))
        elif et == mujoco.mjtEq.mjEQ_JOINT:
            j1, j2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
            c = np.asarray(m.eq_data[e, :5], dtype=float)
            if j2 < 0:
                raise UserError(f"{ename}: joint {name(OJ, j1)} is held at a constant; not imported", source=src)
            if np.any(np.abs(c[2:]) > 0):
                raise UserError(f"{ename}: joints {name(OJ, j1)} and {name(OJ, j2)} are coupled by a nonlinear "
                                "polynomial; only linear couplings are imported", source=src)
            couplings.append((name(OJ, j1), name(OJ, j2), float(c[1]), float(c[0])))
        else:
            raise UserError(f"{ename}: equality type {et} (tendon / flex) is not imported", source=src)
    if not loops and "tendons" in torque:
        raise UserError(torque["tendons"][0], source=src)
    if root is None:
        root = "world"
        links.setdefault("world", Link("world"))
    return Tree(links, joints, root, couplings, loops, src)
