"""The generated MuJoCo model against the robot profile it comes from."""

import math

import mujoco
import numpy as np
import pytest

from skilldsl.robot import load_robot
from skilldsl.sim import build_mjcf, build_model


@pytest.mark.parametrize("rtype", [0, 1, 2, 3, 4])
def test_masses_joints_limits_and_servos_follow_the_profile(rtype):
    robot = load_robot("nao", rtype)
    m, info = build_model(robot)
    torso = m.body("torso").id
    robot_bodies = [b for b in range(m.nbody) if m.body_rootid[b] == torso]
    assert sum(m.body_mass[b] for b in robot_bodies) == pytest.approx(4.6071, abs=1e-4)
    for part in robot.body:
        assert m.body(part["name"]).mass[0] == pytest.approx(part["mass"])
    hinges = [m.joint(i).name for i in range(m.njnt) if m.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE]
    assert tuple(hinges) == tuple(sorted(robot.joint_names, key=hinges.index))
    assert set(hinges) == set(robot.joint_names)
    assert len(hinges) == (24 if rtype == 4 else 22)
    for j in robot.joints:
        mj = m.joint(j.name)
        assert np.degrees(mj.range) == pytest.approx([j.lo, j.hi])
        assert mj.axis == pytest.approx(np.array(j.axis) / np.linalg.norm(j.axis), abs=1e-4)
        a = m.actuator(j.name)
        assert a.gainprm[0] == robot.control.kp and a.biasprm[2] == -robot.control.kv
        assert a.forcerange == pytest.approx([-10, 10])
        assert m.dof_armature[mj.dofadr[0]] == robot.control.armature
        assert m.dof_damping[mj.dofadr[0]] == robot.control.damping
    assert len(info.foot_sensors) == (4 if rtype == 4 else 2)


def test_type2_ankle_speed_caps_differ():
    from skilldsl.runtime import CycleRunner
    from skilldsl.sim import Simulator
    s = Simulator(robot_type=2, noise=False)
    ex = CycleRunner(s)
    caps = dict(zip(s.joint_names, ex.max_step / ex.cycle))
    assert caps["llj5"] == pytest.approx(8.80667) and caps["rlj6"] == pytest.approx(3.47234)
    assert caps["llj3"] == pytest.approx(6.1395)


def test_robot_collides_with_the_world_and_ball_not_with_itself():
    m, _ = build_model(load_robot("nao", 0))
    torso = m.body("torso").id
    rob = [g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == torso]

    def collide(a, b):
        return bool((m.geom_contype[a] & m.geom_conaffinity[b]) or (m.geom_contype[b] & m.geom_conaffinity[a]))

    live = [g for g in rob if m.geom_contype[g]]
    assert all(not collide(a, b) for a in live for b in live)
    floor, ball = m.geom("floor").id, m.geom("ball").id
    assert all(collide(g, floor) and collide(g, ball) for g in live)
    assert collide(ball, floor) and collide(ball, m.geom("goal_opp_net_back").id)
    # the server's connector spheres carry mass but never touch anything
    assert m.geom_contype[m.geom("lhip1").id] == 0 and m.geom_conaffinity[m.geom("lankle").id] == 0


@pytest.mark.parametrize("rtype", [0, 1, 3])
def test_standing_straight_torso_height(rtype):
    from skilldsl.sim import Simulator
    robot = load_robot("nao", rtype)
    s = Simulator(robot_type=rtype, noise=False)
    s.reset(0, pose={j: 0.0 for j in robot.joint_names})
    assert s.torso_pose()[0][2] == pytest.approx(robot.standing_torso_z, abs=0.002)


def test_generated_model_is_left_right_mirror_symmetric():
    robot = load_robot("nao", 0)
    m, _ = build_model(robot)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    names = [p["name"] for p in robot.body]
    for n in names:
        mn = "r" + n[1:] if n.startswith("l") else "l" + n[1:] if n.startswith("r") else n
        b, mb = m.body(n), m.body(mn)
        assert b.pos == pytest.approx(mb.pos * np.array([1, -1, 1]), abs=1e-9), n
        assert b.mass == pytest.approx(mb.mass)
        assert d.xpos[b.id] == pytest.approx(d.xpos[mb.id] * np.array([1, -1, 1]), abs=1e-9)


def test_mjcf_is_ours_and_names_the_physics():
    xml = build_mjcf(load_robot("nao", 0))
    assert 'integrator="implicitfast"' in xml and 'timestep="0.005"' in xml
    assert xml.count("<position ") == 22


def test_sensors_and_vision(sim):
    from skilldsl.sim import sensors
    sim.reset(0, pose={"hj2": 0})                                  # head level
    import mujoco
    mujoco.mj_step(sim.model, sim.data, nstep=200)
    p = sensors.read(sim)
    assert sum(p.foot_force.values()) == pytest.approx(4.6071 * 9.81, rel=0.05)
    assert np.linalg.norm(p.accel) == pytest.approx(9.81, abs=0.5)   # gravity seen by the accelerometer
    assert set(p.joints_deg) == set(sim.joint_names)
    sim.place_ball((1.0, 0.0))
    seen = {s.name: s for s in sensors.see(sim, sensors.field_objects(sim))}
    assert "ball" in seen and seen["ball"].distance == pytest.approx(1.0, abs=0.15)
    assert "goal_opp_l" in seen and "goal_own_l" not in seen   # behind the robot: outside the cone
    v = sensors.Vision(seed=1)
    assert v.poll(sim) is not None and v.poll(sim) is None       # every 60 ms, not every call
