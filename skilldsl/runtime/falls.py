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
# Lying on a side: the torso's lateral axis within SIDE_DEG of vertical (a robot at rest on its
# side; a falling robot is past this only once it has come down, not at the cycle it is detected).
SIDE_DEG = 25.0
_SIDE_COS = math.cos(math.radians(SIDE_DEG))
SIDE_NAMES = {1: "right", -1: "left", 0: None}   # side_from_quat's values


def torso_angles(R: np.ndarray) -> tuple[float, float, float]:
    """(yaw, pitch, roll) in rad from the torso's rotation matrix (body to world). Pitch is the
    forward lean of the torso's up axis in its heading frame, roll its lean to the right."""
    yaw = math.atan2(R[1, 0], R[0, 0])
    zx, zy, zz = R[0, 2], R[1, 2], R[2, 2]
    c, s = math.cos(yaw), math.sin(yaw)
    fwd = c * zx + s * zy
    left = -s * zx + c * zy
    return yaw, math.atan2(fwd, zz), math.atan2(-left, zz)


def angles_from_quat(quat: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(yaw, pitch, roll) arrays in rad from torso orientations, quaternions (w, x, y, z) [..., 4]
    (the world's observations): `torso_angles` for many cycles at once."""
    q = np.asarray(quat, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    r00 = 1 - 2 * (y * y + z * z)
    r10 = 2 * (x * y + w * z)
    r02 = 2 * (x * z + w * y)
    r12 = 2 * (y * z - w * x)
    r22 = 1 - 2 * (x * x + y * y)
    yaw = np.arctan2(r10, r00)
    c, s = np.cos(yaw), np.sin(yaw)
    fwd = c * r02 + s * r12
    left = -s * r02 + c * r12
    return yaw, np.arctan2(fwd, r22), np.arctan2(-left, r22)


def nose_down_from_quat(quat: np.ndarray) -> np.ndarray:
    """The torso's forward axis points below the horizon (R[2, 0] < 0)."""
    q = np.asarray(quat, dtype=float)
    return 2 * (q[..., 1] * q[..., 3] - q[..., 0] * q[..., 2]) < 0


def side_from_quat(quat: np.ndarray) -> np.ndarray:
    """+1 where the torso lies on its right side (its left axis points up, within SIDE_DEG of
    vertical), -1 on its left side, 0 otherwise; quaternions (w, x, y, z) [..., 4]."""
    q = np.asarray(quat, dtype=float)
    r21 = 2 * (q[..., 2] * q[..., 3] + q[..., 0] * q[..., 1])      # world z of the body's y (left) axis
    return np.where(r21 > _SIDE_COS, 1, np.where(r21 < -_SIDE_COS, -1, 0))


def tilt_deg(pitch: np.ndarray, roll: np.ndarray) -> np.ndarray:
    return np.degrees(np.arccos(np.clip(np.cos(pitch) * np.cos(roll), -1.0, 1.0)))


class FallDetector:
    def __init__(self, standing_z: float):
        self.standing_z = standing_z
        self.reset()

    def reset(self) -> None:
        self.lying = False
        self.direction: str | None = None     # "front" | "back" while lying
        self.side: str | None = None          # "left" | "right" while lying squarely on a side
        self.times: list[float] = []

    def update(self, t: float, z: float, pitch: float, roll: float, nose_down: bool | None = None,
               side: int = 0) -> tuple[bool, bool, str | None]:
        """(fell now, lying, direction) after a cycle ending at time t. `nose_down`: the torso's
        forward axis points below the horizon (decides front/back; else the sign of pitch);
        `side`: `side_from_quat`'s value for the cycle (sets `self.side` while lying)."""
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, math.cos(pitch) * math.cos(roll)))))
        if not self.lying:
            if z < FALL_HEIGHT * self.standing_z or tilt > FALL_TILT_DEG:
                self.lying = True
                front = nose_down if nose_down is not None else pitch >= 0
                self.direction = "front" if front else "back"
                self.side = SIDE_NAMES[int(side)]
                self.times.append(t)
                return True, True, self.direction
            return False, False, None
        if z > UP_HEIGHT * self.standing_z and tilt < UP_TILT_DEG:
            self.lying = False
            self.direction = self.side = None
        else:
            if nose_down is not None:
                self.direction = "front" if nose_down else "back"    # it may have rolled over
            self.side = SIDE_NAMES[int(side)]
        return False, self.lying, self.direction

    def scan(self, t: np.ndarray, z: np.ndarray, pitch: np.ndarray, roll: np.ndarray,
             nose_down: np.ndarray, stop_at_fall: bool = False,
             side: np.ndarray | None = None) -> tuple[int | None, np.ndarray]:
        """`update` over many cycles at once (arrays, one entry per cycle). Returns (index of the
        first fall, or None; lying flag per cycle processed). With stop_at_fall the scan ends at
        the first fall (the detector's state is then that cycle's); otherwise it runs through."""
        n = len(z)
        if side is None:
            side = np.zeros(n, dtype=int)
        tilt = tilt_deg(pitch, roll)
        fall_c = (z < FALL_HEIGHT * self.standing_z) | (tilt > FALL_TILT_DEG)
        up_c = (z > UP_HEIGHT * self.standing_z) & (tilt < UP_TILT_DEG)
        lying = np.zeros(n, dtype=bool)
        first = None
        i = 0
        while i < n:
            if not self.lying:
                j = i + int(np.argmax(fall_c[i:])) if fall_c[i:].any() else n
                if j >= n:
                    break
                self.lying = True
                self.direction = "front" if bool(nose_down[j]) else "back"
                self.side = SIDE_NAMES[int(side[j])]
                self.times.append(float(t[j]))
                lying[j] = True
                if first is None:
                    first = j
                if stop_at_fall:
                    return first, lying[:j + 1]
                i = j + 1
            else:
                j = i + int(np.argmax(up_c[i:])) if up_c[i:].any() else n
                lying[i:j] = True
                if j > i:
                    self.direction = "front" if bool(nose_down[j - 1]) else "back"
                    self.side = SIDE_NAMES[int(side[j - 1])]
                if j >= n:
                    break
                self.lying = False
                self.direction = self.side = None
                i = j + 1
        return first, lying

    @staticmethod
    def upright(standing_z: float, z: float, pitch: float, roll: float) -> bool:
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, math.cos(pitch) * math.cos(roll)))))
        return z > UP_HEIGHT * standing_z and tilt < UP_TILT_DEG
