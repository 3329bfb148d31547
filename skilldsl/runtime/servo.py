"""The servo model: desired joint targets (degrees, from the keyframe player) -> the command a
joint receives each 20 ms cycle. One model, used by every execution path (the per-cycle loop,
open-loop segments rolled out in C, batches of seeds).

Per cycle and joint, in this order:
1. command noise: with noise on, a Gaussian of `noise_deg` is added to the desired target (the
   league's motors have slight actuation noise; the draw for cycle k of a run depends only on
   the run's seed and k, so any execution path sees the same noise);
2. the joint limits clamp the target;
3. the league's speed cap: the command moves at most max_speed x cycle towards the target
   (max_speed per joint, from the robot profile: type 2's ankles differ).

The world (skilldsl.sim) turns the command into torque with its actuators (kp, kv, +-max_torque).
"""

from __future__ import annotations

import math

import numpy as np

NOISE_BLOCK = 256          # cycles per independently seeded block of command noise


class CommandNoise:
    """Seeded command noise with random access by cycle: `block(k0, n)` is the (n, joints)
    array of draws for cycles k0 .. k0+n-1 of the run seeded `seed` (radians)."""

    def __init__(self, seed: int, njoints: int, sigma_rad: float):
        self.seed = int(seed)
        self.nj = int(njoints)
        self.sigma = float(sigma_rad)
        self._blocks: dict[int, np.ndarray] = {}

    def _block(self, b: int) -> np.ndarray:
        blk = self._blocks.get(b)
        if blk is None:
            rng = np.random.default_rng([self.seed & 0xFFFFFFFF, b, 0x5E7C0])
            blk = rng.normal(0.0, self.sigma, (NOISE_BLOCK, self.nj))
            if len(self._blocks) > 64:
                self._blocks.clear()
            self._blocks[b] = blk
        return blk

    def block(self, k0: int, n: int) -> np.ndarray:
        if self.sigma <= 0 or n <= 0:
            return np.zeros((max(n, 0), self.nj))
        out = np.empty((n, self.nj))
        k, i = int(k0), 0
        while i < n:
            b, off = divmod(k, NOISE_BLOCK)
            take = min(NOISE_BLOCK - off, n - i)
            out[i:i + take] = self._block(b)[off:off + take]
            i += take
            k += take
        return out


class Servo:
    """Clamp and rate-limit desired targets into joint commands (radians)."""

    def __init__(self, robot, noise_deg: float = 0.0):
        self.lo = np.radians([j.lo for j in robot.joints])
        self.hi = np.radians([j.hi for j in robot.joints])
        self.cycle = float(robot.control.cycle)
        self.max_step = np.array([j.max_speed for j in robot.joints]) * self.cycle
        self.noise_deg = float(noise_deg)

    def noise(self, seed: int) -> CommandNoise:
        return CommandNoise(seed, len(self.lo), math.radians(self.noise_deg))

    def commands(self, desired_deg: np.ndarray, previous: np.ndarray, noise: np.ndarray | None = None) -> np.ndarray:
        """desired_deg: (n, joints) or (batch, n, joints); previous: the command before the first
        cycle ((joints,) or (batch, joints)); noise: radians, the shape of desired_deg, or None.
        Returns the commands, the shape of desired_deg. The speed cap is sequential in time; the
        loop runs over cycles with whole (batch x joints) rows, so batches amortise it."""
        target = np.radians(desired_deg)
        if noise is not None:
            target = target + noise
        target = np.minimum(np.maximum(target, self.lo), self.hi)
        out = np.empty_like(target)
        c = np.array(previous, dtype=float)
        hi, lo = self.max_step, -self.max_step
        if target.ndim == 2:
            for k in range(target.shape[0]):
                c = c + np.minimum(np.maximum(target[k] - c, lo), hi)
                out[k] = c
        else:
            for k in range(target.shape[1]):
                c = c + np.minimum(np.maximum(target[:, k] - c, lo), hi)
                out[:, k] = c
        return out
