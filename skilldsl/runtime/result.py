"""RunResult: what one simulated run measured (displacement, falls, gait statistics), and
`measure`, which computes the statistics from the per-cycle observations."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class RunResult:
    forward_m: float = 0.0            # torso displacement along the heading at measure start
    lateral_m: float = 0.0            # ... to the left of it (final)
    turn_deg: float = 0.0             # heading change, unwrapped (left turn positive)
    falls: list[float] = field(default_factory=list)   # times (s since the run started)
    fell: bool = False
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    pitch_mean_deg: float = 0.0       # torso pitch (forward lean positive) over the measured part
    pitch_peak_deg: float = 0.0       # largest |pitch|
    roll_mean_deg: float = 0.0
    roll_peak_deg: float = 0.0
    flight_fraction: float = 0.0      # fraction of cycles with no foot on the ground
    lateral_drift_m: float = 0.0      # largest |lateral| over the measured part
    saturation_s: float = 0.0         # seconds with some servo at its torque limit, sampled at each control
                                      # cycle's last physics step (undercounts: docs/results.md, "What limits")
    ball_displacement: np.ndarray | None = None   # ball (dx, dy) world, from its placement
    measured_seconds: float = 0.0     # simulated seconds from the measure_from entry on
    recovered: int = 0                # falls followed by a successful get-up
    unstable: bool = False            # physics diverged (NaN); the run stopped there
    stopped_early: bool = False       # the run ended before its plan did (fall without recovery)
    time_limited: bool = False        # the run hit its hard simulated-time limit and was stopped
    final_pos: np.ndarray | None = None   # torso (x, y, z) at the end, world
    final_yaw_deg: float = 0.0
    trace: dict | None = None         # per-cycle arrays when asked for (record=True)

    @property
    def speed(self) -> float:
        """Forward speed over the measured part (m/s)."""
        return self.forward_m / self.measured_seconds if self.measured_seconds > 0 else 0.0

    def to_json(self) -> dict:
        out = {
            "forward_m": self.forward_m, "lateral_m": self.lateral_m, "turn_deg": self.turn_deg,
            "falls": list(self.falls), "fell": self.fell, "sim_seconds": self.sim_seconds,
            "wall_seconds": self.wall_seconds, "pitch_mean_deg": self.pitch_mean_deg,
            "pitch_peak_deg": self.pitch_peak_deg, "roll_mean_deg": self.roll_mean_deg,
            "roll_peak_deg": self.roll_peak_deg, "flight_fraction": self.flight_fraction,
            "lateral_drift_m": self.lateral_drift_m, "saturation_s": self.saturation_s,
            "ball_displacement": None if self.ball_displacement is None else [float(v) for v in self.ball_displacement],
            "measured_seconds": self.measured_seconds, "speed_mps": self.speed,
            "recovered": self.recovered, "unstable": self.unstable, "stopped_early": self.stopped_early,
            "time_limited": self.time_limited,
        }
        return {k: (float(v) if isinstance(v, (np.floating,)) else v) for k, v in out.items()}


def measure(res: RunResult, *, cycle: float, max_torque: float, origin: np.ndarray, yaw0: float,
            pos: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, roll: np.ndarray, feet: np.ndarray,
            max_force: np.ndarray, lying: np.ndarray) -> None:
    """Fill `res`'s displacement and gait statistics from per-cycle arrays of the measured part
    (every execution path calls this with the same arrays, so they agree exactly)."""
    n = len(yaw)
    if n == 0:
        return
    p, r = np.degrees(pitch), np.degrees(roll)
    res.pitch_mean_deg = float(np.sum(p) / n)
    res.roll_mean_deg = float(np.sum(r) / n)
    res.pitch_peak_deg = float(np.max(np.abs(p)))
    res.roll_peak_deg = float(np.max(np.abs(r)))
    res.flight_fraction = float(np.count_nonzero(~lying & (np.sum(feet, axis=1) <= 1e-6)) / n)
    res.saturation_s = float(np.count_nonzero(max_force >= 0.999 * max_torque) * cycle)
    dyaw = np.diff(np.concatenate([[yaw0], yaw]))
    dyaw = (dyaw + math.pi) % (2 * math.pi) - math.pi
    res.turn_deg = float(math.degrees(float(np.sum(dyaw))))
    d = pos[:, :2] - np.asarray(origin[:2], dtype=float)
    c, s = math.cos(yaw0), math.sin(yaw0)
    lat = -s * d[:, 0] + c * d[:, 1]
    res.forward_m = float(c * d[-1, 0] + s * d[-1, 1])
    res.lateral_m = float(lat[-1])
    res.lateral_drift_m = float(np.max(np.abs(lat)))
    res.measured_seconds = n * cycle
