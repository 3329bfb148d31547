"""Simulator: the world. One MuJoCo model of one robot type on the 2010 field, built once and
reused for many runs: placement (`reset`, `beam`, `place_ball`), `ball_in_goal`, exact state
(`snapshot`/`restore`), and the controller's interface: commands in (`step_cycle`, `rollout`),
observations out. It knows nothing of skills, falls or graphs: the controller is
skilldsl.runtime (`run_plan` for plans of skills, `SkillMachine` for agents).

    sim = Simulator(robot_type=0, noise=True)
    res = run_plan(sim, skills, [("Stand", 0.5), ("WalkFront_S", 15.0)], seed=3)
    print(res.forward_m / res.measured_seconds, res.falls)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..robot import RobotProfile, load_robot

from .model import BALL_RADIUS, FIELD_LENGTH, GOAL_HEIGHT, GOAL_WIDTH, TIMESTEP, build_model


NOISE_CMD_DEG = 0.5      # Gaussian noise added to every joint command, every cycle
NOISE_INIT_DEG = 1.0     # Gaussian perturbation of every joint of the initial pose
NOISE_INIT_YAW_DEG = 1.0 # ... and of the initial heading



@dataclass
class Snapshot:
    state: np.ndarray          # mjSTATE_FULLPHYSICS
    warmstart: np.ndarray      # qacc_warmstart (nv)


@dataclass
class Observations:
    """What the world reports at the end of each control cycle of a segment (one row a cycle)."""
    time: np.ndarray           # (n,) simulated seconds
    torso_pos: np.ndarray      # (n, 3) world
    torso_quat: np.ndarray     # (n, 4) w x y z
    feet_force: np.ndarray     # (n, k) touch sensors, left foot first
    max_force: np.ndarray      # (n,) largest |actuator force| (N m)
    unstable: np.ndarray       # (n,) bool: NaN, blown up, or MuJoCo reset the state
    ball_pos: np.ndarray       # (n, 3) world

    FIELDS = ("time", "torso_pos", "torso_quat", "feet_force", "max_force", "unstable", "ball_pos")

    def __len__(self) -> int:
        return len(self.time)

    def head(self, n: int) -> "Observations":
        return Observations(*(getattr(self, f)[:n] for f in self.FIELDS))

    @classmethod
    def concat(cls, parts: "Sequence[Observations]") -> "Observations":
        return cls(*(np.concatenate([getattr(p, f) for p in parts]) for f in cls.FIELDS))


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
        self._d = mujoco.MjData(self.model)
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
        self.cycle = float(self.robot.control.cycle)
        self.nstep = max(1, int(round(self.cycle / self.timestep)))
        self.nu = m.nu
        self.nq = m.nq
        sadr = lambda name: int(m.sensor_adr[m.sensor(name).id])
        self._pos_adr = sadr("torso_pos")
        self._quat_adr = sadr("torso_quat")
        self._force_adr = np.array([sadr(f"f_{j}") for j in self.joint_names])
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self._nstate = mujoco.mj_stateSize(m, self._spec)
        self._scratch: list = []
        self._stale = False
        self._ctrl_is_joints = bool(m.nu == len(self.act_ids) and np.array_equal(self.act_ids, np.arange(m.nu)))
        self.rng = np.random.default_rng(0)
        self.ball_home: np.ndarray | None = None
        self.reset(0)

    @property
    def data(self):
        """The MuJoCo data, with its derived quantities (positions, sensors) up to date."""
        self._fresh()
        return self._d

    # -- state -----------------------------------------------------------------------------------
    def reset(self, seed: int | None = 0, pose: Mapping[str, float] | None = None, *,
              x: float = 0.0, y: float = 0.0, yaw: float = 0.0, lying: str | None = None) -> None:
        """Robot in `pose` (default: the profile's reset pose, degrees) standing at (x, y) facing
        `yaw` (degrees), feet on the ground; with noise on, joints and heading perturbed.
        `lying="front"|"back"` puts it on its front or back instead. The ball goes off the field."""
        import mujoco
        self.rng = np.random.default_rng(seed)
        m, d = self.model, self._d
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
        m, d = self.model, self._d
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
        m, d = self.model, self._d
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
        self._d.qvel[:] = 0
        self._place_root(x, y, yaw)

    def place_ball(self, xy: Sequence[float] | None) -> None:
        """Ball at rest at (x, y) on the ground; None parks it out of play (beside the field)."""
        import mujoco
        d = self._d
        a, v = self.ball_qadr, self.ball_dadr
        if xy is None:
            d.qpos[a:a + 3] = (0.0, FIELD_LENGTH, BALL_RADIUS)     # well off the field
            self.ball_home = None
        else:
            if len(xy) < 2 or not all(math.isfinite(float(v)) for v in xy[:2]):
                raise ValueError(f"the ball's position must be two finite numbers (x, y), not {tuple(xy)}")
            d.qpos[a:a + 3] = (float(xy[0]), float(xy[1]), BALL_RADIUS)
            self.ball_home = np.array(xy[:2], dtype=float)
        d.qpos[a + 3:a + 7] = (1, 0, 0, 0)
        d.qvel[v:v + 6] = 0
        mujoco.mj_forward(self.model, d)

    def ball_position(self) -> np.ndarray:
        return self._d.qpos[self.ball_qadr:self.ball_qadr + 3].copy()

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
        self._fresh()
        R = self._d.xmat[self.torso_id].reshape(3, 3)
        return self._d.xpos[self.torso_id].copy(), math.degrees(math.atan2(R[1, 0], R[0, 0]))

    # -- the world's interface to a controller: commands in, observations out --------------------
    def joint_angles(self) -> np.ndarray:
        """Current joint angles (rad), in the profile's joint order."""
        return self._d.qpos[self.qadr].copy()

    def snapshot(self) -> "Snapshot":
        """The exact physics state (with the solver's warm start), to restore or roll out from."""
        import mujoco
        st = np.empty(self._nstate)
        mujoco.mj_getState(self.model, self._d, st, self._spec)
        return Snapshot(st, self._d.qacc_warmstart.copy())

    def restore(self, snap: "Snapshot") -> None:
        import mujoco
        mujoco.mj_setState(self.model, self._d, snap.state, self._spec)
        self._d.qacc_warmstart[:] = snap.warmstart
        self._stale = True

    def push(self, dv: Sequence[float], dw: Sequence[float] | None = None) -> None:
        """A shove: add `dv` (m/s, world x, y, z) to the robot's root (torso) linear velocity, so
        every body of the robot changes velocity by `dv` at once, its joint velocities unchanged;
        `dw` (rad/s, torso frame) adds angular velocity about the torso. The ball is untouched.
        Takes effect from the next cycle played (`step_cycle`, `rollout` from a new snapshot)."""
        dv = np.asarray(dv, dtype=float)
        if dv.shape != (3,) or not np.isfinite(dv).all():
            raise ValueError(f"a push is three finite numbers (m/s), not {dv.tolist()}")
        a = int(self.model.jnt_dofadr[self.model.joint("root").id])
        self._d.qvel[a:a + 3] += dv
        if dw is not None:
            dw = np.asarray(dw, dtype=float)
            if dw.shape != (3,) or not np.isfinite(dw).all():
                raise ValueError(f"an angular push is three finite numbers (rad/s), not {dw.tolist()}")
            self._d.qvel[a + 3:a + 6] += dw
        self._stale = True

    def set_gain_scales(self, scales: np.ndarray) -> None:
        """Multiply every servo's kp and kv by `scales` (profile joint order); 1 = as built."""
        ids = self.act_ids
        self.model.actuator_gainprm[ids, 0] = self._gain0[ids, 0] * scales
        self.model.actuator_biasprm[ids, 1] = self._bias0[ids, 1] * scales
        self.model.actuator_biasprm[ids, 2] = self._bias0[ids, 2] * scales

    def step_cycle(self, command: np.ndarray) -> "Observations":
        """One control cycle: `command` (rad, joint order) to the servos, nstep physics steps.
        Returns the cycle's observation (arrays of length 1)."""
        import mujoco
        d = self._d
        t_expect = float(d.time) + self.nstep * self.timestep
        d.ctrl[self.act_ids] = command
        mujoco.mj_step(self.model, d, nstep=self.nstep)
        self._stale = True     # mj_step leaves positions and sensors of the state before its last step
        warn = d.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number > 0
        a = self.ball_qadr
        return self._observations(np.array([d.time]), np.array([t_expect]), d.sensordata[None, :],
                                  d.qpos[None, a:a + 3], warn)

    def observe_now(self) -> "Observations":
        """The current state as a one-row Observations (sensors as of the last forward pass)."""
        self._fresh()
        a = self.ball_qadr
        t = np.array([self._d.time])
        return self._observations(t, t, self._d.sensordata[None, :], self._d.qpos[None, a:a + 3], False)

    def rollout(self, commands: np.ndarray, starts: "Sequence[Snapshot]", nthread: int = 1) -> "list[Observations]":
        """Open-loop segments in C (mujoco.rollout): commands (batch, cycles, joints) in rad, one
        row of cycles per start snapshot, each command held for nstep physics steps. Returns one
        Observations per start. With a single start the world is left in the segment's final
        state (warm start included), exactly as that many `step_cycle` calls would leave it;
        with several, the world's own state is untouched."""
        from mujoco import rollout as _rollout
        B, C, _ = commands.shape
        m = self.model
        nthread = max(1, min(int(nthread), B))
        per_call = max(2, nthread)           # rollout returns every physics step: bound the memory
        last = np.arange(1, C + 1) * self.nstep - 1
        a = 1 + self.ball_qadr
        out = []
        for b0 in range(0, B, per_call):
            nb = min(per_call, B - b0)
            if self._ctrl_is_joints:
                ctrl = np.repeat(commands[b0:b0 + nb], self.nstep, axis=1)
            else:
                ctrl = np.zeros((nb, C, m.nu))
                ctrl[:, :, self.act_ids] = commands[b0:b0 + nb]
                ctrl = np.repeat(ctrl, self.nstep, axis=1)
            init = np.array([s.state for s in starts[b0:b0 + nb]])
            warm = np.array([s.warmstart for s in starts[b0:b0 + nb]])
            data = self._d if B == 1 else self._datas(min(nthread, nb))
            state, sens = _rollout.rollout(m, data, init, ctrl, initial_warmstart=warm)
            for b in range(nb):
                t = state[b, last, 0]
                t_expect = init[b, 0] + (np.arange(1, C + 1) * self.nstep) * self.timestep
                out.append(self._observations(t, t_expect, sens[b, last], state[b, last, a:a + 3], False))
        if B == 1:
            self._stale = True          # derived quantities (positions, sensors) are recomputed on demand
        return out

    def _fresh(self) -> None:
        if self._stale:
            import mujoco
            mujoco.mj_forward(self.model, self._d)
            self._stale = False

    def _datas(self, n: int):
        import mujoco
        while len(self._scratch) < n:
            self._scratch.append(mujoco.MjData(self.model))
        return self._scratch[0] if n == 1 else self._scratch[:n]

    def _observations(self, t, t_expect, sd, ball, warned: bool) -> "Observations":
        pos = sd[:, self._pos_adr:self._pos_adr + 3].copy()
        quat = sd[:, self._quat_adr:self._quat_adr + 4].copy()
        feet = sd[:, self.touch_adr].copy()
        force = np.abs(sd[:, self._force_adr]).max(axis=1)
        bad = ~np.isfinite(sd).all(axis=1) | (np.abs(pos[:, 2]) > 50) | (np.abs(t - t_expect) > 0.5 * self.timestep)
        if warned:
            bad[:] = True
        return Observations(np.asarray(t, dtype=float), pos, quat, feet, force, bad, np.array(ball, dtype=float))

    def ball_from_state(self, state: np.ndarray) -> np.ndarray:
        """Ball (x, y, z) in a full-physics state vector (from `snapshot` or a rollout)."""
        a = 1 + self.ball_qadr
        return np.array(state[a:a + 3])
