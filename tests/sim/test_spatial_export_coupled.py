"""Spatial MJCF export of coupled (``follows``) and tendon-driven fingers (cagekit.sim.spatial_mjcf): coupled joints
are MuJoCo joint equalities, a tendon finger's pair a fixed tendon with a pull-only servo against the joints'
springs.  MuJoCo's kinematics equal cagekit's wherever the coupling holds, and a free tendon finger comes to
rest where cagekit's tendon model puts it."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from cagekit.sim.params import SimParams  # noqa: E402
from cagekit.sim.spatial_mjcf import as_chain, joint_name, spatial_hand_mjcf, tendon_name  # noqa: E402
from cagekit.spatial import cube, load_spatial_hand  # noqa: E402
from cagekit.spatial.fk import finger_points  # noqa: E402

TENDON_HANDS = ["t42", "model_o", "model_q"]


def coupled_hand():
    """Model B's fingers as general chains with coupled joints: the slider finger's distal joint follows its
    proximal one with a negative ratio (q2 = 0.6 - 0.7 q1), both spread fingers' (the second mirrored)
    q2 = 0.1 + 0.5 q1, and the Allegro's index with its last joint following the third (ratio 1)."""
    from cagekit.spatial.chain import dh_as_chain
    from cagekit.spatial.handfile import spatial_hand_from_dict

    mb = load_spatial_hand("spatial:model_b")
    fingers = []
    for f, follows in zip(mb.fingers[1:], ({"joint": 1, "ratio": -0.7, "offset": 0.6},
                                           {"joint": 1, "ratio": 0.5, "offset": 0.1},
                                           {"joint": 1, "ratio": 0.5, "offset": 0.1})):
        d = dh_as_chain(f).to_dict()
        d["joints"][2]["follows"] = follows
        fingers.append(d)
    d = dh_as_chain(load_spatial_hand("spatial:allegro").fingers[0]).to_dict()
    d["joints"][3]["follows"] = {"joint": 2, "ratio": 1.0, "offset": 0.0}
    fingers.append(d)
    return spatial_hand_from_dict({"kind": "spatial", "name": "coupled", "palm": list(mb.palm),
                                   "fingers": fingers}, source="<coupled>")


def _model(hand):
    m = mujoco.MjModel.from_xml_string(spatial_hand_mjcf(hand, cube(0.3)))
    return m, mujoco.MjData(m)


def _set_fingers(m, d, hand, qs):
    """Every chain joint of every finger from the fingers' configurations (coordinates)."""
    for k, (f, q) in enumerate(zip(hand.fingers, qs)):
        vals = f.joint_values(q) if hasattr(f, "joint_values") else q
        for i, v in enumerate(vals):
            d.qpos[m.joint(joint_name(k, i, hand)).qposadr[0]] = v


def _tip(m, d, k, n_chain, ref):
    last = m.body(f"f{k}_b{n_chain - 1}").id
    g = [g for g in range(m.ngeom) if m.geom_bodyid[g] == last][-1]
    ends = [d.geom_xpos[g] + s * d.geom_xmat[g].reshape(3, 3)[:, 2] * m.geom_size[g, 1] for s in (1, -1)]
    return min(ends, key=lambda e: float(np.abs(e - ref).max()))


def test_coupled_export_kinematics():
    """One servo per motorised joint, one joint equality per coupled joint; at 50 random inputs (every follower
    at offset + ratio q) MuJoCo's fingertips equal cagekit's within 1e-9 (mirrored finger included) and
    MuJoCo's own equality residual is 0 (< 1e-12)."""
    hand = coupled_hand()
    m, d = _model(hand)
    assert m.nu == hand.n_actuators == sum(f.n_joints for f in hand.fingers) == 9
    eq = [e for e in range(m.neq) if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT]
    assert len(eq) == 4
    rng = np.random.default_rng(0)
    worst = res = 0.0
    for _ in range(50):
        qs = [rng.uniform(f.lo, f.hi) for f in hand.fingers]
        _set_fingers(m, d, hand, qs)
        mujoco.mj_forward(m, d)
        rows = [i for i in range(d.nefc) if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
                and d.efc_id[i] in eq]
        res = max(res, float(np.abs(d.efc_pos[rows]).max()))
        for k, (f, q) in enumerate(zip(hand.fingers, qs)):
            p = finger_points(f, q)[-1]
            worst = max(worst, float(np.abs(_tip(m, d, k, f.n_chain, p) - p).max()))
    assert worst < 1e-9, worst
    assert res < 1e-12, res


def test_coupled_servo_moves_the_follower():
    """With the object away, simulated until every joint moves slower than 1e-6 rad/s (4.7 s: the Allegro finger's
    light servos against the Model B's heavier links), the motorised joints' servos reach their set points and
    the followers follow: every joint within 1e-6 of cagekit's configuration (measured 6e-9)."""
    from cagekit.sim.spatial_engine import SpatialSim

    hand = coupled_hand()
    sim = SpatialSim(hand, cube(0.3))
    rng = np.random.default_rng(1)
    inputs = np.concatenate([rng.uniform(f.lo, f.hi) for f in hand.fingers])
    sim.place([0, 0, 50 * sim.L, 0, 0, 0])
    sim.data.ctrl[sim.acts] = sim.commands(inputs)
    for _ in range(200):
        sim._run(0.1)
        if np.abs(sim.data.qvel[sim.dadr]).max() < 1e-6:
            break
    want = np.concatenate([f.joint_values(q) for f, q in zip(hand.fingers, hand.split(inputs))])
    assert np.abs(sim.joint_values() - want).max() < 1e-6


@pytest.mark.parametrize("name", TENDON_HANDS)
def test_tendon_export_kinematics(name):
    """A fixed tendon r_p q_p + r_d q_d per tendon finger with a pull-only servo (force range [0, T]), springs of
    the coupling's stiffness resting at the open stops, servos on the lead joints only; MuJoCo's fingertips
    equal cagekit's within 1e-9 at 50 random configurations (model_o's mirrored spread finger included)."""
    hand = load_spatial_hand(f"spatial:{name}")
    m, d = _model(hand)
    assert m.nu == hand.n_actuators and m.ntendon == sum(f.coupling is not None for f in hand.fingers)
    for k, f in enumerate(hand.fingers):
        a = m.actuator(f"a_{tendon_name(k)}")
        np.testing.assert_allclose(m.actuator_forcerange[a.id], (0.0, f.coupling.tension), rtol=1e-9)
        for i, kk in zip((f.n_joints - 2, f.n_joints - 1), f.coupling.stiffness):
            j = m.joint(joint_name(k, i, hand))
            assert abs(m.jnt_stiffness[j.id] - kk) < 1e-9 and abs(m.qpos_spring[j.qposadr[0]] - f.lo[i]) < 1e-9
    rng = np.random.default_rng(2)
    worst = lw = 0.0
    for _ in range(50):
        qs = [rng.uniform(f.lo, f.hi) for f in hand.fingers]
        _set_fingers(m, d, hand, qs)
        mujoco.mj_forward(m, d)
        for k, (f, q) in enumerate(zip(hand.fingers, qs)):
            p = finger_points(f, q)[-1]
            worst = max(worst, float(np.abs(_tip(m, d, k, f.n_joints, p) - p).max()))
            rp, rd = f.coupling.pulley_radii
            lw = max(lw, abs(d.ten_length[m.tendon(tendon_name(k)).id] - (rp * q[-2] + rd * q[-1])))
    assert worst < 1e-9, worst
    assert lw < 1e-12


@pytest.mark.parametrize("name", ["t42", "model_o"])
def test_tendon_static_equilibrium(name):
    """Object away, joint damping 0.2 tau K s (moderate: the finger's slow mode along a constant tendon length is
    overdamped), each finger commanded to tendon inputs u (lead joints to random set points), simulated until
    every joint moves slower than 1e-6 rad/s: the tendon pair rests at cagekit's unobstructed rest
    (:func:`cagekit.spatial.tendon.tendon_rest`) within 1e-3 rad (measured: 2e-4 on the free-swing path, the
    servo's deadband deficit T / kp; 5.2e-4 where a joint presses on its stop, the soft joint limit), the lead
    joints at their set points within 1e-6."""
    from cagekit.sim.spatial_engine import SpatialSim
    from cagekit.spatial.tendon import tendon_rest

    hand = load_spatial_hand(f"spatial:{name}")
    sim = SpatialSim(hand, cube(0.3), SimParams(joint_damping=0.2))
    rng = np.random.default_rng(0)
    worst = lead = 0.0
    for u in (0.1, 0.4, 0.7, 0.95, 1.0):
        inputs = [np.append(rng.uniform(f.input_lo[:-1], f.input_hi[:-1]), u) for f in hand.fingers]
        sim.place([0, 0, 50 * sim.L, 0, 0, 0])
        sim.data.ctrl[sim.acts] = sim.commands(np.concatenate(inputs))
        for _ in range(300):
            sim._run(0.1)
            if np.abs(sim.data.qvel[sim.dadr]).max() < 1e-6:
                break
        assert np.abs(sim.data.qvel[sim.dadr]).max() < 1e-6
        q, k = sim.joint_values(), 0
        for f, x in zip(hand.fingers, inputs):
            qf = q[k:k + f.n_joints]
            k += f.n_joints
            worst = max(worst, float(np.abs(qf[-2:] - tendon_rest(f, u)).max()))
            if f.n_lead:
                lead = max(lead, float(np.abs(qf[:-2] - x[:-1]).max()))
    assert worst < 1e-3, worst
    assert lead < 1e-6, lead


def test_export_cli_tendon(tmp_path, capsys):
    from cagekit.cli.main import main

    out = tmp_path / "t42.xml"
    assert main(["export", "mjcf", "spatial:model_o", "--object", "cube:side=0.3", "--out", str(out), "--json"]) == 0
    assert '"actuators": 5' in capsys.readouterr().out
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.ntendon == 3 and m.nkey == 1


def test_as_chain_keeps_every_joint():
    hand = coupled_hand()
    assert [as_chain(f).n_chain for f in hand.fingers] == [3, 3, 3, 4]
    t = load_spatial_hand("spatial:model_o").fingers[0]
    assert as_chain(t).n_chain == 3 and as_chain(t).coupling is None
