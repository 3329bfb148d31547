"""The per-cycle executor: plays the active CompiledSkill on a simulated robot, one 20 ms
control cycle per `step()`, with the league's servo limits and fall detection.

    sim = Simulator(robot_type=0)
    sim.reset(seed=1)
    ex = Executor(sim)
    ex.set_skill(skills["WalkFront_S"])
    for _ in range(250):
        state = ex.step()            # one cycle: targets -> servos -> physics (nstep physics steps)
        if state.fallen: ...

The servo layer: the desired target (plus, with noise on, a Gaussian command noise) is clamped
to the joint limits, then the commanded target moves at most max_speed * cycle towards it per
cycle (max_speed per joint from the profile; type 2's ankles differ). Gains kp, kv of the
position servos are multiplied by the setScale factors in force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # skilldsl.skill imports the language front end
    from ..skill import CompiledSkill
from .falls import FallDetector, torso_angles
from .player import KeyframePlayer


@dataclass
class CycleState:
    """What one cycle ended with (after its physics steps)."""
    time: float                    # simulated seconds since reset
    torso_pos: np.ndarray          # (3,) world
    yaw: float                     # rad, heading of the torso's x axis
    pitch: float                   # rad, forward lean positive
    roll: float                    # rad, lean to the right positive (right-hand about forward)
    feet_force: np.ndarray         # touch sensor readings (N), left foot first
    saturated: bool                # some servo at its torque limit
    fallen: bool                   # a fall was detected in this cycle (once per fall)
    lying: bool                    # torso down (fallen and not yet up)
    fall_direction: str | None     # "front" | "back" when fallen
    unstable: bool = False         # the physics produced NaN / diverged


class Executor:
    def __init__(self, sim):
        self.sim = sim
        self.model, self.data = sim.model, sim.data
        robot = sim.robot
        self.robot = robot
        self.cycle = robot.control.cycle
        self.nstep = max(1, int(round(self.cycle / self.model.opt.timestep)))
        self.player = KeyframePlayer(robot.joint_names, self.cycle)
        self.lo = np.radians([j.lo for j in robot.joints])
        self.hi = np.radians([j.hi for j in robot.joints])
        self.max_step = np.array([j.max_speed for j in robot.joints]) * self.cycle
        self.kp, self.kv = robot.control.kp, robot.control.kv
        self.max_torque = robot.control.max_torque
        self.falls = FallDetector(robot.standing_torso_z)
        self._scales = np.ones(len(robot.joints))
        self._scales_src = None
        self.command = np.array(self.data.qpos[sim.qadr], dtype=float)   # rad, commanded target
        self.desired = np.degrees(self.command)                          # deg, last desired target
        self.time = float(self.data.time)
        import mujoco
        self._badqacc = int(mujoco.mjtWarning.mjWARN_BADQACC)

    # -- skills ----------------------------------------------------------------------------------
    def set_skill(self, skill: CompiledSkill) -> None:
        """Make `skill` active from the next cycle on (linear first keyframes ramp from the last
        desired pose)."""
        self.player.start(skill, self.desired)
        self._set_scales(np.ones(len(self.robot.joints)))

    @property
    def skill(self) -> CompiledSkill | None:
        return self.player.skill

    @property
    def done(self) -> bool:
        return self.player.done

    def sync(self) -> None:
        """Take the current joint angles as the commanded pose (after a reset or beam)."""
        self.command = np.array(self.data.qpos[self.sim.qadr], dtype=float)
        self.desired = np.degrees(self.command)
        self.time = float(self.data.time)
        self.falls.reset()

    def _set_scales(self, scales: np.ndarray) -> None:
        if scales is self._scales_src or np.array_equal(scales, self._scales):
            self._scales_src = scales
            return
        self._scales_src = scales
        self._scales = scales.copy()
        m, ids = self.model, self.sim.act_ids
        m.actuator_gainprm[ids, 0] = self.kp * scales
        m.actuator_biasprm[ids, 1] = -self.kp * scales
        m.actuator_biasprm[ids, 2] = -self.kv * scales

    # -- one cycle -------------------------------------------------------------------------------
    def step(self) -> CycleState:
        import mujoco
        desired, scales = self.player.step()
        self.desired = desired
        self._set_scales(scales)
        target = np.radians(desired)
        if self.sim.noise:
            target = target + self.sim.rng.normal(0.0, math.radians(self.sim.noise_cmd_deg), target.shape)
        target = np.minimum(np.maximum(target, self.lo), self.hi)
        step = np.minimum(np.maximum(target - self.command, -self.max_step), self.max_step)
        self.command = self.command + step
        d = self.data
        d.ctrl[self.sim.act_ids] = self.command
        mujoco.mj_step(self.model, d, nstep=self.nstep)
        self.time = float(d.time)
        return self.observe()

    def observe(self) -> CycleState:
        d, sim = self.data, self.sim
        pos = d.xpos[sim.torso_id].copy()
        R = d.xmat[sim.torso_id].reshape(3, 3)
        yaw, pitch, roll = torso_angles(R)
        unstable = not math.isfinite(float(d.qpos[sim.root_qadr + 2])) or abs(pos[2]) > 50 \
            or not math.isfinite(float(d.qvel.sum())) or d.warning[self._badqacc].number > 0
        feet = d.sensordata[sim.touch_adr]
        sat = bool(np.abs(d.actuator_force).max() >= 0.999 * self.max_torque)
        fallen, lying, direction = self.falls.update(self.time, pos[2], pitch, roll, bool(R[2, 0] < 0))
        return CycleState(self.time, pos, yaw, pitch, roll, feet, sat, fallen, lying, direction, unstable)
