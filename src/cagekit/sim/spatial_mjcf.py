"""MJCF export of spatial hands and solids (docs: The model, Spatial hands; Physics validation):
:func:`spatial_hand_mjcf`.

The MuJoCo world is cagekit's hand frame (palm in the plane z = 0, z toward the object); gravity is off.

* **Links** follow cagekit's spatial kinematics exactly: each finger is written as its general chain
  (:func:`cagekit.spatial.chain.dh_as_chain` for DH fingers), one body per joint placed at the joint's
  frame, the hinge / slide at the body origin along the joint axis.  A mirrored finger (y -> -y) is the
  chain conjugated by the reflection S = diag(1, -1, 1): frames S F S, points S p, slide axes S u and
  hinge axes -S u (a reflection reverses the sense of rotation), the same joint values.
* **Capsules**: every link segment is a capsule of the link's radius (at least ``MIN_RADIUS`` L, as MuJoCo
  needs a volume; the energy model's zero-radius segments are then slightly thicker); a DH slider of the
  current extension q is a fixed capsule [0, lo] on the parent and a moving one [q - (hi - lo), q]
  (their union is the slider when hi <= 2 lo, as in :mod:`cagekit.sim.mjcf`).  Links marked
  ``collide: false`` are drawn but do not collide.
* **Palm**: the plane z = 0; it and the fingers collide with the object only (the fingers are
  independent in the energy model).
* **Servos**: a force-limited position servo per motorised joint, limit tau K (the energy weight), gain
  kp = tau K / deadband, the planar export's damping and armature (:class:`cagekit.sim.params.SimParams`).
  Joints of one shared input (``shared_inputs``) each get a servo, commanded alike.
* **Coupled joints** (``follows = (k, ratio, offset)``, :mod:`cagekit.spatial.chain`): no servo; a joint
  equality ``f{k}_c{i}`` holds q_i = offset + ratio q_k (``polycoef="offset ratio 0 0 0"``, every joint's
  reference 0), so the driving joint's servo moves both and feels both joints' loads, as in the energy model.
* **Tendon-driven fingers** (a :class:`~cagekit.kinematics.model.Coupling` on the last two joints, as the
  planar export, :mod:`cagekit.sim.mjcf`): no servos on the pair; a torsion spring at each of its joints
  (``stiffness`` k, ``springref`` at the open stop); a fixed tendon ``f{k}_tendon`` of length
  r_p q_p + r_d q_d; one position servo on it that can only pull (force range [0, T], T the coupling's
  tension; kp = T / (deadband r_p)), so the tendon goes slack when the finger is more closed than commanded.
  Its ``ctrl`` is the tendon length: the input u in [0, 1] maps to r_p lo_p + r_d lo_d + u e_max
  (:func:`servo_commands`).  Lead joints keep their servos.  Actuators are in the order of cagekit's inputs
  (per finger: its motorised / lead joints, then its tendon).
* **Object**: a body on three slides (x, y, z) and a ball joint (box or sphere), mass m and inertia m rho^2
  (rho = :attr:`Solid.radius`), the
  viscous drag c on translations and c rho^2 on rotations (isotropic in the 6-D field metric), and a weld
  to a mocap body ``holder`` (off by default) that holds it while the fingers close.
* **Friction**: Coulomb ``friction`` on every object contact (elliptic cones; frictionless at 0).

Units: the hand file's; L = the longest finger's reach bound and F0 = the largest tau K / L (revolute) or
tau K (prismatic) of a motorised joint, or T r / L of a tendon, scale the dynamics parameters as in the
planar export.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from cagekit.sim.mjcf import _f, _vec
from cagekit.sim.params import SimParams

__all__ = ["spatial_hand_mjcf", "spatial_finger_length", "spatial_force_scale", "as_chain", "MIN_RADIUS",
           "joint_name", "hand_joint_names", "tendon_name", "actuator_names", "motorised", "chain_config", "servo_commands",
           "tendon_offset", "OBJECT_JOINT"]

#: Smallest capsule radius written, in finger lengths.
MIN_RADIUS = 0.005
OBJECT_JOINT = "object_rot"  # the ball joint; slides object_x, _y, _z
_S = np.diag([1.0, -1.0, 1.0])


def joint_name(k: int, i: int, hand=None) -> str:
    """Joint i (chain index: coupled joints included) of finger k: its own name in ``hand``
    (:func:`hand_joint_names`), or ``f{k}_j{i}`` (no hand given)."""
    return f"f{k}_j{i}" if hand is None else hand_joint_names(hand)[k][i]


def hand_joint_names(hand) -> tuple:
    """Per finger, the exported names of its chain joints: each joint's own name (a general chain's ``name``,
    a DH finger's ``joint_names``, an imported model's joint names) where it is non-empty, distinct within the
    hand and not a name the export uses otherwise (the object's joints, ``f{k}_j{i}``); else ``f{k}_j{i}``."""
    raw = [[j.name for j in as_chain(f).joints] for f in hand.fingers]
    flat = [n for names in raw for n in names if n]
    generated = {f"f{k}_j{i}" for k, names in enumerate(raw) for i in range(len(names))}
    reserved = {"object_x", "object_y", "object_z", OBJECT_JOINT} | generated
    ok = {n for n in flat if flat.count(n) == 1 and n not in reserved}
    return tuple(tuple(n if n in ok else f"f{k}_j{i}" for i, n in enumerate(names)) for k, names in enumerate(raw))


def tendon_name(k: int) -> str:
    return f"f{k}_tendon"


def as_chain(finger):
    """The finger's kinematics as a general chain (:mod:`cagekit.spatial.chain`; a tendon finger's joints
    without their coupling)."""
    from cagekit.spatial.chain import ChainFinger, dh_as_chain

    if isinstance(finger, ChainFinger):
        return finger
    if finger.coupling is not None:
        finger = replace(finger, coupling=None)
    return dh_as_chain(finger)


def motorised(finger) -> tuple:
    """Chain indices of the joints with a servo of their own: not coupled (``follows``), not a tendon pair."""
    from cagekit.spatial.chain import ChainFinger

    if isinstance(finger, ChainFinger):
        return finger.motorised
    return tuple(range(finger.n_lead))


def actuator_names(k: int, finger, names=None) -> list:
    """Finger k's actuators in the order of its inputs: its motorised joints' servos, then its tendon's
    (``names``: the finger's joint names, :func:`hand_joint_names`; default ``f{k}_j{i}``)."""
    out = [f"a_{names[i] if names is not None else joint_name(k, i)}" for i in motorised(finger)]
    if finger.coupling is not None:
        out.append(f"a_{tendon_name(k)}")
    return out


def chain_config(finger, q) -> np.ndarray:
    """Every chain joint's value (..., n_chain) of finger configurations q (..., n_joints)."""
    from cagekit.spatial.chain import ChainFinger

    if isinstance(finger, ChainFinger):
        return finger.joint_values(q)
    return np.asarray(q, dtype=float)


def tendon_offset(finger) -> float:
    """MuJoCo's length of a tendon finger's fixed tendon at the open stops, r_p lo_p + r_d lo_d."""
    rp, rd = finger.coupling.pulley_radii
    lo = finger.lo
    return float(rp * lo[-2] + rd * lo[-1])


def servo_commands(finger, inputs) -> np.ndarray:
    """MuJoCo ``ctrl`` of the finger's actuators (:func:`actuator_names`) for its cagekit inputs
    (n_actuators,): set points as they are; a tendon input u becomes the tendon length (module docstring)."""
    from cagekit.kinematics.tendon import tendon_range

    u = np.asarray(inputs, dtype=float).copy()
    if finger.coupling is not None:
        u[-1] = tendon_offset(finger) + u[-1] * tendon_range(finger.planar_tendon_finger())
    return u


def _hold_commands(finger, q) -> list:
    """``ctrl`` that holds configuration q (n_joints,): motorised joints at their values, the tendon at its
    length there."""
    q = np.asarray(q, dtype=float)
    out = [float(v) for v in chain_config(finger, q)[list(motorised(finger))]]
    if finger.coupling is not None:
        rp, rd = finger.coupling.pulley_radii
        out.append(float(rp * q[-2] + rd * q[-1]))
    return out


def spatial_finger_length(hand) -> float:
    """L: the longest finger's chain length (sum of its joints' reach bounds)."""
    return float(max(sum(j.reach for j in as_chain(f).joints) for f in hand.fingers))


def spatial_force_scale(hand) -> float:
    """F0: the largest tau K / L (revolute) or tau K (prismatic) of a motorised joint, T max(r) / L of a tendon."""
    L = spatial_finger_length(hand)
    out = []
    for f in hand.fingers:
        c = as_chain(f)
        out += [c.joints[i].weight / L if c.joints[i].type == "R" else c.joints[i].weight for i in motorised(f)]
        if f.coupling is not None:
            out.append(f.coupling.tension * max(f.coupling.pulley_radii) / L)
    return float(max(out))


def _quat(R: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return np.array([w, x, y, z])


def _finger_xml(k: int, f, params: SimParams, L: float, acts: list, link_mass: float, eqs: list,
                tendons: list, names) -> list[str]:
    c = as_chain(f)

    def joint_name(_k, i):  # the hand's names (hand_joint_names)
        return names[i]

    S = _S if c.mirror else np.eye(3)
    rmin = MIN_RADIUS * L
    out, close = [], []
    ind = "    "
    servos = set(motorised(f))
    pair = {}  # chain index -> (pulley radius, stiffness) of a tendon joint
    if f.coupling is not None:
        n = c.n_chain
        pair = {n - 2 + m: (f.coupling.pulley_radii[m], f.coupling.stiffness[m]) for m in range(2)}
    for i, j in enumerate(c.joints):
        F = c.base @ j.frame if i == 0 else j.frame
        R, t = S @ F[:3, :3] @ S, S @ F[:3, 3]
        u = S @ j.axis
        r = max(c.link_radius_of(i), rmin)
        col = 'contype="2" conaffinity="0"' if j.collide else 'contype="0" conaffinity="0"'
        style = f'{col} friction="{_f(params.friction)} 0.005 0.0001" rgba="0.35 0.45 0.75 1"'
        slider = j.type == "P" and j.slider and j.collide
        if slider:  # the fixed part [0, lo] of the slider, on the parent
            lo, hi = j.range
            out.append(f'{ind}<geom name="f{k}_s{i}_fixed" type="capsule" fromto="{_vec(*t, *(t + lo * (R @ u)))}" '
                       f'size="{_f(r)}" {style}/>')
        out.append(f'{ind}<body name="f{k}_b{i}" pos="{_vec(*t)}" quat="{_vec(*_quat(R))}">')
        I = link_mass * (0.1 * L) ** 2
        out.append(f'{ind}  <inertial pos="0 0 0" mass="{_f(link_mass)}" diaginertia="{_vec(I, I, I)}"/>')
        # the joint's torque scale: its own motor's, its driver's (a coupled joint), the tendon's T r
        w = j.weight if j.follows is None else c.joints[j.follows[0]].weight
        spring = ""
        if i in pair:
            w = f.coupling.tension * pair[i][0]
            spring = (f' stiffness="{_f(pair[i][1])}" springref="{_f(j.range[0])}" '
                      f'solreflimit="{_vec(*params.solref)}"')
        if j.type == "R":
            out.append(f'{ind}  <joint name="{joint_name(k, i)}" type="hinge" axis="{_vec(*(-u if c.mirror else u))}" '
                       f'range="{_vec(*j.range)}" damping="{_f(params.joint_damping * w)}" '
                       f'armature="{_f(w * params.armature_time ** 2)}"{spring}/>')
        else:
            out.append(f'{ind}  <joint name="{joint_name(k, i)}" type="slide" axis="{_vec(*u)}" '
                       f'range="{_vec(*j.range)}" damping="{_f(params.joint_damping * w / L)}" '
                       f'armature="{_f(w * params.armature_time ** 2 / L)}"/>')
        if i in servos:
            kp = j.weight / (params.deadband * (1.0 if j.type == "R" else L))
            acts.append(f'<position name="a_{joint_name(k, i)}" joint="{joint_name(k, i)}" kp="{_f(kp)}" '
                        f'kv="{_f(kp * params.servo_damping_time)}" forcelimited="true" '
                        f'forcerange="{_vec(-j.weight, j.weight)}"/>')
        elif j.follows is not None:
            k0, ratio, offset = j.follows
            eqs.append(f'<joint name="f{k}_c{i}" joint1="{joint_name(k, i)}" joint2="{joint_name(k, k0)}" '
                       f'polycoef="{_vec(offset, ratio, 0, 0, 0)}" solref="{_vec(*params.solref)}" '
                       f'solimp="{_vec(*params.solimp)}"/>')
        P = c.link_points(i)
        for m, (a, b) in enumerate(zip(P[:-1], P[1:])):
            if np.linalg.norm(b - a) > 0:
                out.append(f'{ind}  <geom name="f{k}_l{i}_{m}" type="capsule" fromto="{_vec(*(S @ a), *(S @ b))}" '
                           f'size="{_f(r)}" {style}/>')
        if slider:  # the moving part [q - (hi - lo), q]
            out.append(f'{ind}  <geom name="f{k}_s{i}" type="capsule" fromto="{_vec(*(-(hi - lo) * u), 0, 0, 0)}" '
                       f'size="{_f(r)}" {style}/>')
        close.append(f"{ind}</body>")
        ind += "  "
    if f.coupling is not None:  # the tendon over the pair and its pull-only servo
        from cagekit.kinematics.tendon import tendon_range

        (rp, rd), T = f.coupling.pulley_radii, f.coupling.tension
        ip, id_ = sorted(pair)
        tendons.append(f'<fixed name="{tendon_name(k)}"><joint joint="{joint_name(k, ip)}" coef="{_f(rp)}"/>'
                       f'<joint joint="{joint_name(k, id_)}" coef="{_f(rd)}"/></fixed>')
        e0, e_max = tendon_offset(f), tendon_range(f.planar_tendon_finger())
        kp = T / (params.deadband * rp)  # saturates at the excursion of `deadband` rad of the proximal joint
        acts.append(f'<position name="a_{tendon_name(k)}" tendon="{tendon_name(k)}" kp="{_f(kp)}" '
                    f'kv="{_f(kp * params.servo_damping_time)}" ctrllimited="true" '
                    f'ctrlrange="{_vec(e0, e0 + e_max)}" forcelimited="true" forcerange="{_vec(0, T)}"/>')
    return out + close[::-1]


def spatial_hand_mjcf(hand, solid, params: SimParams | None = None, pose=None, config=None) -> str:
    """MJCF text of the spatial ``hand`` with ``solid`` as a free body (module docstring).

    ``pose`` (6,): the object pose of the keyframe ``start`` (default: above the palm centre, one side up);
    ``config``: per-finger joint values of the keyframe (default open).
    """
    params = SimParams() if params is None else params
    L = spatial_finger_length(hand)
    F0 = spatial_force_scale(hand)
    rho = solid.radius
    c = F0 / L * params.drag_time
    m = c * params.object_time
    acts: list = []
    eqs: list = []
    tendons: list = []
    body = []
    names = hand_joint_names(hand)
    for k, f in enumerate(hand.fingers):
        body += _finger_xml(k, f, params, L, acts, params.link_mass * m, eqs, tendons, names[k])
    kind, hx, hy, hz, r = (float(v) for v in solid.params)
    contact = f'solref="{_vec(*params.solref)}" solimp="{_vec(*params.solimp)}"'
    fr = f'friction="{_f(params.friction)} 0.005 0.0001"'
    cond = 'condim="1"' if params.friction == 0 else 'condim="3"'
    geom = (f'type="box" size="{_vec(hx, hy, hz)}"' if kind == 0 else f'type="sphere" size="{_f(r)}"')
    if pose is None:
        pose = np.array([0.0, 0.0, float(np.max(np.abs(solid.params[1:4]))) + 0.5 * L, 0, 0, 0])
    from cagekit.spatial.objects import rotation_matrix

    pose = np.asarray(pose, dtype=float)
    qo = _quat(rotation_matrix(pose[3:]))
    qpos, ctrl = [], []
    for f, cfg in zip(hand.fingers, config if config is not None else [f.lo for f in hand.fingers]):
        qpos += list(chain_config(f, cfg))
        ctrl += _hold_commands(f, cfg)  # the servos hold the keyframe's finger configuration
    qpos += list(pose[:3]) + list(qo)
    px, py = hand.palm
    reach = L + max(px, py)
    I = m * rho ** 2
    acts_xml = "\n    ".join(acts)
    body_xml = "\n".join(body)
    eqs_xml = "".join(f"\n    {e}" for e in eqs)
    tendons_xml = ("<tendon>\n    " + "\n    ".join(tendons) + "\n  </tendon>\n  ") if tendons else ""
    return f"""<mujoco model="cagekit {hand.name} + {solid.spec}">
  <!-- Written by cagekit (cagekit.sim.spatial_mjcf).  World = cagekit's hand frame (palm z = 0, z toward the
       object), gravity off; lengths in the hand file's units (finger length L = {_f(L)}); friction
       {_f(params.friction)}; position servos force limited to tau K, tendon servos to [0, T]. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_f(params.timestep)}" gravity="0 0 0" integrator="Euler" cone="elliptic"/>
  <worldbody>
    <light pos="0 0 {_f(4 * reach)}" dir="0 0 -1" directional="true"/>
    <geom name="palm" type="plane" size="{_vec(reach, reach, 0.1)}" contype="2" conaffinity="0" {contact} {fr}
          rgba="0.3 0.3 0.3 0.5"/>
    <geom name="palm_face" type="box" pos="0 0 {_f(-0.01 * L)}" size="{_vec(px, py, 0.01 * L)}" contype="0"
          conaffinity="0" rgba="0.3 0.3 0.3 1"/>
{body_xml}
    <body name="object">
      <joint name="object_x" type="slide" axis="1 0 0" damping="{_f(c)}"/>
      <joint name="object_y" type="slide" axis="0 1 0" damping="{_f(c)}"/>
      <joint name="object_z" type="slide" axis="0 0 1" damping="{_f(c)}"/>
      <joint name="{OBJECT_JOINT}" type="ball" damping="{_f(c * rho ** 2)}"/>
      <inertial pos="0 0 0" mass="{_f(m)}" diaginertia="{_vec(I, I, I)}"/>
      <geom name="object" {geom} contype="1" conaffinity="2" {cond} {contact} {fr} rgba="0.85 0.35 0.2 1"/>
    </body>
    <body name="holder" mocap="true" pos="{_vec(*pose[:3])}" quat="{_vec(*qo)}"/>
  </worldbody>
  <equality>
    <!-- off by default: hold the object while the fingers close (cagekit.sim.spatial_engine) -->
    <weld name="hold" body1="object" body2="holder" relpose="0 0 0 1 0 0 0" active="false"
          solref="{_vec(*params.solref)}"/>{eqs_xml}
  </equality>
  {tendons_xml}<actuator>
    {acts_xml}
  </actuator>
  <keyframe>
    <key name="start" qpos="{_vec(*qpos)}" ctrl="{_vec(*ctrl)}" mpos="{_vec(*pose[:3])}" mquat="{_vec(*qo)}"/>
  </keyframe>
</mujoco>
"""
