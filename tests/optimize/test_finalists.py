"""The finalists' selection (optimize(..., finalists=K), --finalists): the search's best candidates,
the algorithm's answer and the seed compete on common seeds before the final re-evaluation."""

import json

import numpy as np
import pytest

from skilldsl.optimize import Interrupted, RunError, optimize
from skilldsl.optimize.checkpoint import CHECKPOINT, CheckpointError, load
from skilldsl.optimize.harness import choose, derive_seed
from skilldsl.tasks.base import Evaluation
from skilldsl.tasks.quadratic import NoisyQuadratic

KW = dict(budget=300, popsize=10, avg=3, seed=5, workers=1)


def _records(out, phase):
    return [r for r in map(json.loads, (out / "evaluations.jsonl").read_text().splitlines()) if r["phase"] == phase]


class FallsPastTwelve(NoisyQuadratic):
    """The quadratic with its optimum at 20, but a run "falls" whenever p0 > 12: the search climbs
    into the falling region (a fall costs nothing here), so only a candidate on the safe side or
    the seed can be kept."""

    def evaluate(self, values, seed):
        ev = super().evaluate(values, seed)
        return Evaluation(ev.fitness, {**ev.info, "fell": bool(values["p0"] > 12.0)})


def test_the_chosen_finalist_is_the_answer_and_is_re_evaluated_on_the_final_seeds(tmp_path):
    t = NoisyQuadratic()
    res = optimize(t, t.space(), out=tmp_path / "r", finalists=3, **KW)
    s = res.summary
    sel = s["selection"]
    assert len(sel) == 5                                   # the answer, 3 candidates, the seed
    assert sel[0]["label"] == "distribution mean" and sel[-1]["label"] == "the seed" and sel[-1]["seed"]
    assert sum(r["chosen"] for r in sel) == 1
    chosen = next(r for r in sel if r["chosen"])
    assert chosen["mean"] == max(r["mean"] for r in sel)   # nothing falls: the best mean wins
    assert s["answer"] == chosen["label"]
    # every finalist ran on the same selection seeds, key (6, run)
    select = _records(tmp_path / "r", "select")
    assert len(select) == 5 * 10
    want = [derive_seed(5, 6, i) for i in range(10)]
    assert all([r["seed"] for r in select[k * 10:(k + 1) * 10]] == want for k in range(5))
    # the answer is the chosen finalist's values, and the final re-evaluation ran exactly those
    final = _records(tmp_path / "r", "final")
    assert all(r["params"] == res.params for r in final) and len(final) == 10
    assert [r["seed"] for r in final] == [derive_seed(5, 2, i) for i in range(10)]
    assert "generation" in chosen["label"] or chosen["label"] == "distribution mean"
    # the search itself is the same as without finalists
    plain = optimize(t, t.space(), **KW)
    assert [r["best"] for r in plain.curve] == [r["best"] for r in res.curve]
    assert "selection" not in plain.summary
    assert json.loads((tmp_path / "r" / CHECKPOINT).read_text())["config"]["finalists"] == 3


def test_falling_finalists_lose_to_one_that_stands(tmp_path):
    t = FallsPastTwelve()
    plain = optimize(t, t.space(), **KW)
    assert plain.summary["final"]["falls"] == 10           # the algorithm's answer falls every time
    assert plain.summary["verdict"].startswith("NOT A RESULT")
    res = optimize(t, t.space(), finalists=3, **KW)
    s = res.summary
    assert all(not r["ok"] for r in s["selection"] if not r["seed"] and r["falls"] > 1)
    assert res.params["p0"] <= 12.0 and s["final"]["falls"] == 0
    assert s["verdict"].startswith(("ok", "NO BETTER"))


def test_when_the_seed_wins_the_answer_is_the_seed_and_the_run_says_so():
    class OnlyTheSeedStands(NoisyQuadratic):
        def evaluate(self, values, seed):
            ev = super().evaluate(values, seed)
            return Evaluation(ev.fitness, {"fell": any(abs(v) > 1e-9 for v in values.values())})
    t = OnlyTheSeedStands()
    res = optimize(t, t.space(), finalists=2, **KW)
    s = res.summary
    assert s["answer"] == "the seed" and res.params == t.space().mapping(t.space().defaults)
    assert s["better_than_seed"] is False
    assert s["verdict"].startswith("NO BETTER THAN THE SEED") and "selection" in s["verdict"]


def test_choose_prefers_standing_then_fewest_falls_then_the_mean():
    row = lambda mean, falls, ok: {"mean": mean, "falls": falls, "runs": 10, "ok": ok}  # noqa: E731
    assert choose([row(5, 5, False), row(3, 1, True), row(4, 0, True)]) == 2
    assert choose([row(5, 5, False), row(9, 4, False), row(1, 3, False)]) == 2
    assert choose([row(2, 0, True), row(2, 0, True)]) == 0                 # a tie keeps the first
    assert choose([row(float("nan"), 0, True), row(-1, 0, True)]) == 1


def test_ctrl_c_in_the_selection_then_resume_equals_uninterrupted(tmp_path):
    ref = optimize(NoisyQuadratic(), NoisyQuadratic().space(), finalists=3, **KW)
    task = NoisyQuadratic(interrupt_at=10 + 300 + 10 + 4)            # the 2nd finalist's 4th run
    with pytest.raises(Interrupted):
        optimize(task, task.space(), out=tmp_path / "r", finalists=3, **KW)
    ck = json.loads((tmp_path / "r" / CHECKPOINT).read_text())
    assert ck["phase"] == "select" and len(ck["selection"]) == 1 and len(ck["partial"]["select"]) == 3
    res = optimize(task, task.space(), out=tmp_path / "r", resume=True, finalists=3, **KW)
    assert task.calls == 10 + 300 + 5 * 10 + 10 + 1        # nothing evaluated twice
    assert res.params == ref.params and res.summary["final"] == ref.summary["final"]
    assert res.summary["selection"] == ref.summary["selection"]
    assert len(_records(tmp_path / "r", "select")) == 50


def test_resume_with_other_finalists_is_refused_and_old_runs_still_resume(tmp_path):
    t = NoisyQuadratic()
    optimize(t, t.space(), out=tmp_path / "r", finalists=2, **KW)
    with pytest.raises(RunError, match="different finalists"):
        optimize(t, t.space(), out=tmp_path / "r", resume=True, **KW)
    optimize(t, t.space(), out=tmp_path / "p", **KW)
    assert "finalists" not in json.loads((tmp_path / "p" / CHECKPOINT).read_text())["config"]
    again = optimize(t, t.space(), out=tmp_path / "p", resume=True, **KW)     # a run without finalists
    assert "selection" not in again.summary


def test_finalists_must_be_a_whole_number():
    t = NoisyQuadratic()
    for bad in (-1, 1.5, True):
        with pytest.raises(RunError, match="finalists"):
            optimize(t, t.space(), finalists=bad, **KW)


@pytest.mark.parametrize("edit, where", [
    (lambda ck: ck["selection_pool"][0]["values"].update(p0="__import__('os')"), "selection_pool[0]"),
    (lambda ck: ck["selection_pool"][1]["values"].update(p9=1.0), "selection_pool[1]"),
    (lambda ck: ck["selection"][0].update(ok="yes"), "selection[0]"),
    (lambda ck: ck.update(chosen=99), "chosen"),
    (lambda ck: ck.pop("selection_pool"), "without a selection_pool"),
])
def test_a_tampered_selection_is_refused_by_name(tmp_path, edit, where):
    t = NoisyQuadratic()
    optimize(t, t.space(), out=tmp_path / "r", finalists=2, **KW)
    path = tmp_path / "r" / CHECKPOINT
    ck = json.loads(path.read_text())
    edit(ck)
    path.write_text(json.dumps(ck))
    with pytest.raises(CheckpointError, match=where.replace("[", r"\[").replace("]", r"\]")):
        load(path)
    with pytest.raises(RunError, match="nothing was changed"):
        optimize(t, t.space(), out=tmp_path / "r", resume=True, finalists=2, **KW)


def test_finalists_are_the_best_candidates_of_the_whole_search(tmp_path):
    t = NoisyQuadratic()
    res = optimize(t, t.space(), out=tmp_path / "r", finalists=4, **KW)
    told = json.loads((tmp_path / "r" / CHECKPOINT).read_text())["told"]
    ranked = sorted(((f, g, c) for g, fs in enumerate(told) for c, f in enumerate(fs)), key=lambda r: (-r[0], r[1], r[2]))
    want = [f"generation {g + 1}, candidate {c + 1} (search mean {f:.4g})" for f, g, c in ranked[:4]]
    labels = [r["label"] for r in res.summary["selection"]]
    assert labels == ["distribution mean", *want, "the seed"]
    assert len({g for _, g, _ in ranked[:4]}) >= 1


def test_the_cli_constants_are_the_harness_ones():
    from skilldsl.commands import optimize as cli
    from skilldsl.optimize import harness
    assert cli.REEVAL_RUNS == harness.REEVAL_RUNS and cli.EVAL_TIMEOUT == harness.EVAL_TIMEOUT


def _sel(mean_offsets, ok=True, base=None):
    """Selection rows on 40 common runs: row i's run r scores base[r] + offset_i + its own noise."""
    rng = np.random.default_rng(3)
    base = rng.normal(0.0, 10.0, 40) if base is None else base
    rows = []
    for off, noise in mean_offsets:
        f = base + off + rng.normal(0.0, noise, 40)
        rows.append({"mean": float(f.mean()), "falls": 0, "runs": 40, "ok": ok, "run_fitness": [float(x) for x in f]})
    return rows


def test_a_finalist_margin_keeps_the_answer_unless_a_finalist_is_better_by_that_many_standard_errors():
    from skilldsl.optimize.harness import paired_difference
    sel = _sel([(0.0, 0.5), (0.3, 4.0), (5.0, 0.5)])       # the answer; a noisy nudge; a clear gain
    d1, d2 = paired_difference(sel[1], sel[0]), paired_difference(sel[2], sel[0])
    assert d2["mean"] > 3 * d2["stderr"] and d1["runs"] == 40
    assert choose(sel) == 2 and choose(sel, margin=2.0) == 2
    close = _sel([(0.0, 0.5), (0.8, 4.0)])                 # better in the mean, within its noise
    d = paired_difference(close[1], close[0])
    assert close[1]["mean"] > close[0]["mean"] and 0 < d["mean"] < 2 * d["stderr"]
    assert choose(close) == 1 and choose(close, margin=2.0) == 0
    assert choose(close, margin=d["mean"] / d["stderr"] / 2) == 1   # a small enough margin lets it in
    # an answer that falls too often is not protected by the margin; one that falls does not pass it
    falls = _sel([(0.0, 0.5), (0.8, 4.0)])
    falls[0]["ok"] = False
    assert choose(falls, margin=2.0) == 1
    sel[2]["ok"] = False
    assert choose(sel, margin=2.0) == 0
    # without per-run fitnesses (a selection of an older run) nothing can pass the margin
    assert choose([{k: v for k, v in r.items() if k != "run_fitness"} for r in _sel([(0, 1), (9, 1)])], 2.0) == 0


def test_optimize_with_a_finalist_margin_records_it_and_reports_each_finalist_against_the_answer(tmp_path):
    t = NoisyQuadratic()
    res = optimize(t, t.space(), out=tmp_path / "r", finalists=3, finalist_margin=1e6, **KW)
    s = res.summary
    assert s["finalist_margin"] == 1e6 and s["answer"] == "distribution mean"
    assert s["selection"][0]["chosen"] and "minus_answer" not in s["selection"][0]
    for r in s["selection"][1:]:
        d = r["minus_answer"]
        assert d["runs"] == 10 and d["stderr"] >= 0
        assert d["mean"] == pytest.approx(r["mean"] - s["selection"][0]["mean"])
    assert json.loads((tmp_path / "r" / CHECKPOINT).read_text())["config"]["finalist_margin"] == 1e6
    with pytest.raises(RunError, match="different finalist_margin"):
        optimize(t, t.space(), out=tmp_path / "r", resume=True, finalists=3, **KW)
    # the search is the one without the margin, and a margin of 0 is the plain rule
    plain = optimize(t, t.space(), finalists=3, **KW)
    assert [r["best"] for r in plain.curve] == [r["best"] for r in res.curve]
    assert plain.summary["selection"][1:] and "finalist_margin" not in plain.summary


@pytest.mark.parametrize("bad, match", [(-1, ">= 0"), (float("nan"), ">= 0"), ("two", ">= 0")])
def test_a_finalist_margin_must_be_a_number_of_standard_errors(bad, match):
    t = NoisyQuadratic()
    with pytest.raises(RunError, match=match):
        optimize(t, t.space(), finalists=2, finalist_margin=bad, **KW)


def test_a_finalist_margin_needs_finalists():
    t = NoisyQuadratic()
    with pytest.raises(RunError, match="needs finalists"):
        optimize(t, t.space(), finalist_margin=2.0, **KW)
