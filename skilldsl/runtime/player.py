"""Keyframe timing: which joint targets a compiled skill commands at each control cycle.

Pure numbers, no simulator. The semantics (docs/simulator.md, "Runs"):

- A skill starts at cycle 0 with keyframe 1. Keyframe k starts at the sum of the waits before
  it and lasts `wait` seconds; a cycle at time t (seconds since the skill started) belongs to
  the keyframe whose interval [start, start + wait) holds t. Waits that are not a multiple of the
  20 ms cycle therefore round up to the next cycle; a keyframe with wait 0 is entered and left in
  the same instant (its pose becomes the "previous pose" of the next keyframe, nothing else).
- "step": the keyframe's targets are commanded from the keyframe's first cycle on.
  "linear": the command ramps from the previous keyframe's targets (for the first keyframe:
  the pose commanded when the skill started) to this keyframe's targets, reaching
  prev + (target - prev) * min(1, (t + cycle - start) / wait) during the cycle at t, so a
  linear keyframe of wait 0.08 s reaches its targets on its 4th cycle.
- LOOP skills start over after the last keyframe (the previous pose of keyframe 1 is then the
  last keyframe's targets); one-shot skills hold their last keyframe's targets and report
  `done` once their duration has passed.
- Gain scales (setScale) are those of the keyframe in force; the IR carries them forward until
  the skill ends, and a new skill starts with all scales 1.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..skill import CompiledSkill

EPS = 1e-9


class KeyframePlayer:
    """Plays one CompiledSkill cycle by cycle: `step()` gives (targets_deg, scales) for the next
    cycle and advances the clock by one cycle."""

    def __init__(self, joint_order: Sequence[str], cycle: float = 0.02):
        self.joint_order = tuple(joint_order)
        self.cycle = float(cycle)
        self.skill: CompiledSkill | None = None
        self.n = 0                              # cycles played in the current skill
        self._hold = np.zeros(len(self.joint_order))
        self._ones = np.ones(len(self.joint_order))

    def start(self, skill: CompiledSkill, from_pose_deg: np.ndarray) -> None:
        """Make `skill` the active skill from the next cycle on; `from_pose_deg` (joint order) is
        the pose commanded so far (the first keyframe's previous pose when it is LINEAR)."""
        self.skill = skill
        self.n = 0
        self._start_pose = np.asarray(from_pose_deg, dtype=float).copy()
        if skill.keyframes:
            self._t, self._s, self._w, self._lin = skill.arrays(self.joint_order)
            self._starts = np.concatenate([[0.0], np.cumsum(self._w)])
            self._duration = float(self._starts[-1])
        else:
            self._duration = 0.0
        self._hold = self._start_pose.copy()

    @property
    def time(self) -> float:
        """Seconds since the active skill started (at the next cycle)."""
        return self.n * self.cycle

    @property
    def done(self) -> bool:
        """A one-shot skill whose keyframes have all been played (LOOP skills never are)."""
        if self.skill is None:
            return True
        if not self.skill.keyframes:
            return True
        if self.skill.loop and self._duration > EPS:
            return False
        return self.time >= self._duration - EPS

    def keyframe_at(self, t: float) -> tuple[int, float, int]:
        """(keyframe position, seconds into it, pass number) at skill time t."""
        d = self._duration
        npass = 0
        if self.skill.loop and d > EPS:
            npass = int((t + EPS) // d)
            t = t - npass * d
        k = int(np.searchsorted(self._starts, t + EPS, side="right") - 1)
        k = min(max(k, 0), len(self._w) - 1)
        # skip keyframes of wait 0 at this instant
        while k + 1 < len(self._w) and self._starts[k + 1] <= t + EPS:
            k += 1
        return k, t - self._starts[k], npass

    def peek(self) -> tuple[np.ndarray, np.ndarray]:
        """The (targets_deg, scales) of the next cycle, without advancing. The arrays are the
        player's own (read-only: copy before changing them)."""
        sk = self.skill
        if sk is None or not sk.keyframes:
            return self._hold.copy(), self._ones.copy()
        t = self.time
        if not sk.loop and t >= self._duration - EPS:
            return self._t[-1], self._s[-1]
        k, into, npass = self.keyframe_at(t)
        target = self._t[k]
        if self._lin[k] and self._w[k] > EPS:
            if k > 0:
                prev = self._t[k - 1]
            else:
                prev = self._start_pose if npass == 0 else self._t[-1]
            a = min(1.0, (into + self.cycle) / self._w[k])
            target = prev + (target - prev) * a
        return target, self._s[k]

    def step(self) -> tuple[np.ndarray, np.ndarray]:
        out = self.peek()
        self.n += 1
        return out

    def segment(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The (targets_deg, scales) of the next `n` cycles, arrays (n, joints), and the clock
        advanced by n cycles: the same numbers as n calls of `step()`, computed without a
        Python loop over cycles."""
        n = int(n)
        nj = len(self.joint_order)
        sk = self.skill
        if sk is None or not sk.keyframes:
            self.n += n
            return np.tile(self._hold, (n, 1)), np.ones((n, nj))
        ks = np.arange(self.n, self.n + n)
        self.n += n
        t = ks * self.cycle
        d = self._duration
        T, S, W, L = self._t, self._s, self._w, self._lin
        last = len(W) - 1
        if sk.loop and d > EPS:
            npass = np.floor_divide(t + EPS, d)
            tt = t - npass * d
        else:
            npass = np.zeros(n)
            tt = t
        k = np.searchsorted(self._starts, tt + EPS, side="right") - 1
        k = np.clip(k, 0, last)
        into = tt - self._starts[k]
        target = T[k].copy()
        scales = S[k].copy()
        lin = L[k] & (W[k] > EPS)
        if lin.any():
            i = np.nonzero(lin)[0]
            ki = k[i]
            prev = np.where((ki > 0)[:, None], T[np.maximum(ki - 1, 0)],
                            np.where((npass[i] == 0)[:, None], self._start_pose[None, :], T[-1][None, :]))
            a = np.minimum(1.0, (into[i] + self.cycle) / W[ki])
            target[i] = prev + (T[ki] - prev) * a[:, None]
        if not sk.loop:
            over = t >= d - EPS
            if over.any():
                target[over] = T[-1]
                scales[over] = S[-1]
        return target, scales
