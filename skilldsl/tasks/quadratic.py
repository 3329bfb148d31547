"""A cheap, noisy test problem with the shape of a skill optimisation (no simulator).

fitness = -sum(((x - optimum) / width)^2) + noise * N(0, 1), the noise drawn from the seed,
so repeated evaluations of one vector differ and identical (vector, seed) pairs agree.
`nan_every` / `raise_every` inject failures (a seed divisible by k returns NaN / raises) to
exercise the harness's penalty path; `interrupt_at=n` raises KeyboardInterrupt (as Ctrl-C would)
at the n-th evaluation of this object, once, for the checkpoint and resume paths. `calls` counts
the evaluations made through this object.
"""

from __future__ import annotations

import numpy as np

from ..params import Param, ParamSpace
from .base import Evaluation, Task


class NoisyQuadratic(Task):
    name = "quadratic"
    unit = ""
    penalty = -1e3

    def __init__(self, n: int = 4, optimum: float = 20.0, width: float = 10.0, noise: float = 0.5,
                 nan_every: int = 0, raise_every: int = 0, interrupt_at: int = 0):
        self.n, self.optimum, self.width, self.noise = n, float(optimum), float(width), float(noise)
        self.nan_every, self.raise_every = nan_every, raise_every
        self.interrupt_at, self.calls, self.fired = interrupt_at, 0, False

    def space(self) -> ParamSpace:
        return ParamSpace(Param(f"p{i}", 0.0, -90.0, 90.0, 10.0, "deg") for i in range(self.n))

    def evaluate(self, values, seed):
        self.calls += 1
        if self.calls == self.interrupt_at and not self.fired:
            self.fired = True
            raise KeyboardInterrupt
        if self.raise_every and seed % self.raise_every == 0:
            raise RuntimeError(f"injected failure for seed {seed}")
        if self.nan_every and seed % self.nan_every == 0:
            return Evaluation(float("nan"))
        x = np.array([values[f"p{i}"] for i in range(self.n)], dtype=float)
        f = -float(np.sum(((x - self.optimum) / self.width) ** 2))
        f += self.noise * float(np.random.default_rng(seed).standard_normal())
        return Evaluation(f, {"distance": float(np.linalg.norm(x - self.optimum))})

    def describe(self):
        return {**super().describe(), "n": self.n, "optimum": self.optimum, "noise": self.noise}
