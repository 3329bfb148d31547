"""`common_seeds` (`--common-seeds`): every candidate of a generation runs the same trials (common
random numbers), so the search ranks candidates on the same noise; re-evaluations are unchanged."""

import json
from collections import defaultdict

import numpy as np
import pytest

from skilldsl.cli import main
from skilldsl.optimize import Interrupted, RunError, optimize
from skilldsl.optimize.harness import derive_seed
from skilldsl.tasks.quadratic import NoisyQuadratic

KW = dict(budget=96, popsize=6, avg=4, seed=5, workers=1, reeval_runs=4)


def _records(out):
    return [json.loads(line) for line in (out / "evaluations.jsonl").read_text().splitlines()]


def _clean(t, params):
    """The quadratic without its noise."""
    return NoisyQuadratic(n=t.n, optimum=t.optimum, width=t.width, noise=0.0).evaluate(params, 0).fitness


def test_every_candidate_of_a_generation_runs_the_same_trials(tmp_path):
    t = NoisyQuadratic(n=3)
    res = optimize(t, t.space(), out=tmp_path / "crn", common_seeds=True, **KW)
    search = [r for r in _records(tmp_path / "crn") if r["phase"] == "search"]
    assert len(search) == 96
    seeds = defaultdict(set)
    for r in search:
        seeds[(r["gen"], r["run"])].add(r["seed"])
        assert r["seed"] == derive_seed(5, 5, r["gen"], r["run"])
    assert all(len(s) == 1 for s in seeds.values())                        # one trial per (generation, run)
    assert len({s for v in seeds.values() for s in v}) == 4 * 4            # new trials every generation
    # the default run gives every evaluation its own seed; the re-evaluations are the same in both
    optimize(t, t.space(), out=tmp_path / "own", **KW)
    own = _records(tmp_path / "own")
    assert len({r["seed"] for r in own if r["phase"] == "search"}) == 96
    for phase in ("seed", "final"):
        assert ([r["seed"] for r in own if r["phase"] == phase]
                == [r["seed"] for r in _records(tmp_path / "crn") if r["phase"] == phase])
    assert res.summary["common_seeds"] is True
    assert "common_seeds" not in json.loads((tmp_path / "own" / "summary.json").read_text())


def test_with_common_seeds_the_ranking_in_a_generation_is_the_noise_free_one(tmp_path):
    """The quadratic's noise depends on the seed alone: on common trials it cancels between
    candidates, so each generation's candidates rank as the noise-free function ranks them. On
    their own trials, with noise as large as the differences, they do not."""
    t = NoisyQuadratic(n=3, noise=3.0)

    def rankings(out, **kw):
        optimize(t, t.space(), out=out, **KW, **kw)
        per = defaultdict(lambda: defaultdict(list))
        for r in _records(out):
            if r["phase"] == "search":
                per[r["gen"]][r["cand"]].append((r["fitness"], _clean(t, r["params"])))
        same = []
        for cands in per.values():
            noisy = [np.mean([f for f, _ in v]) for _, v in sorted(cands.items())]
            clean = [v[0][1] for _, v in sorted(cands.items())]
            same.append(list(np.argsort(noisy)) == list(np.argsort(clean)))
        return same

    assert all(rankings(tmp_path / "crn", common_seeds=True))
    assert not all(rankings(tmp_path / "own"))


def test_resume_keeps_the_setting_and_refuses_another(tmp_path):
    ref = optimize(NoisyQuadratic(), NoisyQuadratic().space(), common_seeds=True, **KW)
    task = NoisyQuadratic(interrupt_at=4 + 2 * 24 + 9)          # in the middle of generation 3
    with pytest.raises(Interrupted):
        optimize(task, task.space(), out=tmp_path / "r", common_seeds=True, **KW)
    with pytest.raises(RunError, match="common_seeds"):
        optimize(task, task.space(), out=tmp_path / "r", resume=True, **KW)
    resumed = optimize(task, task.space(), out=tmp_path / "r", resume=True, common_seeds=True, **KW)
    assert resumed.summary["params"] == pytest.approx(ref.summary["params"])
    assert resumed.summary["final"]["mean"] == pytest.approx(ref.summary["final"]["mean"])


def test_the_command_takes_the_option_and_records_it(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["optimize", "library/agents/A0.agent", "--skill", "WalkFront_S", "--budget", "4", "--popsize", "2",
               "--avg", "2", "--cap", "3", "--reeval", "1", "--common-seeds", "--workers", "1", "-q", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    assert json.loads((out / "summary.json").read_text())["common_seeds"] is True
    assert "--common-seeds" in (out / "command.txt").read_text()
    search = [r for r in _records(out) if r["phase"] == "search"]
    assert len(search) == 4 and len({r["seed"] for r in search}) == 2


def test_generations_in_which_every_candidate_ties_are_counted(tmp_path, capsys):
    """A parameter that changes nothing on the trials (a skill the agent does not play there):
    on common trials every candidate of a generation scores the same, and the summary and the
    printout say how many generations told the search nothing."""
    flat = NoisyQuadratic(n=3, width=1e12)          # the parameters move the fitness by ~1e-20
    res = optimize(flat, flat.space(), out=tmp_path / "flat", common_seeds=True, **KW)
    assert res.summary["tied_generations"] == res.summary["generations"] == 4
    live = NoisyQuadratic(n=3)
    assert optimize(live, live.space(), out=tmp_path / "live", common_seeds=True, **KW).summary["tied_generations"] == 0
    # without common seeds every candidate has its own noise: nothing to count, no key
    assert "tied_generations" not in optimize(flat, flat.space(), out=tmp_path / "own", **KW).summary
    from skilldsl.commands.optimize import tied_note
    assert tied_note(res.summary).startswith("4 of 4 generation(s) tied: every candidate scored the same")
