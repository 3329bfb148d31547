"""The seed's and the answer's re-evaluations run on the same seeds (key (2, run)), so the answer
minus the seed is a paired difference with its own standard error (summary.json's
`answer_minus_seed`); a run checkpointed before that change still reports an unpaired one."""

import json

import numpy as np
import pytest

from skilldsl.optimize import optimize
from skilldsl.optimize.checkpoint import CHECKPOINT, CheckpointError, load
from skilldsl.optimize.harness import answer_minus_seed, derive_seed
from skilldsl.tasks.quadratic import NoisyQuadratic

KW = dict(budget=120, popsize=6, avg=2, seed=11, workers=1, reeval_runs=8)


def _records(out, phase):
    return [r for r in map(json.loads, (out / "evaluations.jsonl").read_text().splitlines()) if r["phase"] == phase]


def test_seed_and_answer_see_the_same_noise_and_their_difference_is_paired(tmp_path):
    t = NoisyQuadratic(n=3)
    res = optimize(t, t.space(), out=tmp_path / "r", **KW)
    seed, final = _records(tmp_path / "r", "seed"), _records(tmp_path / "r", "final")
    want = [derive_seed(11, 2, i) for i in range(8)]
    assert [r["seed"] for r in seed] == want == [r["seed"] for r in final]
    d = res.summary["answer_minus_seed"]
    diff = np.array([f["fitness"] - s["fitness"] for f, s in zip(final, seed)])
    assert d["paired"] is True and d["runs"] == 8
    assert d["mean"] == pytest.approx(diff.mean())
    assert d["stderr"] == pytest.approx(diff.std(ddof=1) / np.sqrt(8))
    # the paired standard error is not the two errors combined (the shared noise cancels)
    s = res.summary
    unpaired = np.hypot(s["final"]["stderr"], s["seed_fitness"]["stderr"])
    assert d["stderr"] != pytest.approx(unpaired)
    # summary.json shows the figures, not the per-run list the checkpoint keeps for the pairing
    assert "run_fitness" not in s["final"] and "run_fitness" not in s["seed_fitness"]
    state = json.loads((tmp_path / "r" / CHECKPOINT).read_text())
    assert len(state["seed_eval"]["run_fitness"]) == 8 and state["seed_eval"]["key"] == 2


def test_a_resumed_run_from_before_the_pairing_reports_an_unpaired_difference(tmp_path):
    t = NoisyQuadratic(n=3)
    out = tmp_path / "r"
    optimize(t, t.space(), out=out, **KW)
    # as a checkpoint written before: the seed's figures without their key or per-run list
    state = json.loads((out / CHECKPOINT).read_text())
    for k in ("key", "run_fitness"):
        state["seed_eval"].pop(k)
    (out / CHECKPOINT).write_text(json.dumps(state))
    res = optimize(t, t.space(), out=out, resume=True, **KW)
    d = res.summary["answer_minus_seed"]
    s = res.summary
    assert d["paired"] is False
    assert d["mean"] == pytest.approx(s["final"]["mean"] - s["seed_fitness"]["mean"])
    assert d["stderr"] == pytest.approx(np.hypot(s["final"]["stderr"], s["seed_fitness"]["stderr"]))


def test_a_missing_run_is_left_out_of_the_pairing():
    a = {"mean": 2.0, "stderr": 0.1, "runs": 3, "key": 2, "run_fitness": [1.0, None, 3.0]}
    b = {"mean": 1.0, "stderr": 0.1, "runs": 3, "key": 2, "run_fitness": [0.0, 5.0, 1.5]}
    d = answer_minus_seed(a, b)
    assert d == {"mean": pytest.approx(1.25), "stderr": pytest.approx(0.25), "runs": 2, "paired": True}
    # different noise: never paired, whatever the lists hold
    assert answer_minus_seed(a, {**b, "key": 1})["paired"] is False


@pytest.mark.parametrize("bad", [["x"] * 8, [1.0] * 7, "1,2", [float("inf")] * 8])
def test_a_checkpoint_with_a_broken_per_run_list_is_refused(tmp_path, bad):
    t = NoisyQuadratic(n=3)
    out = tmp_path / "r"
    optimize(t, t.space(), out=out, **KW)
    state = json.loads((out / CHECKPOINT).read_text())
    state["final"]["run_fitness"] = bad
    (out / CHECKPOINT).write_text(json.dumps(state))
    with pytest.raises(CheckpointError, match="final"):
        load(out / CHECKPOINT)
