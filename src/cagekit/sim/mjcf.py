"""MJCF export of planar hands and objects (docs: The model, Physics validation).

The hand lies in the horizontal plane z = 0 of the MuJoCo world (x along the palm, y out of it,
exactly cagekit's hand frame); gravity is off.  What the export contains:

* **Links** follow cagekit's planar kinematics exactly (:func:`cagekit.kinematics.finger_points`;
  the sites ``f{k}_p{i}`` sit on its joint positions).  A revolute joint is a hinge about z; a
  prismatic joint is a slide along its fixed direction phi (before the first revolute joint along
  ``pi - phi`` in the palm's frame, as in :mod:`cagekit.kinematics.model`).  A left finger is the
  right-finger chain inside a body turned by pi about y, which mirrors the plane about the y axis
  and turns every hinge axis to -z, so its joints close clockwise with positive displacements.
* **Thickness**: every link is a capsule of diameter ``thickness`` (a fraction of the finger length
  L) around the model's zero-thickness segment.  A prismatic link (the slider of the current
  extension a, from the previous joint to a along phi) is a fixed capsule [0, lo] on the parent plus
  a moving capsule [a - (hi - lo), a] on the slider; their union is exactly [0, a] whenever
  hi <= 2 lo (the default range [l/2, l]).  Otherwise the moving part also reaches behind the joint
  by (hi - lo) - a.  For a proximal (palm) slider with its base on the palm that part lies in the
  palm, y <= 0, and its capsule reaches no higher than the palm face: it can touch the object only
  where the object touches the palm.
* **Palm**: a plane with normal +y at y = r (r the link radius), so the palm is as thick as the
  links.  The contact geometry is then exactly that of the energy model for the object inflated by
  r (:func:`contact_shape`): a capsule of radius r touches the object when its segment touches the
  inflated object, and the object clears the palm when the inflated object clears y = 0.
* **Servos**: each joint has a ``position`` actuator of high gain kp = tau K / deadband whose force
  is limited (``forcelimited``/``forcerange``) to the motor's: tau for a revolute joint, tau K (the
  rack force of a pinion of radius 1/K) for a prismatic one.  Beyond the deadband it is the
  constant-torque back-drivable servo of the documentation (The model, The energy forward model).  Joint ranges are the hard stops.
* **Tendon-driven fingers** (a :class:`~cagekit.kinematics.model.Coupling`, the documentation (The model, Under-actuated fingers and passive caging)): no
  joint servos; a torsion spring at each joint (``stiffness`` k, ``springref`` at the open stop), a
  fixed tendon of length r_p theta_p + r_d theta_d (the pulleys' exact kinematics) and one
  position servo on it that can only pull (force range [0, T], T the coupling's tension): the
  tendon goes slack when the finger is more closed than commanded.  Its ``ctrl`` is the tendon
  length; the hand input u in [0, 1] maps to r_p lo_p + r_d lo_d + u e_max (:func:`servo_commands`).
* **Object**: a free body constrained to the hand plane by slide x, slide y and hinge z joints
  (qpos = the pose (x, y, beta)).  Discs are spheres centred in the plane (their section is the
  disc); rectangles are boxes and other convex polygons are prisms (convex meshes).  Its mass,
  rotational inertia and the viscous drag of the supporting table are made isotropic in
  (x, y, rho beta), the metric of the energy field (rho = the object's radius, see
  :mod:`cagekit.energy.field`), so that a force w moves it along w.
* **Integrator**: MuJoCo's semi-implicit Euler (joint damping and the table's drag implicit), step
  1 ms.
* **Contacts**: fingers and the palm collide with the object only (the energy model's fingers are
  independent and do not touch each other or the palm).  Coulomb friction ``friction`` on every
  object contact (elliptic cones, condim 3; condim 1, frictionless, at friction 0).

Units: normalised by the finger length L (:func:`finger_length`) and the force scale
F0 = max(tau K / L for revolute joints, tau K for prismatic ones), so physical hand files work
unchanged; time in seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cagekit.geometry.shapes import Shape
from cagekit.kinematics.model import Finger, Hand
from cagekit.sim.contact import contact_shape
from cagekit.sim.params import SimParams
from cagekit.sim.scales import finger_length, force_scale, servo_commands, tendon_offset

__all__ = ["SimParams", "hand_mjcf", "contact_shape", "finger_length", "force_scale", "servo_commands",
           "tendon_offset", "MjcfNames"]


@dataclass(frozen=True)
class MjcfNames:
    """Names used in the export: joints ``f{k}_j{i}``, actuators ``f{k}_a{i}`` (one ``f{k}_a0`` on the
    tendon ``f{k}_tendon`` of a coupled finger), sites ``f{k}_p{i}`` (i = 0 the base), link geoms
    ``f{k}_g{i}`` (and ``f{k}_g{i}_fixed``), object joints and geoms."""

    object_joints: tuple = ("obj_x", "obj_y", "obj_b")
    hold_constraints: tuple = ("hold_x", "hold_y", "hold_b")
    object_body: str = "object"
    palm_geom: str = "palm"

    @staticmethod
    def joint(k: int, i: int) -> str:
        return f"f{k}_j{i}"

    @staticmethod
    def actuator(k: int, i: int) -> str:
        return f"f{k}_a{i}"

    @staticmethod
    def site(k: int, i: int) -> str:
        return f"f{k}_p{i}"

    @staticmethod
    def tendon(k: int) -> str:
        return f"f{k}_tendon"


# --- writer -------------------------------------------------------------------------------------
def _f(v: float) -> str:
    return f"{float(v):.10g}"


def _vec(*vs) -> str:
    return " ".join(_f(v) for v in vs)


def _rect_box(poly) -> tuple | None:
    """(cx, cy, half_w, half_h, angle) when the convex polygon is a rectangle, else None."""
    v = np.asarray(poly, dtype=float)
    if len(v) != 4:
        return None
    e = np.roll(v, -1, axis=0) - v
    for i in range(4):
        if abs(float(np.dot(e[i], e[(i + 1) % 4]))) > 1e-9 * max(1.0, float(np.dot(e[i], e[i]))):
            return None
    c = v.mean(axis=0)
    return (float(c[0]), float(c[1]), 0.5 * math.hypot(*e[0]), 0.5 * math.hypot(*e[1]),
            math.atan2(e[0][1], e[0][0]))


class _Writer:
    def __init__(self, hand: Hand, shape: Shape, params: SimParams):
        self.hand, self.shape, self.p = hand, shape, params
        self.L = finger_length(hand)
        self.F0 = force_scale(hand)
        self.r = 0.5 * params.thickness * self.L
        self.c = self.F0 / self.L * params.drag_time
        self.m = self.c * params.object_time
        # The metric of the field: rho of the object the energy model sees.
        self.rho = contact_shape(shape, self.r).radius
        self.assets: list[str] = []
        self.actuators: list[str] = []
        self.tendons: list[str] = []
        mu = params.friction
        self.condim = 1 if mu == 0 else 3
        self.contact = (f'friction="{_vec(mu, 0, 0)}" condim="{self.condim}" solref="{_vec(*params.solref)}" '
                        f'solimp="{_vec(*params.solimp)}"')

    # fingers and the palm: contype 2 / conaffinity 1; the object: contype 1 / conaffinity 2, so
    # only object pairs collide.
    def link_geom(self, name, a, b, rgba="0.35 0.45 0.75 1") -> str:
        return (f'<geom name="{name}" type="capsule" fromto="{_vec(a[0], a[1], 0, b[0], b[1], 0)}" '
                f'size="{_f(self.r)}" mass="{_f(self.p.link_mass * self.m)}" contype="2" conaffinity="1" '
                f'{self.contact} rgba="{rgba}"/>')

    def finger(self, k: int, f: Finger) -> list[str]:
        types, lengths, angles, base_r, sign = f.kernel_arrays()
        lines: list[str] = []
        ind = "  " if sign < 0 else ""
        if sign < 0:
            lines.append(f'<body name="f{k}_mirror" quat="0 0 1 0">')
        lines.append(f'{ind}<site name="{MjcfNames.site(k, 0)}" pos="{_vec(base_r[0], base_r[1], 0)}" '
                     f'size="{_f(1.5 * self.r)}" rgba="0.2 0.2 0.2 1"/>')
        parent_point = (float(base_r[0]), float(base_r[1]))  # joint position in the parent body frame
        opened = 0
        palm = True
        for i, j in enumerate(f.joints):
            lo, hi = j.range
            w = j.weight
            name = MjcfNames.joint(k, i)
            if f.coupling is not None:  # the joint's torque scale: what the tendon can apply there
                w = f.coupling.tension * f.coupling.pulley_radii[i]
            if j.type == "R":
                spring = ""
                if f.coupling is not None:  # torsion spring at rest at the open stop
                    spring = f' stiffness="{_f(f.coupling.stiffness[i])}" springref="{_f(lo)}"'
                lines.append(f'{ind}<body name="f{k}_l{i}" pos="{_vec(*parent_point, 0)}">')
                lines.append(f'{ind}  <joint name="{name}" type="hinge" axis="0 0 1" limited="true" '
                             f'range="{_vec(lo, hi)}" damping="{_f(self.p.joint_damping * w)}" '
                             f'armature="{_f(w * self.p.armature_time ** 2)}"{spring}/>')
                lines.append(ind + "  " + self.link_geom(f"f{k}_g{i}", (0, 0), (j.length, 0)))
                lines.append(f'{ind}  <site name="{MjcfNames.site(k, i + 1)}" pos="{_vec(j.length, 0, 0)}" '
                             f'size="{_f(1.5 * self.r)}" rgba="0.2 0.2 0.2 1"/>')
                parent_point = (j.length, 0.0)
                palm = False
                kp = w / self.p.deadband
            else:
                # Direction in the parent frame: pi - phi while still in the palm, phi after a revolute joint.
                d_ang = math.pi - j.angle if palm else j.angle
                d = (math.cos(d_ang), math.sin(d_ang))
                if lo > 1e-12:  # fixed part [0, lo] on the parent body
                    a = parent_point
                    b = (a[0] + lo * d[0], a[1] + lo * d[1])
                    lines.append(ind + self.link_geom(f"f{k}_g{i}_fixed", a, b))
                s = max(hi - lo, 0.0)
                if palm:
                    lines.append(f'{ind}<body name="f{k}_l{i}" pos="{_vec(*parent_point, 0)}">')
                    axis = (d[0], d[1])
                else:
                    lines.append(f'{ind}<body name="f{k}_l{i}" pos="{_vec(*parent_point, 0)}" '
                                 f'euler="0 0 {_f(j.angle)}">')
                    axis = (1.0, 0.0)
                lines.append(f'{ind}  <joint name="{name}" type="slide" axis="{_vec(axis[0], axis[1], 0)}" '
                             f'limited="true" range="{_vec(lo, hi)}" '
                             f'damping="{_f(self.p.joint_damping * w / self.L)}" '
                             f'armature="{_f(w * self.p.armature_time ** 2 / self.L)}"/>')
                if s > 1e-12:
                    lines.append(ind + "  " + self.link_geom(f"f{k}_g{i}", (-s * axis[0], -s * axis[1]), (0, 0),
                                                            rgba="0.45 0.6 0.8 1"))
                else:  # a slider without travel: a massless body still needs inertia
                    lines.append(f'{ind}  <inertial pos="0 0 0" mass="{_f(self.p.link_mass * self.m)}" '
                                 f'diaginertia="1e-6 1e-6 1e-6"/>')
                lines.append(f'{ind}  <site name="{MjcfNames.site(k, i + 1)}" pos="0 0 0" size="{_f(1.5 * self.r)}" '
                             f'rgba="0.2 0.2 0.2 1"/>')
                parent_point = (0.0, 0.0)
                kp = w / (self.p.deadband * self.L)
            ind += "  "
            opened += 1
            if f.coupling is not None:
                continue
            # Force limit: the motor torque tau through the transmission: tau K (= tau for revolute joints).
            self.actuators.append(
                f'<position name="{MjcfNames.actuator(k, i)}" joint="{name}" kp="{_f(kp)}" '
                f'kv="{_f(kp * self.p.servo_damping_time)}" '
                f'ctrllimited="true" ctrlrange="{_vec(lo, hi)}" forcelimited="true" '
                f'forcerange="{_vec(-w, w)}"/>')
        for _ in range(opened):
            ind = ind[:-2]
            lines.append(f"{ind}</body>")
        if sign < 0:
            lines.append("</body>")
        if f.coupling is not None:
            self.tendon(k, f)
        return lines

    def tendon(self, k: int, f: Finger) -> None:
        """A coupled finger's tendon: a fixed tendon of length r_p theta_p + r_d theta_d (pulleys of
        constant radius) and a position servo that can only pull, with at most the motor's tension."""
        from cagekit.kinematics.tendon import tendon_range

        (rp, rd), T = f.coupling.pulley_radii, f.coupling.tension
        e0, e_max = tendon_offset(f), tendon_range(f)
        self.tendons.append(f'<fixed name="{MjcfNames.tendon(k)}"><joint joint="{MjcfNames.joint(k, 0)}" '
                            f'coef="{_f(rp)}"/><joint joint="{MjcfNames.joint(k, 1)}" coef="{_f(rd)}"/></fixed>')
        kp = T / (self.p.deadband * rp)  # saturates at the excursion of `deadband` rad of the proximal joint
        self.actuators.append(
            f'<position name="{MjcfNames.actuator(k, 0)}" tendon="{MjcfNames.tendon(k)}" kp="{_f(kp)}" '
            f'kv="{_f(kp * self.p.servo_damping_time)}" ctrllimited="true" ctrlrange="{_vec(e0, e0 + e_max)}" '
            f'forcelimited="true" forcerange="{_vec(0, T)}"/>')

    def object(self, pose) -> list[str]:
        h = 0.5 * self.p.height * self.L
        I = self.m * self.rho ** 2
        out = ['<body name="object" pos="0 0 0">',
               f'  <joint name="obj_x" type="slide" axis="1 0 0" damping="{_f(self.c)}"/>',
               f'  <joint name="obj_y" type="slide" axis="0 1 0" damping="{_f(self.c)}"/>',
               f'  <joint name="obj_b" type="hinge" axis="0 0 1" damping="{_f(self.c * self.rho ** 2)}"/>',
               f'  <inertial pos="0 0 0" mass="{_f(self.m)}" diaginertia="{_vec(I, I, I)}"/>']
        style = f'contype="1" conaffinity="2" {self.contact} rgba="0.85 0.35 0.2 1"'
        for i, (cx, cy, rad) in enumerate(self.shape.discs):
            out.append(f'  <geom name="obj_d{i}" type="sphere" pos="{_vec(cx, cy, 0)}" size="{_f(rad)}" {style}/>')
        for i, poly in enumerate(self.shape.polys):
            box = _rect_box(poly)
            if box is not None:
                cx, cy, hw, hh, ang = box
                out.append(f'  <geom name="obj_p{i}" type="box" pos="{_vec(cx, cy, 0)}" euler="0 0 {_f(ang)}" '
                           f'size="{_vec(hw, hh, h)}" {style}/>')
            else:
                verts = " ".join(_vec(x, y, z) for z in (-h, h) for x, y in poly)
                self.assets.append(f'<mesh name="obj_mesh{i}" vertex="{verts}"/>')
                out.append(f'  <geom name="obj_p{i}" type="mesh" mesh="obj_mesh{i}" {style}/>')
        out.append("</body>")
        return out

    def xml(self, pose, setpoint) -> str:
        hand, p = self.hand, self.p
        fingers = []
        for k, f in enumerate(hand.fingers):
            fingers += self.finger(k, f)
        obj = self.object(pose)
        reach = max(abs(f.base[0]) + sum(j.length for j in f.joints) for f in hand.fingers)
        pw = hand.palm_width if hand.palm_width else 2 * max(abs(f.base[0]) for f in hand.fingers)
        # Keyframe: object at the pose, fingers open, servos commanded to the set point.
        qpos = []
        for f in hand.fingers:
            qpos += list(f.lo)
        qpos += list(pose)
        ctrl = list(servo_commands(hand, setpoint if setpoint is not None else hand.lo))
        body = "\n    ".join(fingers + obj)
        assets = "\n    ".join(self.assets)
        acts = "\n    ".join(self.actuators)
        tendons = ("<tendon>\n    " + "\n    ".join(self.tendons) + "\n  </tendon>\n  ") if self.tendons else ""
        return f"""<mujoco model="cagekit {hand.name} + {self.shape.spec}">
  <!-- Written by cagekit (cagekit.sim.mjcf).  Hand plane z = 0 (horizontal, gravity off); lengths in
       the hand file's units (finger length L = {_f(self.L)}); link thickness {_f(2 * self.r)}; friction
       {_f(p.friction)}.  Position servos are force limited to the motor torque (x transmission for
       prismatic joints).  The palm face sits at y = {_f(self.r)} (the link radius): the energy model
       sees the same contacts for the object inflated by that radius. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_f(p.timestep)}" gravity="0 0 0" integrator="Euler" cone="elliptic"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.93 0.93 0.93" rgb2="0.86 0.86 0.86" width="64"
             height="64"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
    {assets}
  </asset>
  <worldbody>
    <light pos="0 {_f(0.5 * reach)} {_f(4 * reach)}" dir="0 0 -1" directional="true" diffuse="0.55 0.55 0.55"/>
    <camera name="top" pos="0 {_f(0.42 * reach)} {_f(1.55 * reach)}" xyaxes="1 0 0 0 1 0" fovy="50"/>
    <geom name="table" type="plane" pos="0 {_f(0.5 * reach)} {_f(-0.6 * p.height * self.L)}"
          size="{_vec(1.5 * reach, 1.5 * reach, 0.1)}" material="grid" contype="0" conaffinity="0"/>
    <geom name="palm" type="plane" pos="0 {_f(self.r)} 0" zaxis="0 1 0"
          size="{_vec(1.5 * reach, self.p.height * self.L, 0.1)}" contype="2" conaffinity="1" {self.contact}
          rgba="0.3 0.3 0.3 0.4"/>
    <geom name="palm_body" type="box" pos="0 {_f(-0.04 * self.L)} 0"
          size="{_vec(pw / 2 + self.r, 0.04 * self.L, 2 * self.r)}" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
    {body}
  </worldbody>
  <equality>
    <!-- off by default: hold the object in place while the fingers close (cagekit.sim.engine) -->
    <joint name="hold_x" joint1="obj_x" polycoef="{_f(pose[0])} 0 0 0 0" active="false" solref="{_vec(*p.solref)}"/>
    <joint name="hold_y" joint1="obj_y" polycoef="{_f(pose[1])} 0 0 0 0" active="false" solref="{_vec(*p.solref)}"/>
    <joint name="hold_b" joint1="obj_b" polycoef="{_f(pose[2])} 0 0 0 0" active="false" solref="{_vec(*p.solref)}"/>
  </equality>
  {tendons}<actuator>
    {acts}
  </actuator>
  <keyframe>
    <key name="start" qpos="{_vec(*qpos)}" ctrl="{_vec(*ctrl)}"/>
  </keyframe>
</mujoco>
"""


def hand_mjcf(hand: Hand, shape: Shape, params: SimParams | None = None, pose=None, setpoint=None) -> str:
    """MJCF text of ``hand`` with ``shape`` as a planar free body (see the module docstring).

    Parameters
    ----------
    hand : Hand
    shape : Shape
    params : SimParams, optional
    pose : (3,) float, optional
        The object's pose in the keyframe ``start`` (default: centred, one finger length out).
    setpoint : (n_actuators,) float, optional
        The servo commands of the keyframe (default: open, the lower hard stops).
    """
    params = SimParams() if params is None else params
    if pose is None:
        pose = (0.0, 0.5 * finger_length(hand), 0.0)
    if setpoint is not None:
        from cagekit.energy.field import check_setpoints

        setpoint = check_setpoints(hand, np.asarray(setpoint, dtype=float))
    return _Writer(hand, shape, params).xml(tuple(float(v) for v in pose), setpoint)
