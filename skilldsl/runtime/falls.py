"""Fall detection from the torso's height and tilt (the run-time skill machine and the
simulator's statistics both use it)."""

from __future__ import annotations

import math

import numpy as np

# A fall: the torso centre below FALL_HEIGHT x the standing height, or tilted more than
# FALL_TILT_DEG from upright. Up again: above UP_HEIGHT x standing and within UP_TILT_DEG.
FALL_HEIGHT = 0.55
FALL_TILT_DEG = 55.0
UP_HEIGHT = 0.80
UP_TILT_DEG = 25.0


def torso_angles(R: np.ndarray) -> tuple[float, float, float]:
    """(yaw, pitch, roll) in rad from the torso's rotation matrix (body to world). Pitch is the
    forward lean of the torso's up axis in its heading frame, roll its lean to the right."""
    yaw = math.atan2(R[1, 0], R[0, 0])
    zx, zy, zz = R[0, 2], R[1, 2], R[2, 2]
    c, s = math.cos(yaw), math.sin(yaw)
    fwd = c * zx + s * zy
    left = -s * zx + c * zy
    return yaw, math.atan2(fwd, zz), math.atan2(-left, zz)


class FallDetector:
    def __init__(self, standing_z: float):
        self.standing_z = standing_z
        self.reset()

    def reset(self) -> None:
        self.lying = False
        self.direction: str | None = None
        self.times: list[float] = []

    def update(self, t: float, z: float, pitch: float, roll: float, nose_down: bool | None = None) -> tuple[bool, bool, str | None]:
        """(fell now, lying, direction) after a cycle ending at time t. `nose_down`: the torso's
        forward axis points below the horizon (decides front/back; else the sign of pitch)."""
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, math.cos(pitch) * math.cos(roll)))))
        if not self.lying:
            if z < FALL_HEIGHT * self.standing_z or tilt > FALL_TILT_DEG:
                self.lying = True
                front = nose_down if nose_down is not None else pitch >= 0
                self.direction = "front" if front else "back"
                self.times.append(t)
                return True, True, self.direction
            return False, False, None
        if z > UP_HEIGHT * self.standing_z and tilt < UP_TILT_DEG:
            self.lying = False
            self.direction = None
        elif nose_down is not None:
            self.direction = "front" if nose_down else "back"    # it may have rolled over
        return False, self.lying, self.direction

    @staticmethod
    def upright(standing_z: float, z: float, pitch: float, roll: float) -> bool:
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, math.cos(pitch) * math.cos(roll)))))
        return z > UP_HEIGHT * standing_z and tilt < UP_TILT_DEG
