"""Sensors as the robot has them: joint angles (every cycle, noise-free), gyroscope and
accelerometer in the torso (noisy), a force sensor under each foot, the torso pose (ground
truth, for tasks), and noisy vision: distance and angles to objects inside a 120-degree cone
of the head, every third cycle (60 ms), as the server's restricted vision gives them."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GYRO_NOISE = 0.01         # rad/s, Gaussian
ACCEL_NOISE = 0.05        # m/s^2
VISION_PERIOD = 0.06      # s
VISION_CONE_DEG = 120.0   # full horizontal and vertical opening
# Vision noise, after the server's constants (distance sigma 0.0965, angle sigma 0.1225 deg):
# the distance error is Gaussian with sigma VISION_DIST_SIGMA / 10 per metre of distance plus a
# VISION_DIST_FLOOR of 1 cm (proportional distance noise); the angles get VISION_ANGLE_SIGMA_DEG.
VISION_DIST_SIGMA = 0.0965
VISION_DIST_PER_M = VISION_DIST_SIGMA / 10   # the sigma per metre actually applied
VISION_DIST_FLOOR = 0.01                      # m
VISION_ANGLE_SIGMA_DEG = 0.1225


@dataclass
class Perception:
    time: float
    joints_deg: dict[str, float]
    gyro: np.ndarray              # rad/s, torso frame
    accel: np.ndarray             # m/s^2, torso frame
    foot_force: dict[str, float]  # N, per force sensor (lfoot_touch, rfoot_touch, ...)
    torso_pos: np.ndarray         # ground truth, world
    torso_yaw_deg: float


def _sensor(sim, name: str) -> np.ndarray:
    m = sim.model
    s = m.sensor(name)
    return sim.data.sensordata[s.adr[0]:s.adr[0] + s.dim[0]].copy()


def read(sim, rng: np.random.Generator | None = None) -> Perception:
    """Everything the robot senses in one cycle; with `rng` the IMU readings are noisy."""
    q = np.degrees(sim.data.qpos[sim.qadr])
    gyro, accel = _sensor(sim, "gyro"), _sensor(sim, "accel")
    if rng is not None:
        gyro = gyro + rng.normal(0, GYRO_NOISE, 3)
        accel = accel + rng.normal(0, ACCEL_NOISE, 3)
    feet = {n: float(_sensor(sim, n)[0]) for n in sim.info.foot_sensors}
    pos, yaw = sim.torso_pose()
    return Perception(float(sim.data.time), dict(zip(sim.joint_names, map(float, q))), gyro, accel, feet, pos, yaw)


@dataclass
class Seen:
    name: str
    distance: float        # m
    azimuth_deg: float     # left positive, in the head's frame
    elevation_deg: float


def see(sim, objects: dict[str, np.ndarray], rng: np.random.Generator | None = None) -> list[Seen]:
    """Objects (name -> world position) inside the head's 120-degree cone, with noise."""
    m, d = sim.model, sim.data
    hid = m.body("head").id
    p, R = d.xpos[hid], d.xmat[hid].reshape(3, 3)
    half = math.radians(VISION_CONE_DEG / 2)
    out = []
    for name, w in objects.items():
        v = R.T @ (np.asarray(w, dtype=float) - p)
        dist = float(np.linalg.norm(v))
        if dist < 1e-6:
            continue
        az = math.atan2(v[1], v[0])
        el = math.atan2(v[2], math.hypot(v[0], v[1]))
        if abs(az) > half or abs(el) > half:
            continue
        if rng is not None:
            dist = max(0.0, dist + rng.normal(0, VISION_DIST_PER_M * dist + VISION_DIST_FLOOR))
            az += math.radians(rng.normal(0, VISION_ANGLE_SIGMA_DEG))
            el += math.radians(rng.normal(0, VISION_ANGLE_SIGMA_DEG))
        out.append(Seen(name, dist, math.degrees(az), math.degrees(el)))
    return out


def field_objects(sim) -> dict[str, np.ndarray]:
    """The ball and the four goal posts, world positions."""
    from .model import FIELD_LENGTH, GOAL_HEIGHT, GOAL_WIDTH
    L, W = FIELD_LENGTH / 2, GOAL_WIDTH / 2
    return {"ball": sim.ball_position(),
            "goal_opp_l": np.array([L, W, GOAL_HEIGHT]), "goal_opp_r": np.array([L, -W, GOAL_HEIGHT]),
            "goal_own_l": np.array([-L, W, GOAL_HEIGHT]), "goal_own_r": np.array([-L, -W, GOAL_HEIGHT])}


class Vision:
    """Noisy vision every VISION_PERIOD seconds: `poll(sim)` returns a list when a new
    perception is due, else None."""

    def __init__(self, seed: int = 0, noise: bool = True):
        self.rng = np.random.default_rng(seed) if noise else None
        self.next_t = 0.0

    def poll(self, sim, objects: dict | None = None) -> list[Seen] | None:
        t = float(sim.data.time)
        if t + 1e-9 < self.next_t:
            return None
        self.next_t = t + VISION_PERIOD
        return see(sim, objects if objects is not None else field_objects(sim), self.rng)
