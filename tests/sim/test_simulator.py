"""run_plan on the real MuJoCo model: short runs only (seed-skill criteria: test_seeds.py, slow)."""

import json
import math

import numpy as np
import pytest

from skilldsl.robot import load_robot
from skilldsl.runtime.build import mirror_skill, skill_from_frames
from skilldsl.runtime import CycleRunner, PlanError, run_many, run_plan

ROBOT = load_robot("nao", 0)
FLAT = {"llj3": 20, "llj4": -40, "llj5": 20, "rlj3": 20, "rlj4": -40, "rlj5": 20, "llj2": 0, "rlj2": 0, "llj6": 0, "rlj6": 0}


def stand():
    return skill_from_frames(ROBOT, "Stand", [{"set": FLAT, "wait": 0.2}], loop=True)


def test_short_walk_goes_forward_without_falling(sim, library):
    res = run_plan(sim, library, [("Stand", 0.5), ("WalkFront_S", 4.0)], seed=0)
    assert not res.fell and res.falls == []
    assert res.forward_m / 4.0 >= 0.2
    assert abs(res.lateral_m) < 0.4
    assert res.measured_seconds == pytest.approx(4.0)
    assert res.sim_seconds == pytest.approx(4.5, abs=0.021)
    assert 0 <= res.flight_fraction < 0.5 and res.pitch_peak_deg < 20


def test_stand_is_level_and_still(sim, library):
    res = run_plan(sim, library, [("Stand", 3.0)], seed=0)
    assert not res.fell
    assert abs(res.pitch_mean_deg) < 2 and abs(res.roll_mean_deg) < 2
    assert math.hypot(res.forward_m, res.lateral_m) < 0.03


def test_mirrored_skill_gives_the_mirrored_trajectory(sim):
    step = skill_from_frames(ROBOT, "Lean_L", [
        {"set": {**FLAT, "llj2": 8, "rlj2": 8, "llj6": -8, "rlj6": -8, "laj2": 60, "hj1": 30}, "wait": 0.3},
        {"set": {"rlj3": 40, "rlj4": -80, "rlj5": 40, "raj1": 20}, "wait": 0.4},
        {"set": FLAT, "wait": 0.4}])
    skills = {"Stand": stand(), "Lean_L": step, "Lean_R": mirror_skill(ROBOT, step, "Lean_R")}
    a = run_plan(sim, skills, [("Stand", 0.3), ("Lean_L", 1.5)], seed=0, record=True)
    b = run_plan(sim, skills, [("Stand", 0.3), ("Lean_R", 1.5)], seed=0, record=True)
    pa, pb = a.trace["pos"], b.trace["pos"]
    assert np.abs(pa[:, 1]).max() > 0.005                  # it does move sideways
    assert np.allclose(pa[:, 0], pb[:, 0], atol=2e-3)
    assert np.allclose(pa[:, 1], -pb[:, 1], atol=2e-3)
    assert np.allclose(a.trace["roll"], -b.trace["roll"], atol=math.radians(0.5))
    assert a.turn_deg == pytest.approx(-b.turn_deg, abs=0.5)


def test_noise_is_seeded(noisy_sim, sim, library):
    plan = [("Stand", 0.3), ("WalkFront_S", 1.5)]
    a = run_plan(noisy_sim, library, plan, seed=4)
    b = run_plan(noisy_sim, library, plan, seed=4)
    c = run_plan(noisy_sim, library, plan, seed=5)
    assert a.forward_m == b.forward_m and a.lateral_m == b.lateral_m
    assert a.forward_m != c.forward_m
    q1 = run_plan(sim, library, plan, seed=1)
    q2 = run_plan(sim, library, plan, seed=2)
    assert q1.forward_m == q2.forward_m                     # noise off: the seed does nothing


def test_servo_speed_cap_and_torque_limit(sim):
    jump = skill_from_frames(ROBOT, "Jump", [{"set": {"laj1": 90}, "wait": 0.2}])
    sim.reset(0)
    ex = CycleRunner(sim)
    ex.set_skill(jump)
    i = sim.joint_names.index("laj1")
    before = ex.command[i]
    ex.step()
    assert ex.command[i] - before == pytest.approx(6.1395 * 0.02)
    assert np.all(np.abs(sim.data.actuator_force) <= 10 + 1e-9)


def test_set_scale_changes_gains_until_the_skill_ends(sim):
    sk = skill_from_frames(ROBOT, "Stiff", [{"set": FLAT, "scale": {"llj3": 2.0}, "wait": 0.04}])
    sim.reset(0)
    ex = CycleRunner(sim)
    ex.set_skill(sk)
    ex.step()
    a = sim.model.actuator("llj3")
    assert a.gainprm[0] == pytest.approx(2 * ROBOT.control.kp) and a.biasprm[2] == pytest.approx(-2 * ROBOT.control.kv)
    ex.set_skill(stand())
    ex.step()
    assert a.gainprm[0] == pytest.approx(ROBOT.control.kp)


def test_fall_without_recovery_stops_the_run_and_reports_the_time(sim):
    topple = skill_from_frames(ROBOT, "Topple", [{"set": {"llj3": 100, "rlj3": 100, "llj4": 0, "rlj4": 0}, "wait": 3.0}])
    res = run_plan(sim, {"Stand": stand(), "Topple": topple}, [("Stand", 0.2), ("Topple", 3.0)], seed=0, recover=False)
    assert res.fell and len(res.falls) == 1 and 0.2 < res.falls[0] < 3.2
    assert res.stopped_early and res.sim_seconds == pytest.approx(res.falls[0], abs=1e-6)


def test_plan_errors_are_clear(sim, library):
    with pytest.raises(PlanError, match="WalkFrnt"):
        run_plan(sim, library, [("WalkFrnt", 1.0)], seed=0)
    with pytest.raises(PlanError):
        run_plan(sim, library, [("Stand", 1.0)], seed=0, measure_from=3)


def test_measure_from_selects_the_plan_entry(sim, library):
    plan = [("WalkFront_S", 2.0), ("Stand", 1.0)]
    whole = run_plan(sim, library, plan, seed=0, measure_from=0)
    last = run_plan(sim, library, plan, seed=0, measure_from=-1)
    assert whole.measured_seconds == pytest.approx(3.0) and last.measured_seconds == pytest.approx(1.0)
    assert whole.forward_m > 0.3 and abs(last.forward_m) < 0.1


def test_beam_ball_and_goal(sim):
    sim.reset(0)
    sim.beam(-3.0, 1.0, 90.0)
    pos, yaw = sim.torso_pose()
    assert pos[:2] == pytest.approx([-3.0, 1.0], abs=1e-6) and yaw == pytest.approx(90.0, abs=1e-6)
    sim.place_ball((9.3, 0.2))
    assert sim.ball_in_goal() == "opp"
    sim.place_ball((0.0, 0.0))
    assert sim.ball_in_goal() is None
    sim.place_ball((-9.2, -0.5))
    assert sim.ball_in_goal() == "own"
    sim.place_ball((9.3, 2.0))                      # beside the goal
    assert sim.ball_in_goal() is None


def test_ball_rolls_out_and_the_net_stops_it(sim):
    import mujoco
    sim.reset(0)
    sim.place_ball((0.0, 3.0))
    v = sim.ball_dadr
    sim.data.qvel[v:v + 3] = (2.0, 0, 0)
    mujoco.mj_step(sim.model, sim.data, nstep=int(4 / sim.timestep))
    x = sim.ball_position()[0]
    assert 2.0 < x < 6.0                            # rolling friction slows it
    assert np.linalg.norm(sim.data.qvel[v:v + 3]) < 0.5
    sim.place_ball((8.0, 0.0))
    sim.data.qvel[v:v + 3] = (4.0, 0, 0)
    mujoco.mj_step(sim.model, sim.data, nstep=int(3 / sim.timestep))
    assert sim.ball_in_goal() == "opp" and sim.ball_position()[0] < 9.0 + 0.6


def test_result_json_has_the_contract_fields(sim, library):
    res = run_plan(sim, library, [("Stand", 0.2)], seed=0)
    j = res.to_json()
    for k in ("forward_m", "lateral_m", "turn_deg", "falls", "fell", "sim_seconds", "wall_seconds",
              "pitch_mean_deg", "pitch_peak_deg", "roll_mean_deg", "roll_peak_deg", "flight_fraction",
              "lateral_drift_m", "saturation_s", "ball_displacement"):
        assert k in j
    json.dumps(j)


def test_batched_rollout_matches_the_per_cycle_loop(noisy_sim, library):
    plan = [("Stand", 0.3), ("WalkFront_S", 2.0)]
    batch = run_many(noisy_sim, library, plan, [0, 1])
    for seed, b in zip([0, 1], batch):
        r = run_plan(noisy_sim, library, plan, seed, recover=False)
        assert b.forward_m == pytest.approx(r.forward_m, abs=0.01)
        assert b.lateral_m == pytest.approx(r.lateral_m, abs=0.01)
        assert b.falls == r.falls and b.measured_seconds == pytest.approx(r.measured_seconds)
    assert batch[0].forward_m != batch[1].forward_m


def test_recovery_gets_up_and_resumes_the_plan_entry(noisy_sim, library):
    # the hips fold forward hard: the robot falls on its front, gets up, stands, tries again
    topple = skill_from_frames(ROBOT, "Topple", [{"set": FLAT, "wait": 0.3},
                                                 {"set": {"llj3": 100, "rlj3": 100, "llj5": -45, "rlj5": -45}, "wait": 1.5}])
    skills = dict(library, Topple=topple)
    getup = library["GetUp_Front"].duration
    runs = [run_plan(noisy_sim, skills, [("Stand", 0.3), ("Topple", 3.0)], seed=s, recover=True) for s in range(4)]
    for res in runs:
        assert res.falls
        assert res.sim_seconds >= res.falls[0] + getup - 1e-6     # the get-up ran; the clock kept going
    assert any(r.recovered >= 1 for r in runs)                 # and (mostly) it got the robot up
    norec = run_plan(noisy_sim, skills, [("Stand", 0.3), ("Topple", 3.0)], seed=0, recover=False)
    assert norec.falls == runs[0].falls[:1] and norec.stopped_early
