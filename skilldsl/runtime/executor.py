"""The per-cycle runner: one 20 ms control cycle per `step()`, for code that watches the robot
as it goes (rendering, the viewer, interactive use). It is a `Trial` (skilldsl.runtime.episode)
played one cycle at a time: the same servo model, noise and fall detector as every other path.

    sim = Simulator(robot_type=0)
    sim.reset(seed=1)
    ex = CycleRunner(sim, seed=1)
    ex.set_skill(skills["WalkFront_S"])
    for _ in range(250):
        state = ex.step()            # one cycle: targets -> servos -> physics (nstep physics steps)
        if state.fallen: ...
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .episode import Trial
from .falls import angles_from_quat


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


class CycleRunner:
    """A Trial played one control cycle per `step()` (not a concurrent.futures executor)."""

    def __init__(self, world, seed: int = 0):
        self.world = world
        self.trial = Trial(world, seed, segments=False)
        self.cycle = world.cycle
        self.max_step = self.trial.servo.max_step
        self.falls = self.trial.falls

    @property
    def time(self) -> float:
        return self.trial.k * self.cycle

    @property
    def command(self) -> np.ndarray:
        return self.trial.command

    @property
    def skill(self):
        return self.trial.skill

    @property
    def done(self) -> bool:
        return self.trial.done

    def set_skill(self, skill) -> None:
        self.trial.set_skill(skill)

    def step(self) -> CycleState:
        fell = self.trial.play(1, stop_at_fall=True)
        return self._state(fell is not None)

    def observe(self) -> CycleState:
        return self._state(False)

    def _state(self, fallen: bool) -> CycleState:
        tr = self.trial
        ob = tr.log[-1][0] if tr.log and len(tr.log[-1][0]) else tr.initial
        yaw, pitch, roll = (float(a[-1]) for a in angles_from_quat(ob.torso_quat))
        return CycleState(float(ob.time[-1]), ob.torso_pos[-1].copy(), yaw, pitch, roll, ob.feet_force[-1].copy(),
                          bool(ob.max_force[-1] >= 0.999 * tr.max_torque), fallen, tr.falls.lying,
                          tr.falls.direction, tr.unstable)
