"""Batched open-loop runs through `mujoco.rollout` (threads in C, no Python per step).

Our keyframe controller is open-loop: the servo commands depend only on the skill timing, the
seeded noise and the initial pose, never on the robot's state. So the commands of a whole run
can be computed first (exactly as the per-cycle Executor would, same noise draws) and the
physics of many seeds rolled out at once. The results equal `Simulator.run(..., recover=False)`
up to the first fall, where measurement stops, as there. Plans with setScale (gains that change
during the run) or get-up recovery need the per-cycle loop: `run_batch` falls back to it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence

import numpy as np

from ..runtime.falls import FallDetector, torso_angles
from ..runtime.player import KeyframePlayer
from .result import RunResult, StatsAccumulator


class _State:
    __slots__ = ("time", "torso_pos", "yaw", "pitch", "roll", "feet_force", "saturated", "lying")


def _commands(sim, skills, plan, seed) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """(initial full-physics state, per-cycle commands [C, nu], cycle index where each plan entry starts)."""
    import mujoco
    sim.reset(seed)
    m, d = sim.model, sim.data
    state = np.zeros(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    robot = sim.robot
    cycle = robot.control.cycle
    lo = np.radians([j.lo for j in robot.joints])
    hi = np.radians([j.hi for j in robot.joints])
    max_step = np.array([j.max_speed for j in robot.joints]) * cycle
    player = KeyframePlayer(robot.joint_names, cycle)
    command = np.array(d.qpos[sim.qadr], dtype=float)
    desired = np.degrees(command)
    sigma = math.radians(sim.noise_cmd_deg)
    out, starts = [], []
    t = 0.0
    for name, secs in plan:
        skill = skills[name]
        starts.append(len(out))
        player.start(skill, desired)
        end = t + secs
        while not (t >= end - 1e-9 and (skill.loop or player.done)):
            desired, _ = player.step()
            target = np.radians(desired)
            if sim.noise:
                target = target + sim.rng.normal(0.0, sigma, target.shape)
            target = np.clip(target, lo, hi)
            command = command + np.clip(target - command, -max_step, max_step)
            out.append(command.copy())
            t += cycle
    ctrl = np.zeros((len(out), m.nu))
    ctrl[:, sim.act_ids] = np.array(out)
    return state, ctrl, starts


def _uses_scales(skills, plan) -> bool:
    return any(any(v != 1.0 for v in k.scales.values()) for n, _ in plan for k in skills[n].keyframes)


def run_batch(sim, skills: Mapping, plan: Sequence[tuple[str, float]], seeds: Sequence[int], *,
              ball=None, measure_from: int = -1, nthread: int = 1) -> list[RunResult]:
    """One RunResult per seed, as `sim.run(skills, plan, seed, recover=False, ...)` gives."""
    import mujoco
    from mujoco import rollout
    from .simulator import PlanError
    plan = [(str(n), float(s)) for n, s in plan]
    for n, _ in plan:
        if n not in skills:
            raise PlanError(f"plan names skill '{n}', which is not among the skills given ({', '.join(sorted(skills))})")
    mi = measure_from if measure_from >= 0 else len(plan) + measure_from
    if not 0 <= mi < len(plan):
        raise PlanError(f"measure_from {measure_from} is outside the plan of {len(plan)} entries")
    if _uses_scales(skills, plan):
        return [sim.run(skills, plan, s, recover=False, ball=ball, measure_from=measure_from) for s in seeds]
    wall0 = time.perf_counter()
    m = sim.model
    states, ctrls, starts = [], [], None
    for s in seeds:
        st, c, starts = _commands(sim, skills, plan, s)
        if ball is not None:
            qa = sim.ball_qadr
            st[1 + qa:1 + qa + 3] = (ball[0], ball[1], sim.ball_position()[2] if False else 0.042)
        states.append(st)
        ctrls.append(c)
    nstep = int(round(sim.robot.control.cycle / m.opt.timestep))
    ncyc = ctrls[0].shape[0]
    control = np.repeat(np.array(ctrls), nstep, axis=1)
    datas = [mujoco.MjData(m) for _ in range(max(1, nthread))]
    state, sens = rollout.rollout(m, datas, np.array(states), control)
    idx = np.arange(1, ncyc + 1) * nstep - 1            # the last physics step of each cycle
    nq = m.nq
    wall = (time.perf_counter() - wall0) / len(seeds)
    touch = sim.touch_adr
    fadr = np.array([m.sensor_adr[m.sensor(f"f_{j}").id] for j in sim.joint_names])
    cycle = sim.robot.control.cycle
    results = []
    for b in range(len(seeds)):
        qpos = state[b, idx, 1:1 + nq]
        sd = sens[b, idx]
        res = RunResult()
        stats = StatsAccumulator(cycle)
        det = FallDetector(sim.robot.standing_torso_z)
        root = sim.root_qadr
        # measurement starts at the state before the measured entry's first cycle
        if starts[mi] == 0:
            q0 = np.array(states[b][1:1 + nq])
        else:
            q0 = qpos[starts[mi] - 1]
        R0 = np.zeros(9)
        mujoco.mju_quat2Mat(R0, q0[root + 3:root + 7])
        stats.begin(q0[root:root + 3], torso_angles(R0.reshape(3, 3))[0], 0.0)
        stats.active = False
        for c in range(ncyc):
            q = qpos[c]
            Rm = np.zeros(9)
            mujoco.mju_quat2Mat(Rm, q[root + 3:root + 7])
            R = Rm.reshape(3, 3)
            yaw, pitch, roll = torso_angles(R)
            t = (c + 1) * cycle
            if c == starts[mi]:
                stats.active = True
            s = _State()
            s.time, s.torso_pos, s.yaw, s.pitch, s.roll = t, q[root:root + 3], yaw, pitch, roll
            s.feet_force = sd[c, touch]
            s.saturated = bool(np.any(np.abs(sd[c, fadr]) >= 0.999 * sim.robot.control.max_torque))
            fell, lying, _ = det.update(t, q[root + 2], pitch, roll, bool(R[2, 0] < 0))
            s.lying = lying
            stats.add(s)
            if not np.isfinite(q).all():
                res.unstable = True
                break
            if fell:
                res.falls.append(round(t, 4))
                res.stopped_early = True
                break
        stats.fill(res)
        res.fell = bool(res.falls)
        res.sim_seconds = float(t)
        res.wall_seconds = wall
        res.final_pos = np.array(q[root:root + 3])
        res.final_yaw_deg = math.degrees(yaw)
        if ball is not None:
            res.ball_displacement = np.array(q[sim.ball_qadr:sim.ball_qadr + 2]) - np.array(ball[:2], dtype=float)
        results.append(res)
    return results
