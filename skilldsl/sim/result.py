"""RunResult: what one simulated run measured (displacement, falls, gait statistics)."""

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
    saturation_s: float = 0.0         # seconds with at least one servo at its torque limit
    ball_displacement: np.ndarray | None = None   # ball (dx, dy) world, from its placement
    measured_seconds: float = 0.0     # simulated seconds from the measure_from entry on
    recovered: int = 0                # falls followed by a successful get-up
    unstable: bool = False            # physics diverged (NaN); the run stopped there
    stopped_early: bool = False       # the run ended before its plan did (fall without recovery)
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
        }
        return {k: (float(v) if isinstance(v, (np.floating,)) else v) for k, v in out.items()}


class StatsAccumulator:
    """Per-cycle statistics from the start of the measured plan entry."""

    def __init__(self, cycle: float):
        self.cycle = cycle
        self.active = False
        self.n = 0

    def begin(self, pos: np.ndarray, yaw: float, t: float) -> None:
        self.active = True
        self.origin = np.array(pos[:2], dtype=float)
        self.yaw0 = yaw
        self.last_yaw = yaw
        self.turn = 0.0
        self.t0 = t
        self.n = 0
        self.pitch_sum = self.roll_sum = 0.0
        self.pitch_peak = self.roll_peak = 0.0
        self.flight = 0
        self.sat = 0
        self.drift = 0.0
        self.fwd = self.lat = 0.0

    def add(self, s) -> None:
        if not self.active:
            return
        self.n += 1
        p, r = math.degrees(s.pitch), math.degrees(s.roll)
        self.pitch_sum += p
        self.roll_sum += r
        self.pitch_peak = max(self.pitch_peak, abs(p))
        self.roll_peak = max(self.roll_peak, abs(r))
        if not s.lying and float(np.sum(s.feet_force)) <= 1e-6:
            self.flight += 1
        if s.saturated:
            self.sat += 1
        dyaw = (s.yaw - self.last_yaw + math.pi) % (2 * math.pi) - math.pi
        self.turn += dyaw
        self.last_yaw = s.yaw
        d = s.torso_pos[:2] - self.origin
        c, sn = math.cos(self.yaw0), math.sin(self.yaw0)
        self.fwd = c * d[0] + sn * d[1]
        self.lat = -sn * d[0] + c * d[1]
        self.drift = max(self.drift, abs(self.lat))
        self.t_end = s.time

    def fill(self, res: RunResult) -> None:
        if not self.active or self.n == 0:
            return
        res.forward_m, res.lateral_m = float(self.fwd), float(self.lat)
        res.turn_deg = float(math.degrees(self.turn))
        res.pitch_mean_deg = self.pitch_sum / self.n
        res.roll_mean_deg = self.roll_sum / self.n
        res.pitch_peak_deg, res.roll_peak_deg = self.pitch_peak, self.roll_peak
        res.flight_fraction = self.flight / self.n
        res.saturation_s = self.sat * self.cycle
        res.lateral_drift_m = float(self.drift)
        res.measured_seconds = self.n * self.cycle
