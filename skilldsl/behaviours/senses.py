"""What the behaviour knows of the world: a noisy pose estimate and the ball, as the robot sees it.

    senses = Senses(world, seed=3)        # world: skilldsl.sim.Simulator
    p = senses.perceive()                 # at a decision point (every 60 ms at most)
    p.x, p.y, p.yaw_deg, p.ball, p.ball_seen, p.ball_age_s

Pose: the torso's ground-truth (x, y, yaw) plus Gaussian noise (POSE_SIGMA_M per axis,
POSE_SIGMA_DEG in yaw) that drifts with correlation time POSE_TAU_S (first-order Gauss-Markov:
each percept's error is exp(-dt/tau) of the last plus fresh noise, the marginal stays Gaussian
with those sigmas): a self-localisation filter's error, of the league's quality.
Ball: `skilldsl.sim.sensors.see` (the head's 120-degree cone, the server's distance and angle
noise). A sighting is a vector in the head's frame; the head's pose relative to the torso's
heading frame is known to the robot (joint angles and IMU tilt), so the ball's world position is
that vector turned into the torso's heading frame and placed with the *estimated* pose. Out of
view the last world position is kept, with its age. `truth=True` gives ground truth (debug).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..sim.sensors import see

POSE_SIGMA_M = 0.05      # m, per axis: the estimated torso position's error
POSE_SIGMA_DEG = 3.0     # deg: the estimated heading's error
POSE_TAU_S = 2.0         # s: the error's correlation time (a localisation filter's error drifts, it
                         # does not jump every frame): a Gauss-Markov process, stationary sigmas above


@dataclass(frozen=True)
class Percept:
    time: float                        # s (the world's clock)
    x: float                           # m, estimated torso position
    y: float
    yaw_deg: float                     # deg, estimated heading (x axis of the torso), (-180, 180]
    ball: tuple[float, float] | None   # m, the ball's believed world position (None: never seen)
    ball_seen: bool                    # seen in this percept
    ball_age_s: float                  # s since last seen (0 when seen now; inf when never)

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.yaw_deg)


def _wrap(deg: float) -> float:
    if -180.0 < deg <= 180.0:
        return deg
    return (deg + 180.0) % 360.0 - 180.0


class Senses:
    """The robot's senses on `world` (a Simulator), seeded: the same seed and world give the
    same percepts. Reads the world only through torso_pose(), ball_position(), model and data."""

    def __init__(self, world, seed: int = 0, noise: bool = True, truth: bool = False):
        self.world = world
        self.noise = bool(noise)
        self.truth = bool(truth)
        self.reset(seed)

    def reset(self, seed: int = 0) -> None:
        self.rng = np.random.default_rng([int(seed), 0xB0])
        self._ball: tuple[float, float] | None = None
        self._seen_t: float | None = None
        self._err: np.ndarray | None = None      # (dx, dy, dyaw) of the pose estimate
        self._err_t = 0.0

    def _pose(self) -> tuple[float, float, float]:
        pos, yaw = self.world.torso_pose()
        x, y = float(pos[0]), float(pos[1])
        if self.noise and not self.truth:
            t = float(self.world.data.time)
            sig = np.array([POSE_SIGMA_M, POSE_SIGMA_M, POSE_SIGMA_DEG])
            fresh = self.rng.normal(0.0, 1.0, 3) * sig
            if self._err is None or t < self._err_t:
                self._err = fresh
            else:
                a = math.exp(-(t - self._err_t) / POSE_TAU_S)
                self._err = a * self._err + math.sqrt(1.0 - a * a) * fresh
            self._err_t = t
            x, y = x + float(self._err[0]), y + float(self._err[1])
            yaw = yaw + float(self._err[2])
        return x, y, _wrap(float(yaw))

    def _sight(self) -> tuple[float, float] | None:
        """The ball relative to the torso, in its heading frame (x along the heading), or None."""
        w = self.world
        seen = see(w, {"ball": w.ball_position()}, self.rng if (self.noise and not self.truth) else None)
        if not seen:
            return None
        s = seen[0]
        az, el = math.radians(s.azimuth_deg), math.radians(s.elevation_deg)
        v = s.distance * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        d = w.data
        hid = w.model.body("head").id
        world_v = d.xmat[hid].reshape(3, 3) @ v + d.xpos[hid]      # the head's pose: proprioception
        tpos, tyaw = w.torso_pose()
        rel = world_v - tpos
        c, sn = math.cos(math.radians(tyaw)), math.sin(math.radians(tyaw))
        return (c * rel[0] + sn * rel[1], -sn * rel[0] + c * rel[1])

    def perceive(self) -> Percept:
        t = float(self.world.data.time)
        if self.truth:
            pos, yaw = self.world.torso_pose()
            b = self.world.ball_position()
            return Percept(t, float(pos[0]), float(pos[1]), _wrap(float(yaw)), (float(b[0]), float(b[1])), True, 0.0)
        x, y, yaw = self._pose()
        rel = self._sight()
        seen = rel is not None
        if seen:
            c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
            self._ball = (x + c * rel[0] - s * rel[1], y + s * rel[0] + c * rel[1])
            self._seen_t = t
        age = 0.0 if seen else (math.inf if self._seen_t is None else max(0.0, t - self._seen_t))
        return Percept(t, x, y, yaw, self._ball, seen, age)


__all__ = ["Senses", "Percept", "POSE_SIGMA_M", "POSE_SIGMA_DEG", "POSE_TAU_S"]
