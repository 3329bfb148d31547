"""Simulator: one MuJoCo model of one robot type on the 2010 field, built once and reused for
many runs (`run`), plus placement (`beam`, `place_ball`) and `ball_in_goal`.

    sim = Simulator(robot_type=0, noise=True)
    res = sim.run(skills, [("Stand", 0.5), ("WalkFront_S", 15.0)], seed=3)
    print(res.forward_m / res.measured_seconds, res.falls)
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence

import numpy as np

from ..robot import RobotProfile, load_robot
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # skilldsl.skill imports the language front end
    from ..skill import CompiledSkill
from .model import BALL_RADIUS, FIELD_LENGTH, GOAL_HEIGHT, GOAL_WIDTH, TIMESTEP, build_model
from .result import RunResult, StatsAccumulator


class PlanError(ValueError):
    """A plan that names a skill the run was not given (or is otherwise malformed)."""


NOISE_CMD_DEG = 0.5      # Gaussian noise added to every joint command, every cycle
NOISE_INIT_DEG = 1.0     # Gaussian perturbation of every joint of the initial pose
NOISE_INIT_YAW_DEG = 1.0 # ... and of the initial heading

GETUP = {"front": "GetUp_Front", "back": "GetUp_Back"}
STAND_AFTER_GETUP = 0.5  # s of Stand after a get-up before the plan resumes
MAX_GETUPS = 3           # get-up attempts per fall


class Simulator:
    def __init__(self, robot_type: int = 0, noise: bool = True, timestep: float = TIMESTEP, *,
                 robot: str | RobotProfile = "nao", integrator: str = "implicitfast",
                 noise_cmd_deg: float = NOISE_CMD_DEG, noise_init_deg: float = NOISE_INIT_DEG):
        import mujoco
        if not (isinstance(timestep, (int, float)) and math.isfinite(timestep) and 1e-4 <= timestep <= 0.02):
            raise ValueError(f"timestep must be between 0.0001 and 0.02 s, not {timestep}")
        self.robot = robot if isinstance(robot, RobotProfile) else load_robot(robot, robot_type)
        self.robot_type = self.robot.type
        self.noise = bool(noise)
        self.noise_cmd_deg = noise_cmd_deg
        self.noise_init_deg = noise_init_deg
        self.model, self.info = build_model(self.robot, timestep=timestep, integrator=integrator)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.timestep = float(m.opt.timestep)
        self.joint_names = self.robot.joint_names
        self.qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in self.joint_names])
        self.dadr = np.array([m.jnt_dofadr[m.joint(j).id] for j in self.joint_names])
        self.act_ids = np.array([m.actuator(j).id for j in self.joint_names])
        self.torso_id = m.body("torso").id
        self.root_qadr = m.jnt_qposadr[m.joint("root").id]
        self.ball_qadr = m.jnt_qposadr[m.joint("ball").id]
        self.ball_dadr = m.jnt_dofadr[m.joint("ball").id]
        self.ball_id = m.body("ball").id
        self.touch_adr = np.array([m.sensor_adr[m.sensor(s).id] for s in self.info.foot_sensors])
        self._gain0 = m.actuator_gainprm.copy()
        self._bias0 = m.actuator_biasprm.copy()
        robot_geoms = [g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == self.torso_id
                       and m.geom_contype[g] != 0]
        self._robot_geoms = np.array(robot_geoms)
        self.rng = np.random.default_rng(0)
        self.ball_home: np.ndarray | None = None
        self.reset(0)

    # -- state -----------------------------------------------------------------------------------
    def reset(self, seed: int | None = 0, pose: Mapping[str, float] | None = None, *,
              x: float = 0.0, y: float = 0.0, yaw: float = 0.0, lying: str | None = None) -> None:
        """Robot in `pose` (default: the profile's reset pose, degrees) standing at (x, y) facing
        `yaw` (degrees), feet on the ground; with noise on, joints and heading perturbed.
        `lying="front"|"back"` puts it on its front or back instead. The ball goes off the field."""
        import mujoco
        self.rng = np.random.default_rng(seed)
        m, d = self.model, self.data
        m.actuator_gainprm[:] = self._gain0
        m.actuator_biasprm[:] = self._bias0
        mujoco.mj_resetData(m, d)
        p = self.robot.default_pose()
        if pose:
            p.update(pose)
        q = np.radians([p[j] for j in self.joint_names])
        if self.noise and self.noise_init_deg > 0:
            q = q + self.rng.normal(0, math.radians(self.noise_init_deg), q.shape)
            yaw = yaw + self.rng.normal(0, NOISE_INIT_YAW_DEG)
        lo = np.radians([j.lo for j in self.robot.joints])
        hi = np.radians([j.hi for j in self.robot.joints])
        d.qpos[self.qadr] = np.clip(q, lo, hi)
        d.ctrl[self.act_ids] = d.qpos[self.qadr]
        self._place_root(x, y, yaw, lying)
        self.place_ball(None)

    def _place_root(self, x: float, y: float, yaw_deg: float, lying: str | None = None) -> None:
        import mujoco
        m, d = self.model, self.data
        a = self.root_qadr
        qyaw = np.array([math.cos(math.radians(yaw_deg) / 2), 0, 0, math.sin(math.radians(yaw_deg) / 2)])
        if lying:
            ang = (math.pi / 2) if lying == "front" else (-math.pi / 2)
            qp = np.array([math.cos(ang / 2), 0, math.sin(ang / 2), 0])
            qt = np.zeros(4)
            mujoco.mju_mulQuat(qt, qyaw, qp)
        else:
            qt = qyaw
        d.qpos[a:a + 3] = (x, y, 1.0)
        d.qpos[a + 3:a + 7] = qt
        d.qvel[:6] = 0
        mujoco.mj_kinematics(m, d)
        low = self._lowest_point()
        d.qpos[a + 2] = 1.0 - low + 0.001
        mujoco.mj_forward(m, d)

    def _lowest_point(self) -> float:
        m, d = self.model, self.data
        low = np.inf
        for g in self._robot_geoms:
            c = d.geom_xpos[g]
            R = d.geom_xmat[g].reshape(3, 3)
            t, s = m.geom_type[g], m.geom_size[g]
            if t == 6:      # box
                ext = np.abs(R[2, :]) @ s
            elif t == 3:    # capsule
                ext = s[0] + abs(R[2, 2]) * s[1]
            else:           # sphere
                ext = s[0]
            low = min(low, c[2] - ext)
        return float(low)

    def beam(self, x: float, y: float, yaw: float = 0.0) -> None:
        """Put the robot, as it is posed now, at (x, y) facing yaw (degrees), feet on the ground, at rest."""
        self.data.qvel[:] = 0
        self._place_root(x, y, yaw)

    def place_ball(self, xy: Sequence[float] | None) -> None:
        """Ball at rest at (x, y) on the ground; None parks it out of play (beside the field)."""
        import mujoco
        d = self.data
        a, v = self.ball_qadr, self.ball_dadr
        if xy is None:
            d.qpos[a:a + 3] = (0.0, FIELD_LENGTH, BALL_RADIUS)     # well off the field
            self.ball_home = None
        else:
            d.qpos[a:a + 3] = (float(xy[0]), float(xy[1]), BALL_RADIUS)
            self.ball_home = np.array(xy[:2], dtype=float)
        d.qpos[a + 3:a + 7] = (1, 0, 0, 0)
        d.qvel[v:v + 6] = 0
        mujoco.mj_forward(self.model, d)

    def ball_position(self) -> np.ndarray:
        return self.data.qpos[self.ball_qadr:self.ball_qadr + 3].copy()

    def ball_in_goal(self) -> str | None:
        """"opp" when the ball is wholly inside the goal at +x, "own" at -x, else None."""
        x, y, z = self.ball_position()
        if abs(y) < GOAL_WIDTH / 2 and z < GOAL_HEIGHT:
            if x > FIELD_LENGTH / 2 + BALL_RADIUS:
                return "opp"
            if x < -FIELD_LENGTH / 2 - BALL_RADIUS:
                return "own"
        return None

    def torso_pose(self) -> tuple[np.ndarray, float]:
        """(position (3,), yaw degrees) of the torso: ground truth."""
        from ..runtime.falls import torso_angles
        R = self.data.xmat[self.torso_id].reshape(3, 3)
        return self.data.xpos[self.torso_id].copy(), math.degrees(torso_angles(R)[0])

    def run_batch(self, skills, plan, seeds, *, ball=None, measure_from: int = -1, nthread: int = 1):
        """`run(..., recover=False)` for many seeds at once through mujoco.rollout (skilldsl.sim.batch)."""
        from .batch import run_batch
        return run_batch(self, skills, plan, seeds, ball=ball, measure_from=measure_from, nthread=nthread)

    def executor(self):
        from ..runtime.executor import Executor
        return Executor(self)

    # -- runs ------------------------------------------------------------------------------------
    def run(self, skills: Mapping[str, CompiledSkill], plan: Sequence[tuple[str, float]], seed: int = 0, *,
            recover: bool = True, ball: Sequence[float] | None = None, measure_from: int = -1,
            start: str | None = None, record: bool = False) -> RunResult:
        """Run `plan` (a list of (skill name, seconds)) from the reset pose, seeded.

        A LOOP skill runs for its seconds; a one-shot runs to its end, then holds its last pose
        until its seconds have passed. On a fall, with recover=True and GetUp_Front / GetUp_Back
        (by fall direction) in `skills`, the get-up runs, then Stand (if given) for 0.5 s, then
        the plan entry resumes from its first keyframe while its time lasts; the entry's clock
        keeps running. Without recovery, or when 3 get-up tries fail, the run stops there. `start="front"|"back"` starts lying down.
        Displacement, turn and gait statistics are measured from the start of plan entry
        `measure_from` (negative: counted from the end)."""
        plan = [(str(n), float(s)) for n, s in plan]
        if not plan:
            raise PlanError("empty plan")
        for name, _ in plan:
            if name not in skills:
                known = ", ".join(sorted(skills)) or "none"
                raise PlanError(f"plan names skill '{name}', which is not among the skills given ({known})")
        mi = measure_from if measure_from >= 0 else len(plan) + measure_from
        if not 0 <= mi < len(plan):
            raise PlanError(f"measure_from {measure_from} is outside the plan of {len(plan)} entries")
        wall0 = time.perf_counter()
        self.reset(seed, lying=start)
        if ball is not None:
            self.place_ball(ball)
        ex = self.executor()
        cycle = ex.cycle
        stats = StatsAccumulator(cycle)
        res = RunResult()
        trace = {"t": [], "pos": [], "pitch": [], "roll": [], "yaw": [], "feet": []} if record else None
        t = 0.0
        lying = start is not None
        if lying:
            ex.falls.lying, ex.falls.direction = True, start
        stop = False

        def tick() -> object:
            nonlocal stop
            s = ex.step()
            stats.add(s)
            if trace is not None:
                trace["t"].append(s.time); trace["pos"].append(s.torso_pos); trace["pitch"].append(s.pitch)
                trace["roll"].append(s.roll); trace["yaw"].append(s.yaw); trace["feet"].append(s.feet_force)
            if s.unstable:
                res.unstable = True
                stop = True
            return s

        def get_up(direction: str, until: float) -> bool:
            """GetUp by direction, then Stand; True when the robot is up again."""
            nonlocal t
            for _ in range(MAX_GETUPS):
                name = GETUP.get(direction or "front")
                if name not in skills or stop:
                    return False
                ex.set_skill(skills[name])
                while not ex.done and not stop:
                    tick(); t += cycle
                    if t > until + 30:
                        return False
                if "Stand" in skills:
                    ex.set_skill(skills["Stand"])
                    for _ in range(int(round(STAND_AFTER_GETUP / cycle))):
                        if stop:
                            break
                        tick(); t += cycle
                st = ex.observe()
                if not st.lying:
                    return True
                direction = st.fall_direction or direction
            return False

        if lying and recover:
            if get_up(start, 0.0):
                res.recovered += 1
        for idx, (name, secs) in enumerate(plan):
            if stop:
                break
            if idx == mi:
                pos, _ = self.torso_pose()
                st = ex.observe()
                stats.begin(pos, st.yaw, t)
            skill = skills[name]
            end = t + secs
            ex.set_skill(skill)
            while not stop:
                if t >= end - 1e-9 and (skill.loop or ex.done):
                    break
                s = tick(); t += cycle
                if s.fallen:
                    res.falls.append(round(s.time, 4))
                    if recover and get_up(s.fall_direction, end):
                        res.recovered += 1
                        if t >= end - 1e-9:
                            break               # the entry's time went on the get-up: next entry
                        ex.set_skill(skill)
                    else:
                        stop = True
                        res.stopped_early = True
        stats.fill(res)
        res.fell = bool(res.falls) or (start is None and ex.falls.lying)
        res.sim_seconds = float(self.data.time)
        res.wall_seconds = time.perf_counter() - wall0
        pos, yawd = self.torso_pose()
        res.final_pos, res.final_yaw_deg = pos, yawd
        if self.ball_home is not None:
            res.ball_displacement = self.ball_position()[:2] - self.ball_home
        if trace is not None:
            res.trace = {k: np.array(v) for k, v in trace.items()}
        return res
