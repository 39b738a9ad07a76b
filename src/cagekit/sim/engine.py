"""Running the exported model: :class:`HandSim` and the closing / release protocol.

Protocol of one settling run (what the energy model assumes, made physical):

1. **Place**: the object at the start pose, the fingers open (lower hard stops).
2. **Close** (:meth:`HandSim.close`): the servo commands ramp from open to the input over
   ``close_time`` (so that the fingers arrive at a bounded speed) while the object is held in place
   (joint equality constraints), until the fingers stop.  The fingers end where the servos
   balance the contacts, the model's displaced configuration, and push on the object with the
   force the energy model calls -grad U.
3. **Release** (:meth:`HandSim.release`): the hold constraints are switched off and it moves under
   the finger forces, friction and the table's viscous drag, until it rests (its speed in
   (x, y, rho beta) stays below ``rest_speed`` for ``rest_time``) or ``max_time`` passes.

The first motion is the displacement at the moment the object has first moved ``first_move``
(in (x, y, rho beta), finger lengths), normalised.

The alternative ``free`` protocol (:meth:`HandSim.settle` with ``protocol="free"``) leaves the
object free from the start: the servo commands ramp from open to the input over ``ramp`` seconds
(a servo trajectory, so that the fingers sweep in at a bounded speed) and the fingers push the
object as they arrive, the first finger to touch it before the others.  The energy model's
first-motion prediction assumes every finger already presses on the object, which only the
``held`` protocol reproduces; ``free`` shows what the closing transient adds.
"""

from __future__ import annotations

import math

import numpy as np

from cagekit.geometry.shapes import Shape
from cagekit.kinematics.model import Hand
from cagekit.sim import require_mujoco
from cagekit.sim.contact import contact_shape
from cagekit.sim.mjcf import MjcfNames, hand_mjcf
from cagekit.sim.params import SimParams
from cagekit.sim.release import Release
from cagekit.sim.scales import finger_length, servo_commands

__all__ = ["HandSim", "Release", "ramp_servos"]



def ramp_servos(run, data, acts, target, dofs, units, ramp: float, max_time: float, chunk: float,
                still: float) -> float:
    """Ramp the servo commands ``data.ctrl[acts]`` linearly to ``target`` over ``ramp`` seconds,
    stepping ``run(chunk)``, until the fingers stop (speeds of ``dofs``, in ``units`` (rad or L) per
    second, below ``still`` for 0.05 s after the ramp) or ``max_time``.  Returns the time."""
    c0 = data.ctrl[acts].copy()
    t, calm = 0.0, 0.0
    while t < max_time:
        data.ctrl[acts] = c0 + (target - c0) * min(1.0, (t + chunk) / ramp)
        run(chunk)
        t += chunk
        v = np.abs(data.qvel[dofs]) / units
        calm = calm + chunk if np.max(v) < still else 0.0
        if t >= ramp and calm >= 0.05:
            break
    return t


class HandSim:
    """A MuJoCo model of ``hand`` and ``shape`` (see :mod:`cagekit.sim.mjcf`) and its state.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    L : float
        Finger length (the unit of errors).
    rho : float
        The object's characteristic length in the field metric (of :attr:`contact`).
    contact : Shape
        The object the energy model must use for the same contact geometry (inflated by the link
        radius, :func:`contact_shape`).
    """

    def __init__(self, hand: Hand, shape: Shape, params: SimParams | None = None):
        mujoco = require_mujoco()
        self._mj = mujoco
        self.hand, self.shape = hand, shape
        self.params = SimParams() if params is None else params
        self.xml = hand_mjcf(hand, shape, self.params)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.L = finger_length(hand)
        self.radius = 0.5 * self.params.thickness * self.L
        self.contact = contact_shape(shape, self.radius)
        self.rho = self.contact.radius
        jq, jd, act = [], [], []
        for k, f in enumerate(hand.fingers):
            for i in range(f.n_joints):
                j = m.joint(MjcfNames.joint(k, i))
                jq.append(int(j.qposadr[0]))
                jd.append(int(j.dofadr[0]))
            for i in range(f.n_actuators):  # a coupled finger has one, on its tendon
                act.append(int(m.actuator(MjcfNames.actuator(k, i)).id))
        self.joint_lo = np.concatenate([f.lo for f in hand.fingers])
        self.finger_qadr = np.array(jq)
        self.finger_dadr = np.array(jd)
        self.act_ids = np.array(act)
        self.obj_qadr = np.array([int(m.joint(n).qposadr[0]) for n in MjcfNames.object_joints])
        self.obj_dadr = np.array([int(m.joint(n).dofadr[0]) for n in MjcfNames.object_joints])
        self._drag = m.dof_damping[self.obj_dadr].copy()
        obj_body = m.body(MjcfNames.object_body).id
        self._hold_ids = np.array([int(m.equality(n).id) for n in MjcfNames.hold_constraints])
        self.obj_geoms = {g for g in range(m.ngeom) if m.geom_bodyid[g] == obj_body}
        palm = m.geom(MjcfNames.palm_geom).id
        self.finger_geoms = {g for g in range(m.ngeom) if m.geom_contype[g] == 2 and g != palm}
        self.palm_geom = palm
        # pose -> field metric (x, y, rho beta); a circle's spin is not part of its pose
        self.scale = np.array([1.0, 1.0, self.rho if self.contact.rotational else 0.0])
        self.reach = max(abs(f.base[0]) + sum(j.length for j in f.joints) for f in hand.fingers)

    # --- state -----------------------------------------------------------------------------------
    def place(self, pose, config=None, command=None) -> None:
        """Reset: object at ``pose``, fingers at joint positions ``config`` (n_joints; default open),
        servos commanded to hand inputs ``command`` (n_actuators; default: hold ``config``)."""
        mj, d = self._mj, self.data
        mj.mj_resetData(self.model, d)
        cfg = self.joint_lo if config is None else np.asarray(config, dtype=float)
        d.qpos[self.finger_qadr] = cfg
        d.qpos[self.obj_qadr] = np.asarray(pose, dtype=float)
        mj.mj_forward(self.model, d)
        if command is None:  # hold: joint servos at cfg, tendons at their current length
            d.ctrl[self.act_ids] = [float(d.actuator_length[a]) for a in self.act_ids]
        else:
            d.ctrl[self.act_ids] = servo_commands(self.hand, command)
        self._hold(False)
        mj.mj_forward(self.model, d)

    def _hold(self, on: bool) -> None:
        """Hold the object at its current pose (joint equality constraints on x, y and beta; the
        constraint solver then treats the contacts against it as against a fixed body), or free it.
        Raising its drag or mass instead does not work: a huge implicit drag leaves the contact
        solver pushing a light body that the damping then freezes, a bouncy, energy-gaining
        contact, and MuJoCo ignores run-time changes of ``body_mass``."""
        d = self.data
        if on:
            for i, q in zip(self._hold_ids, d.qpos[self.obj_qadr]):
                self.model.eq_data[i, 0] = q
        d.eq_active[self._hold_ids] = 1 if on else 0

    def object_pose(self) -> np.ndarray:
        return self.data.qpos[self.obj_qadr].copy()

    def finger_config(self) -> np.ndarray:
        return self.data.qpos[self.finger_qadr].copy()

    def actuator_force(self) -> np.ndarray:
        """(n_actuators,) servo forces (torque for revolute joints, tension for tendons), hand order."""
        return self.data.actuator_force[self.act_ids].copy()

    def contacts(self) -> tuple[int, int, float]:
        """(finger-object contacts, palm-object contacts, deepest penetration >= 0) now."""
        d = self.data
        nf = npalm = 0
        pen = 0.0
        for c in d.contact[: d.ncon]:
            pair = {int(c.geom1), int(c.geom2)}
            if not pair & self.obj_geoms:
                continue
            if pair & self.finger_geoms:
                nf += 1
            elif self.palm_geom in pair:
                npalm += 1
            pen = max(pen, -float(c.dist))
        return nf, npalm, pen

    # --- protocol --------------------------------------------------------------------------------
    def _run(self, seconds: float) -> None:
        n = max(1, int(round(seconds / self.model.opt.timestep)))
        self._mj.mj_step(self.model, self.data, nstep=n)

    def close(self, setpoint, max_time: float = 5.0, chunk: float = 0.01, still: float = 1e-3) -> float:
        """Ramp the servo commands to ``setpoint`` over ``params.close_time`` with the object held in
        place, until the fingers stop (their joint speeds stay below ``still`` rad/s or L/s for
        0.05 s after the ramp) or ``max_time``.  Returns the time."""
        d = self.data
        pose = self.object_pose()
        self._hold(True)
        units = np.where([self._is_slide(i) for i in range(len(self.finger_dadr))], self.L, 1.0)
        t = ramp_servos(self._run, d, self.act_ids, servo_commands(self.hand, setpoint), self.finger_dadr, units,
                        max(self.params.close_time, chunk), max_time, chunk, still)
        self._hold(False)
        d.qpos[self.obj_qadr] = pose  # undo the (sub-nanometre) drift of the held object
        d.qvel[self.obj_dadr] = 0.0
        self._mj.mj_forward(self.model, d)
        return t

    def _is_slide(self, i: int) -> bool:
        return self.model.jnt_type[self.model.dof_jntid[self.finger_dadr[i]]] == self._mj.mjtJoint.mjJNT_SLIDE

    def release(self, max_time: float = 8.0, chunk: float = 0.01, rest_speed: float = 1e-3,
                rest_time: float = 0.3, first_move: float = 0.01, record: int = 1, ramp_to=None,
                ramp: float = 1.0) -> Release:
        """Let the object move until it rests or ``max_time`` (see the module docstring).

        ``rest_speed`` is in finger lengths per second, ``first_move`` in finger lengths; a pose is
        recorded every ``record`` chunks.  With ``ramp_to`` (a set point) the servo commands move
        linearly from their current values to it over ``ramp`` seconds, and the object cannot rest
        before the ramp ends.
        """
        d = self.data
        c0 = d.ctrl[self.act_ids].copy()
        c1 = None if ramp_to is None else servo_commands(self.hand, ramp_to)
        start = self.object_pose()
        times, poses, configs = [0.0], [start], [self.finger_config()]
        window = max(1, int(round(rest_time / chunk)))
        hist = [start]
        first = np.full(3, np.nan)
        rested = left = False
        t, n = 0.0, 0
        while t < max_time - 1e-12:
            if c1 is not None:
                d.ctrl[self.act_ids] = c0 + (c1 - c0) * min(1.0, (t + chunk) / ramp)
            self._run(chunk)
            t += chunk
            n += 1
            q = self.object_pose()
            hist.append(q)
            if np.isnan(first[0]):
                disp = (q - start) * self.scale / self.L
                if np.linalg.norm(disp) >= first_move:
                    first = disp / np.linalg.norm(disp)
            if n % record == 0:
                times.append(t)
                poses.append(q)
                configs.append(self.finger_config())
            if math.hypot(q[0], q[1]) > 2 * self.reach + self.L:
                left = True
                break
            if len(hist) > window and (c1 is None or t >= ramp):
                moved = np.linalg.norm((q - hist[-1 - window]) * self.scale) / self.L
                if moved < rest_speed * rest_time:
                    rested = True
                    break
        if times[-1] != t:
            times.append(t)
            poses.append(self.object_pose())
            configs.append(self.finger_config())
        nf, _, pen = self.contacts()
        return Release(np.array(times), np.array(poses), np.array(configs), rested, first, nf, pen / self.L, left)

    def settle(self, pose, setpoint, protocol: str = "held", **kw) -> Release:
        """Place at ``pose`` with the fingers open, then ``held``: close on the held object and
        release it; or ``free``: ramp the commands to ``setpoint`` with the object free."""
        self.place(pose)
        if protocol == "held":
            self.close(setpoint)
            return self.release(**kw)
        if protocol == "free":
            return self.release(ramp_to=setpoint, **kw)
        raise ValueError(f"unknown protocol {protocol!r}; allowed: held, free")
