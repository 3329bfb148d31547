"""Search algorithms over a ParamSpace's unit box, speaking ask/tell like pycma.

Every algorithm MAXIMISES. `ask()` returns a list of unit-box vectors (numpy arrays in [0, 1]^n),
`tell(candidates, fitnesses)` takes their (averaged) fitness, `answer()` is the vector the
algorithm would hand back now (for CMA-ES and CEM the distribution mean, not the luckiest
sample). Each algorithm carries its own random state and is a function of its seed and of the
fitnesses it was told: the harness's checkpoint (data only, no pickle) rebuilds one by replaying
its ask/tell history, which continues exactly where it stopped.

Step sizes are given the way the paper gives them, in degrees; `deg_to_unit` turns an angle
into per-parameter unit-box steps: an angle parameter moves X° (X / range width), any other
parameter (seconds, metres) moves X/10 of its SIGMA (so "10°" is one SIGMA).
"""

from __future__ import annotations

import numpy as np

from ..params import ParamSpace


def deg_to_unit(space: ParamSpace, deg: float) -> np.ndarray:
    span = np.where(space.upper > space.lower, space.upper - space.lower, 1.0)
    per = np.array([deg if u == "deg" else s * deg / 10.0 for u, s in zip(space.units, space.sigma)])
    return per / span


class Algorithm:
    """Base class: subclasses implement ask/tell/answer and set `popsize`."""

    name = "base"

    def __init__(self, space: ParamSpace, popsize: int, seed: int, generations: int | None = None):
        self.n = len(space)
        self.popsize = int(popsize)
        self.generations = generations            # planned number of generations (for schedules)
        self.generation = 0
        self.rng = np.random.default_rng(seed)
        self.x0 = np.clip(space.to_unit(space.defaults), 0.0, 1.0)
        self.best_x = self.x0.copy()             # best candidate seen so far (its noisy mean)
        self.best_f = -np.inf

    def ask(self) -> list[np.ndarray]:
        raise NotImplementedError

    def tell(self, xs: list[np.ndarray], fs) -> None:
        fs = np.asarray(fs, dtype=float)
        i = int(np.argmax(fs))
        if fs[i] > self.best_f:
            self.best_f, self.best_x = float(fs[i]), np.array(xs[i], dtype=float)
        self._tell(xs, fs)
        self.generation += 1

    def _tell(self, xs, fs) -> None:
        raise NotImplementedError

    def answer(self) -> np.ndarray:
        return self.best_x.copy()


class CMAES(Algorithm):
    """CMA-ES through pycma: mean at the seed, per-parameter stds from SIGMA, bounds from RANGE.

    pycma draws from numpy's *global* generator (its `seed` option only calls np.random.seed).
    So we give pycma a RandomState of our own as `randn`, and also keep a copy of the global
    state, swapped in around every call, for any other draw pycma makes. The search is
    reproducible (a replay of its ask/tell history rebuilds it exactly) and unaffected by anyone
    else's use of np.random in this process."""

    name = "cma"

    def __init__(self, space, popsize, seed, generations=None, sigma0: float = 1.0):
        super().__init__(space, popsize, seed, generations)
        import cma
        self.sigma0 = float(sigma0)
        stds = np.clip(space.unit_sigma, 1e-6, None)
        self._rs = np.random.RandomState(int(seed % (2**32 - 1)))
        saved = np.random.get_state()
        try:
            self.es = cma.CMAEvolutionStrategy(
                self.x0, sigma0,
                {"CMA_stds": stds, "bounds": [0.0, 1.0], "popsize": self.popsize,
                 "seed": int(seed % (2**32 - 1)) + 1, "randn": self._rs.randn, "verbose": -9, "verb_log": 0,
                 "verb_disp": 0, "tolfun": 0, "tolfunhist": 0, "tolx": 0, "tolstagnation": 1e9,
                 "tolflatfitness": 1e9, "maxiter": np.inf, "maxfevals": np.inf})
            self._np_state = np.random.get_state()
        finally:
            np.random.set_state(saved)

    def _swap(self, fn, *a):
        saved = np.random.get_state()
        np.random.set_state(self._np_state)
        try:
            return fn(*a)
        finally:
            self._np_state = np.random.get_state()
            np.random.set_state(saved)

    def ask(self):
        xs = self._swap(self.es.ask)
        return [np.clip(np.asarray(x, dtype=float), 0.0, 1.0) for x in xs]

    def _tell(self, xs, fs):
        self._swap(self.es.tell, [np.asarray(x) for x in xs], list(-fs))  # pycma minimises

    def answer(self):
        return np.clip(np.asarray(self.es.result.xfavorite, dtype=float), 0.0, 1.0)


class HillClimbing(Algorithm):
    """Hill climbing: each generation re-scores the current point with fresh noise (slot 0) and
    samples `popsize - 1` Gaussian neighbours of it (initial step 10°, decaying linearly to a
    tenth of that over the planned generations); it moves to the best neighbour when that beats
    the current point's fresh score. Re-scoring keeps one lucky sample from freezing the climb."""

    name = "hc"

    def __init__(self, space, popsize, seed, generations=None, step_deg: float = 10.0, final_frac: float = 0.1):
        super().__init__(space, popsize, seed, generations)
        self.step0 = deg_to_unit(space, step_deg)
        self.final_frac = final_frac
        self.current = self.x0.copy()
        self.current_f = -np.inf

    def step(self) -> np.ndarray:
        g = max((self.generations or 1) - 1, 1)
        frac = 1.0 - (1.0 - self.final_frac) * min(self.generation / g, 1.0)
        return self.step0 * frac

    def ask(self):
        s = self.step()
        xs = [self.current.copy()]
        xs += [np.clip(self.current + s * self.rng.standard_normal(self.n), 0, 1) for _ in range(self.popsize - 1)]
        return xs[: self.popsize]

    def _tell(self, xs, fs):
        self.current_f = float(fs[0])
        if len(fs) > 1:
            i = 1 + int(np.argmax(fs[1:]))
            if fs[i] > self.current_f:
                self.current, self.current_f = np.array(xs[i]), float(fs[i])

    def answer(self):
        return self.current.copy()


class CrossEntropy(Algorithm):
    """Cross-entropy method: independent Gaussians per parameter (initial sigma 30°), refitted
    each generation to the elite fraction, with smoothing and a small noise floor."""

    name = "cem"

    def __init__(self, space, popsize, seed, generations=None, sigma_deg: float = 30.0,
                 elite_frac: float = 0.2, alpha: float = 0.7, floor_deg: float = 0.5):
        super().__init__(space, popsize, seed, generations)
        self.mean = self.x0.copy()
        self.std = deg_to_unit(space, sigma_deg)
        self.floor = deg_to_unit(space, floor_deg)
        self.n_elite = max(2, int(round(elite_frac * self.popsize)))
        self.alpha = alpha

    def ask(self):
        return [np.clip(self.mean + self.std * self.rng.standard_normal(self.n), 0, 1) for _ in range(self.popsize)]

    def _tell(self, xs, fs):
        order = np.argsort(-fs, kind="stable")[: self.n_elite]
        elite = np.array([xs[i] for i in order])
        self.mean = self.alpha * elite.mean(axis=0) + (1 - self.alpha) * self.mean
        self.std = np.maximum(self.alpha * elite.std(axis=0) + (1 - self.alpha) * self.std, self.floor)

    def answer(self):
        return self.mean.copy()


class Genetic(Algorithm):
    """A real-coded genetic algorithm in a box of ±30° around the seed (clipped to RANGE):
    uniform random initial population in the box (the seed included), tournament selection,
    blend crossover, Gaussian mutation, two elites carried over (and re-evaluated with fresh
    noise, which keeps a lucky outlier from ruling the population)."""

    name = "ga"

    def __init__(self, space, popsize, seed, generations=None, bound_deg: float = 30.0,
                 mutation_deg: float = 5.0, p_mut: float = 0.2, n_elite: int = 2, tournament: int = 3):
        super().__init__(space, popsize, seed, generations)
        r = deg_to_unit(space, bound_deg)
        self.lo = np.clip(self.x0 - r, 0, 1)
        self.hi = np.clip(self.x0 + r, 0, 1)
        self.mut = deg_to_unit(space, mutation_deg)
        self.p_mut, self.n_elite, self.k = p_mut, min(n_elite, self.popsize - 1), tournament
        pop = [self.lo + (self.hi - self.lo) * self.rng.random(self.n) for _ in range(self.popsize)]
        pop[0] = self.x0.copy()
        self.pop = pop
        self.last_best = self.x0.copy()

    def ask(self):
        return [p.copy() for p in self.pop]

    def _pick(self, xs, fs):
        idx = self.rng.integers(0, len(xs), size=self.k)
        return xs[int(idx[np.argmax(fs[idx])])]

    def _tell(self, xs, fs):
        order = np.argsort(-fs, kind="stable")
        self.last_best = np.array(xs[order[0]])
        new = [np.array(xs[i]) for i in order[: self.n_elite]]
        while len(new) < self.popsize:
            a, b = self._pick(xs, fs), self._pick(xs, fs)
            w = self.rng.uniform(-0.25, 1.25, size=self.n)      # BLX-style blend
            child = a + w * (b - a)
            m = self.rng.random(self.n) < self.p_mut
            child = child + m * self.mut * self.rng.standard_normal(self.n)
            new.append(np.clip(child, self.lo, self.hi))
        self.pop = new

    def answer(self):
        return self.last_best.copy()


class RandomGuessing(Algorithm):
    """Random weight guessing: Gaussian guesses (sigma 30°) around the seed; the answer is the
    best guess (by its averaged fitness; the harness re-evaluates it with fresh noise)."""

    name = "rwg"

    def __init__(self, space, popsize, seed, generations=None, sigma_deg: float = 30.0):
        super().__init__(space, popsize, seed, generations)
        self.std = deg_to_unit(space, sigma_deg)

    def ask(self):
        return [np.clip(self.x0 + self.std * self.rng.standard_normal(self.n), 0, 1) for _ in range(self.popsize)]

    def _tell(self, xs, fs):
        pass


ALGORITHMS: dict[str, type[Algorithm]] = {
    "cma": CMAES, "hc": HillClimbing, "cem": CrossEntropy, "ga": Genetic, "rwg": RandomGuessing,
}

# The paper's best configuration per algorithm at 15,000 samples (popsize, avg).
PAPER_CONFIGS = {"cma": (30, 10), "hc": (30, 10), "cem": (100, 5), "ga": (100, 5), "rwg": (1, 5)}


def make_algorithm(name: str, space: ParamSpace, popsize: int, seed: int, generations: int | None = None,
                   sigma0: float = 1.0) -> Algorithm:
    """`sigma0` scales every step size (CMA-ES's initial sigma in units of SIGMA; the baselines'
    degree steps): 1.0 is the paper's settings."""
    try:
        cls = ALGORITHMS[name]
    except KeyError:
        raise ValueError(f"unknown algorithm '{name}' (choose from {', '.join(ALGORITHMS)})") from None
    if sigma0 == 1.0:
        return cls(space, popsize, seed, generations)
    if cls is CMAES:
        return cls(space, popsize, seed, generations, sigma0=sigma0)
    key = {"hc": "step_deg", "cem": "sigma_deg", "ga": "bound_deg", "rwg": "sigma_deg"}[name]
    base = {"step_deg": 10.0, "sigma_deg": 30.0, "bound_deg": 30.0}[key]
    return cls(space, popsize, seed, generations, **{key: base * sigma0})
