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
from cagekit.spatial.importers.tree import Geom, Joint, Link, Tendon, Tree, _warn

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
    # torques from actuators on joints (rule 4); actuated fixed tendons (rule 3)
    OT, OA = mujoco.mjtObj.mjOBJ_TENDON, mujoco.mjtObj.mjOBJ_ACTUATOR
    torque, actuated = {}, set()
    tendon_names = [mujoco.mj_id2name(m, OT, t) or f"tendon{t}" for t in range(m.ntendon)]

    def tendon_joints(t):
        """[(joint name, coefficient)] of fixed tendon t, None for a spatial tendon."""
        adr, num = int(m.tendon_adr[t]), int(m.tendon_num[t])
        if any(m.wrap_type[w] != mujoco.mjtWrap.mjWRAP_JOINT for w in range(adr, adr + num)):
            return None
        return [(name(OJ, int(m.wrap_objid[w])), float(m.wrap_prm[w])) for w in range(adr, adr + num)]

    tendons = []
    for a in range(m.nu):
        aname = mujoco.mj_id2name(m, OA, a) or f"actuator{a}"
        force = (tuple(float(v) for v in m.actuator_forcerange[a]) if m.actuator_forcelimited[a] else None)
        if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
            j = int(m.actuator_trnid[a, 0])
            actuated.add(j)
            if force is not None:
                torque[j] = abs(float(m.actuator_gear[a, 0])) * float(np.max(np.abs(force)))
        elif m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_TENDON:
            t = int(m.actuator_trnid[a, 0])
            js = tendon_joints(t)
            if js is None:
                raise UserError(f"actuator {aname} drives the spatial tendon {tendon_names[t]} (routed over sites or "
                                "geoms); cagekit imports fixed tendons (joint coefficients) only", source=src)
            if force is None and m.tendon_actfrclimited[t]:
                force = tuple(float(v) for v in m.tendon_actfrcrange[t])
            tendons.append(Tendon(tendon_names[t], aname, js, float(m.actuator_gear[a, 0]), force,
                                  float(m.tendon_stiffness[t]), bool(m.tendon_limited[t])))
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
                                    np.asarray(m.jnt_axis[j], dtype=float), rng, torque.get(j),
                                    float(m.jnt_stiffness[j]), float(m.qpos_spring[m.jnt_qposadr[j]]),
                                    j in actuated))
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
    held = {}  # tendon name -> the equality that holds its length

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
            # MuJoCo: q1 - q1_0 = a0 + a1 (q2 - q2_0), the references at qpos0
            q01, q02 = float(m.qpos0[m.jnt_qposadr[j1]]), float(m.qpos0[m.jnt_qposadr[j2]])
            couplings.append((name(OJ, j1), name(OJ, j2), float(c[1]), float(q01 + c[0] - c[1] * q02)))
        elif et == mujoco.mjtEq.mjEQ_TENDON:
            couplings.append(_tendon_equality(m, e, ename, tendon_joints, tendon_names, held, src))
        else:
            raise UserError(f"{ename}: equality type {et} (flex) is not imported", source=src)
    for t in tendons:
        if t.name in held:
            raise UserError(f"actuator {t.actuator} drives the fixed tendon {t.name}, whose length the equality "
                            f"{held[t.name]} holds: not imported", source=src)
    driven = {t.name for t in tendons}
    for t, tn in enumerate(tendon_names):
        if tn not in driven and tn not in held and (m.tendon_stiffness[t] > 0 or m.tendon_limited[t]):
            what = " and ".join(w for w, on in (("stiffness", m.tendon_stiffness[t] > 0),
                                                ("length limit", m.tendon_limited[t])) if on)
            _warn(f"tendon {tn} (no actuator): its {what} is ignored (not part of cagekit's model)", src)
    if root is None:
        root = "world"
        links.setdefault("world", Link("world"))
    return Tree(links, joints, root, couplings, loops, src, tendons)


def _tendon_equality(m, e, ename, tendon_joints, tendon_names, held, src):
    """The joint coupling (a, b, ratio, offset), q_a = offset + ratio q_b, of a tendon equality (rule 3).

    MuJoCo holds L1 - L1_0 = a0 + a1 (L2 - L2_0) (L_0: the lengths at qpos0; without tendon2, L1 - L1_0 = a0).
    Over fixed tendons this is one linear equation sum_i w_i q_i = b; it is a coupling when it involves
    exactly two joints."""
    t1, t2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
    c = np.asarray(m.eq_data[e, :5], dtype=float)
    names = [tendon_names[t1]] + ([tendon_names[t2]] if t2 >= 0 else [])
    what = f"{ename}: the tendon equality of {' and '.join(names)}"
    if t2 >= 0 and np.any(np.abs(c[2:]) > 0):
        raise UserError(f"{what} is a nonlinear polynomial; only linear couplings are imported", source=src)
    w, q0 = {}, {}
    for t, scale in ((t1, 1.0), (t2, -float(c[1]))):
        if t < 0:
            continue
        js = tendon_joints(t)
        if js is None:
            raise UserError(f"{what}: {tendon_names[t]} is a spatial tendon; only fixed tendons are imported",
                            source=src)
        held[tendon_names[t]] = ename
        for jn, coef in js:
            w[jn] = w.get(jn, 0.0) + scale * coef
    jid = {jn: int(m.joint(jn).id) for jn in w}
    w = {jn: v for jn, v in w.items() if abs(v) > 1e-12}
    b = float(c[0]) + sum(v * float(m.qpos0[m.jnt_qposadr[jid[jn]]]) for jn, v in w.items())
    if len(w) != 2:
        kind = "holds joint" if len(w) == 1 else "couples joints"
        raise UserError(f"{what} {kind} {', '.join(w) or '(none)'}: cagekit couples two joints (q_a = offset + "
                        "ratio q_b); not imported", source=src)
    (a, wa), (bn, wb) = w.items()
    return (a, bn, -wb / wa, b / wa)
