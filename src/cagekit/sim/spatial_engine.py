"""Running the spatial MJCF model (:mod:`cagekit.sim.spatial_mjcf`): :class:`SpatialSim`.

The protocol is the planar ``held`` one (:mod:`cagekit.sim.engine`): place the object, the fingers open;
close the fingers on the held object (servo commands ramped over ``close_time``, the object welded to the
``holder`` mocap body) until they stop; release it and simulate until it rests (its speed in the field
metric (x, y, z, rho * rotation) stays below ``rest_speed`` L/s for ``rest_time`` s) or ``max_time``.
The first motion is the unit displacement (6-D, the field metric) when the object has first moved
``first_move`` L.
"""

from __future__ import annotations


import numpy as np

from cagekit.sim import require_mujoco
from cagekit.sim.engine import ramp_servos
from cagekit.sim.params import SimParams
from cagekit.sim.release import SpatialRelease
from cagekit.sim.spatial_mjcf import (OBJECT_JOINT, actuator_names, as_chain, chain_config, hand_joint_names,
                                      servo_commands, spatial_finger_length, spatial_hand_mjcf)

__all__ = ["SpatialSim", "SpatialRelease", "quat_to_rotvec", "pose_delta"]


def quat_to_rotvec(q) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    w, x, y, z = q
    return Rotation.from_quat([x, y, z, w]).as_rotvec()


def pose_delta(a, b, rho: float) -> np.ndarray:
    """6-D difference b - a in the field metric: (dx, dy, dz, rho * rotation vector of R_b R_a^T)."""
    from cagekit.spatial.objects import rotation_matrix, rotation_vector

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    dr = rotation_vector(rotation_matrix(b[3:]) @ rotation_matrix(a[3:]).T)
    return np.concatenate([b[:3] - a[:3], rho * dr])


class SpatialSim:
    """A MuJoCo model of a spatial ``hand`` and ``solid`` and the settling protocol (module docstring)."""

    def __init__(self, hand, solid, params: SimParams | None = None):
        mujoco = require_mujoco()
        self._mj = mujoco
        self.hand, self.solid = hand, solid
        self.params = SimParams() if params is None else params
        self.xml = spatial_hand_mjcf(hand, solid, self.params)
        self.model = m = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(m)
        self.L = spatial_finger_length(hand)
        self.rho = solid.radius
        # every chain joint (coupled and tendon joints included), and the actuators in cagekit's input order
        jn = hand_joint_names(hand)
        names = [n for fn in jn for n in fn]
        self.qadr = np.array([int(m.joint(n).qposadr[0]) for n in names])
        self.dadr = np.array([int(m.joint(n).dofadr[0]) for n in names])
        self.slide = np.array([m.jnt_type[m.joint(n).id] == mujoco.mjtJoint.mjJNT_SLIDE for n in names])
        self.acts = np.array([int(m.actuator(a).id) for k, f in enumerate(hand.fingers)
                              for a in actuator_names(k, f, jn[k])])
        self.open_q = np.concatenate([chain_config(f, f.lo) for f in hand.fingers])
        self.open_ctrl = self.commands(np.concatenate([f.input_lo for f in hand.fingers]))
        self.pos_adr = np.array([int(m.joint(n).qposadr[0]) for n in ("object_x", "object_y", "object_z")])
        self.rot_adr = int(m.joint(OBJECT_JOINT).qposadr[0])
        self.obj_dadr = np.arange(int(m.joint("object_x").dofadr[0]), int(m.joint(OBJECT_JOINT).dofadr[0]) + 3)
        self.hold_id = int(m.equality("hold").id)
        self.holder = int(m.body("holder").mocapid[0])
        self.obj_geom = int(m.geom("object").id)
        self.palm_geom = int(m.geom("palm").id)
        px, py = hand.palm
        self.reach = self.L + max(px, py)

    def commands(self, inputs) -> np.ndarray:
        """The actuators' ``ctrl`` for cagekit hand inputs (n_actuators,: per finger its set points, a tendon's
        u in [0, 1]; the joints of a shared input each listed, as :attr:`SpatialFinger.n_actuators` counts)."""
        out, k = [], 0
        inputs = np.asarray(inputs, dtype=float)
        for f in self.hand.fingers:
            out.append(servo_commands(f, inputs[k:k + f.n_actuators]))
            k += f.n_actuators
        return np.concatenate(out)

    def joint_values(self) -> np.ndarray:
        """Every chain joint's value now (hand order)."""
        return self.data.qpos[self.qadr].copy()

    def object_pose(self) -> np.ndarray:
        d = self.data
        return np.concatenate([d.qpos[self.pos_adr], quat_to_rotvec(d.qpos[self.rot_adr:self.rot_adr + 4])])

    def place(self, pose) -> None:
        """Reset: the object at ``pose`` (6,), the fingers open and their servos holding them there."""
        from cagekit.sim.spatial_mjcf import _quat
        from cagekit.spatial.objects import rotation_matrix

        mj, d = self._mj, self.data
        mj.mj_resetData(self.model, d)
        pose = np.asarray(pose, dtype=float)
        q = _quat(rotation_matrix(pose[3:]))
        d.qpos[self.qadr] = self.open_q
        d.qpos[self.pos_adr] = pose[:3]
        d.qpos[self.rot_adr:self.rot_adr + 4] = q
        d.mocap_pos[self.holder] = pose[:3]
        d.mocap_quat[self.holder] = q
        d.ctrl[self.acts] = self.open_ctrl
        d.eq_active[self.hold_id] = 0
        mj.mj_forward(self.model, d)

    def contacts(self) -> int:
        d = self.data
        return int(sum(1 for c in d.contact[: d.ncon] if self.obj_geom in (int(c.geom1), int(c.geom2))
                       and self.palm_geom not in (int(c.geom1), int(c.geom2))))

    def _run(self, seconds: float) -> None:
        self._mj.mj_step(self.model, self.data, nstep=max(1, int(round(seconds / self.model.opt.timestep))))

    def close(self, inputs, max_time: float = 5.0, chunk: float = 0.01, still: float = 1e-3) -> float:
        """Ramp the servo commands to the hand inputs ``inputs`` (:meth:`commands`) with the object held."""
        d = self.data
        pose = self.object_pose()
        d.eq_active[self.hold_id] = 1
        t = ramp_servos(self._run, d, self.acts, self.commands(inputs), self.dadr,
                        np.where(self.slide, self.L, 1.0), max(self.params.close_time, chunk), max_time, chunk,
                        still)
        d.eq_active[self.hold_id] = 0
        self.place_object(pose)
        return t

    def place_object(self, pose) -> None:
        """Put the object back at ``pose`` at rest (undoes the held object's sub-micron drift)."""
        from cagekit.sim.spatial_mjcf import _quat
        from cagekit.spatial.objects import rotation_matrix

        d = self.data
        d.qpos[self.pos_adr] = pose[:3]
        d.qpos[self.rot_adr:self.rot_adr + 4] = _quat(rotation_matrix(np.asarray(pose[3:], dtype=float)))
        d.qvel[self.obj_dadr] = 0.0
        self._mj.mj_forward(self.model, d)

    def release(self, max_time: float = 8.0, chunk: float = 0.01, rest_speed: float = 1e-3, rest_time: float = 0.3,
                first_move: float = 0.01) -> SpatialRelease:
        start = self.object_pose()
        times, poses = [0.0], [start]
        window = max(1, int(round(rest_time / chunk)))
        first = np.full(6, np.nan)
        rested = left = False
        t = 0.0
        while t < max_time - 1e-12:
            self._run(chunk)
            t += chunk
            q = self.object_pose()
            times.append(t)
            poses.append(q)
            if np.isnan(first[0]):
                disp = pose_delta(start, q, self.rho) / self.L
                if np.linalg.norm(disp) >= first_move:
                    first = disp / np.linalg.norm(disp)
            if np.linalg.norm(q[:3]) > 2 * self.reach + self.L:
                left = True
                break
            if len(poses) > window:
                moved = np.linalg.norm(pose_delta(poses[-1 - window], q, self.rho)) / self.L
                if moved < rest_speed * rest_time:
                    rested = True
                    break
        return SpatialRelease(np.array(times), np.array(poses), rested, first, self.contacts(), left)

    def settle(self, pose, inputs, **kw) -> SpatialRelease:
        """Place at ``pose``, close on the held object to the hand ``inputs``, release, simulate to rest."""
        self.place(pose)
        self.close(inputs)
        return self.release(**kw)
