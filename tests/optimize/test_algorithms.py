"""Each algorithm improves a noisy quadratic within its budget and never exceeds it."""

import numpy as np
import pytest

from skilldsl.optimize import ALGORITHMS, make_algorithm, optimize
from skilldsl.optimize.algorithms import deg_to_unit
from skilldsl.params import Param, ParamSpace
from skilldsl.tasks.quadratic import NoisyQuadratic


class CountingQuadratic(NoisyQuadratic):
    calls = 0

    def evaluate(self, values, seed):
        type(self).calls += 1
        return super().evaluate(values, seed)


@pytest.mark.parametrize("algo", sorted(ALGORITHMS))
def test_improves_noisy_quadratic_within_budget(algo):
    task = CountingQuadratic(n=4, noise=0.5)
    CountingQuadratic.calls = 0
    budget = 1900            # not a multiple of popsize * avg: the remainder must stay unused
    res = optimize(task, task.space(), algo=algo, budget=budget, popsize=20, avg=3, seed=7, workers=1)
    s = res.summary
    search_calls = CountingQuadratic.calls - 2 * 10           # seed and answer re-evaluations
    assert search_calls == s["evaluations"] <= budget
    assert s["evaluations"] == (budget // 60) * 60
    # seed fitness is -16 (4 parameters 20 deg = 2 widths away); every method must at least halve it
    assert s["seed_fitness"]["mean"] < -14
    assert s["final"]["mean"] > s["seed_fitness"]["mean"] / 2, s
    assert s["final"]["runs"] == 10


def test_cma_answer_is_the_distribution_mean():
    space = NoisyQuadratic().space()
    a = make_algorithm("cma", space, 8, seed=3)
    xs = a.ask()
    a.tell(xs, np.arange(8.0))
    assert np.allclose(a.answer(), np.clip(a.es.result.xfavorite, 0, 1))
    assert not any(np.allclose(a.answer(), x) for x in xs)


def test_cma_ignores_and_preserves_the_global_numpy_generator():
    space = NoisyQuadratic().space()
    a1, a2 = make_algorithm("cma", space, 6, seed=5), make_algorithm("cma", space, 6, seed=5)
    np.random.seed(1)
    x1 = a1.ask()
    after = np.random.random()
    np.random.seed(2)                              # someone else reseeds the global generator
    x2 = a2.ask()
    assert all(np.array_equal(u, v) for u, v in zip(x1, x2))
    np.random.seed(1)
    assert np.random.random() == after             # our calls did not consume the global stream


def test_candidates_stay_in_the_unit_box_and_ga_in_its_30_degree_box():
    space = ParamSpace([Param("a", 80.0, -90, 90, 10, "deg"), Param("t", 0.1, 0.02, 0.5, 0.02, "s")])
    for name in ALGORITHMS:
        alg = make_algorithm(name, space, 12, seed=0, generations=5)
        for _ in range(5):
            xs = alg.ask()
            assert len(xs) == 12
            assert all(((x >= 0) & (x <= 1)).all() for x in xs)
            alg.tell(xs, [-float(np.sum(x ** 2)) for x in xs])
    ga = make_algorithm("ga", space, 30, seed=0)
    r = deg_to_unit(space, 30)
    for _ in range(4):
        xs = ga.ask()
        assert all((np.abs(x - ga.x0) <= r + 1e-12).all() for x in xs)
        ga.tell(xs, list(np.random.default_rng(0).random(30)))


def test_hill_climbing_step_decays_linearly():
    space = NoisyQuadratic().space()
    hc = make_algorithm("hc", space, 5, seed=0, generations=11)
    first = hc.step().copy()
    assert np.allclose(first, deg_to_unit(space, 10.0))
    steps = []
    for _ in range(11):
        steps.append(hc.step()[0])
        xs = hc.ask()
        hc.tell(xs, [0.0] * 5)
    assert np.allclose(np.diff(steps), np.diff(steps)[0])   # linear
    assert steps[-1] == pytest.approx(first[0] * 0.1)


def test_unknown_algorithm():
    with pytest.raises(ValueError, match="unknown algorithm"):
        make_algorithm("pso", NoisyQuadratic().space(), 4, 0)
