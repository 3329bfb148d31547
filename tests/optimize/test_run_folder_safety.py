"""Issue 12, severe 1 and 8, and severe 4's harness part: a run folder cannot run code, a run never
deletes or overwrites what it did not write, a resume refuses a log that is not the run's own,
and one evaluation cannot stall a run."""

import hashlib
import json
import os
import pickle
import time
from pathlib import Path

import pytest

from skilldsl.optimize import RunError, optimize
from skilldsl.optimize.compare import compare_algorithms
from skilldsl.optimize.harness import CHECKPOINT, LEGACY_CHECKPOINT
from skilldsl.tasks.quadratic import NoisyQuadratic

KW = dict(budget=60, popsize=4, avg=3, seed=3, workers=1, reeval_runs=3)


class _Evil:
    """Unpickling this runs code: it creates the marker file."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _evil_pickle(path: Path, marker: Path):
    path.write_bytes(pickle.dumps({"config": _Evil(marker), "state": _Evil(marker)}))


def test_a_pickle_checkpoint_is_never_unpickled(tmp_path):
    out, marker = tmp_path / "evil", tmp_path / "pwned"
    out.mkdir()
    _evil_pickle(out / LEGACY_CHECKPOINT, marker)
    t = NoisyQuadratic()
    with pytest.raises(RunError, match="pickle") as ei:
        optimize(t, t.space(), out=out, resume=True, **KW)
    assert "no longer reads it" in str(ei.value)
    with pytest.raises(RunError, match="older skilldsl"):
        optimize(t, t.space(), out=out, **KW)                 # nor is it run over
    assert not marker.exists()
    assert sorted(p.name for p in out.iterdir()) == [LEGACY_CHECKPOINT]


def test_compare_algorithms_never_unpickles_what_it_finds(tmp_path):
    out, marker = tmp_path / "cmp", tmp_path / "pwned"
    rep = out / "cma" / "rep0"
    rep.mkdir(parents=True)
    _evil_pickle(rep / LEGACY_CHECKPOINT, marker)
    t = NoisyQuadratic()
    with pytest.raises(RunError, match="pickle"):
        compare_algorithms(t, t.space(), algos=("cma",), budget=40, reps=1, out=out, popsize=4, avg=2, quiet=True)
    assert not marker.exists()


def test_the_checkpoint_is_plain_json_and_a_pickle_in_its_place_is_refused(tmp_path):
    t = NoisyQuadratic()
    optimize(t, t.space(), out=tmp_path / "r", **KW)
    ck = tmp_path / "r" / CHECKPOINT
    assert ck.name == "checkpoint.json"
    state = json.loads(ck.read_text())
    assert state["format"] == 2 and len(state["told"]) == state["gen"] == 5
    marker = tmp_path / "pwned"
    _evil_pickle(ck, marker)
    with pytest.raises(RunError, match="not valid JSON"):
        optimize(t, t.space(), out=tmp_path / "r", resume=True, **KW)
    assert not marker.exists()


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.update(gen="3"), "field 'gen' has the wrong type"),
    (lambda s: s.pop("told"), "field 'told' is missing"),
    (lambda s: s["told"].__setitem__(0, ["x"] * 4), r"told\[0\] must be 4 finite numbers"),
    (lambda s: s.update(phase="__import__('os')"), "phase"),
    (lambda s: s["partial"].update(search={"a": 1}), "partial.search"),
    (lambda s: s.update(format=1), "format 1"),
    (lambda s: s.update(gen=99), "gen, evals"),
    (lambda s: s["final"].update(stderr="{__import__('os')}"), "'final' must be"),
    (lambda s: s.update(timed_out=-1), "timed_out"),
    (lambda s: s["curve"][0].update(mean="x"), r"curve\[0\]"),
])
def test_a_crafted_checkpoint_is_refused_with_the_field_named(tmp_path, edit, message):
    t = NoisyQuadratic()
    optimize(t, t.space(), out=tmp_path / "r", **KW)
    ck = tmp_path / "r" / CHECKPOINT
    state = json.loads(ck.read_text())
    edit(state)
    ck.write_text(json.dumps(state))
    with pytest.raises(RunError, match=message):
        optimize(t, t.space(), out=tmp_path / "r", resume=True, **KW)


def test_a_replay_that_gives_other_candidates_is_refused_unless_the_log_vouches_for_them(tmp_path):
    t = NoisyQuadratic()
    optimize(t, t.space(), out=tmp_path / "r", **KW)
    ck = tmp_path / "r" / CHECKPOINT
    state = json.loads(ck.read_text())
    state["told"][1] = state["told"][1][::-1]   # generation 2 told another ranking: generation 3 differs
    ck.write_text(json.dumps(state))
    with pytest.raises(RunError, match="generation 2, candidate 1 was told .* average"):
        optimize(t, t.space(), out=tmp_path / "r", resume=True, **KW)     # its log says otherwise
    (tmp_path / "r" / "evaluations.jsonl").write_bytes(b"")
    state["log_bytes"], state["log_sha256"] = 0, hashlib.sha256().hexdigest()
    ck.write_text(json.dumps(state))
    with pytest.raises(RunError, match="replaying generation 3 .* does not hold"):
        optimize(t, t.space(), out=tmp_path / "r", resume=True, **KW)     # no log to replay from


def test_a_fresh_run_never_writes_into_a_folder_of_someone_elses_files(tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    (out / "evaluations.jsonl").write_text("my own log\n")
    t = NoisyQuadratic()
    with pytest.raises(RunError, match="not empty and holds no skilldsl run .*notes.txt"):
        optimize(t, t.space(), out=out, **KW)
    assert (out / "notes.txt").read_text() == "mine\n"
    assert (out / "evaluations.jsonl").read_text() == "my own log\n"
    assert sorted(p.name for p in out.iterdir()) == ["evaluations.jsonl", "notes.txt"]
    optimize(t, t.space(), out=tmp_path / "empty-is-fine", **KW)


def test_compare_algorithms_keeps_a_users_files_in_a_rep_folder(tmp_path):
    out = tmp_path / "cmp"
    rep = out / "cma" / "rep0"
    rep.mkdir(parents=True)
    (rep / "notes.txt").write_text("mine\n")
    t = NoisyQuadratic()
    with pytest.raises(RunError, match="notes.txt"):
        compare_algorithms(t, t.space(), algos=("cma",), budget=40, reps=1, out=out, popsize=4, avg=2, quiet=True)
    assert (rep / "notes.txt").read_text() == "mine\n"


def test_a_run_killed_before_its_first_generation_resumes(tmp_path):
    """The checkpoint is the first file a run writes, so a folder the tool made always has one."""
    class Stop(NoisyQuadratic):
        def evaluate(self, values, seed):
            raise KeyboardInterrupt
    t = Stop()
    with pytest.raises(Exception):
        optimize(t, t.space(), out=tmp_path / "r", **KW)
    assert (tmp_path / "r" / CHECKPOINT).exists()
    res = optimize(NoisyQuadratic(), NoisyQuadratic().space(), out=tmp_path / "r", resume=True, **KW)
    assert res.summary["evaluations"] == 60


def _finished_then_interrupted(tmp_path):
    """A run folder interrupted in generation 3, with its evaluations.jsonl."""
    class StopAt(NoisyQuadratic):
        calls = 0

        def evaluate(self, values, seed):
            StopAt.calls += 1
            if StopAt.calls == 3 + 2 * 12 + 5:
                raise KeyboardInterrupt
            return super().evaluate(values, seed)
    t = StopAt()
    with pytest.raises(Exception):
        optimize(t, t.space(), out=tmp_path / "r", **KW)
    return tmp_path / "r"


def test_resume_refuses_a_shortened_log_and_leaves_it_as_it_is(tmp_path):
    out = _finished_then_interrupted(tmp_path)
    log = out / "evaluations.jsonl"
    short = b"".join(log.read_bytes().splitlines(keepends=True)[:4])
    log.write_bytes(short)
    t = NoisyQuadratic()
    with pytest.raises(RunError, match="shorter than the [0-9]+ the checkpoint records"):
        optimize(t, t.space(), out=out, resume=True, **KW)
    assert log.read_bytes() == short and b"\0" not in log.read_bytes()


def test_resume_refuses_an_edited_log(tmp_path):
    out = _finished_then_interrupted(tmp_path)
    log = out / "evaluations.jsonl"
    text = log.read_text()
    log.write_text(text.replace('"phase": "seed"', '"phase": "SEED"', 1))
    t = NoisyQuadratic()
    with pytest.raises(RunError, match="differ from what the run wrote"):
        optimize(t, t.space(), out=out, resume=True, **KW)
    res = None
    log.write_text(text)
    res = optimize(t, t.space(), out=out, resume=True, **KW)
    assert res.summary["evaluations"] == 60


class Hangs(NoisyQuadratic):
    """Every 4th seed never finishes (a skill that waits for ever, say)."""

    def evaluate(self, values, seed):
        if seed % 4 == 0:
            while True:
                time.sleep(0.01)
        return super().evaluate(values, seed)


def test_an_evaluation_past_the_wall_time_limit_is_a_penalty_and_the_run_goes_on(tmp_path):
    t = Hangs()
    t0 = time.perf_counter()
    res = optimize(t, t.space(), out=tmp_path / "r", eval_timeout=0.5, **KW)   # 0.2 s was passed by plain evaluations on a loaded machine
    assert time.perf_counter() - t0 < 60
    recs = [json.loads(line) for line in (tmp_path / "r" / "evaluations.jsonl").read_text().splitlines()]
    slow = [r for r in recs if r.get("timeout")]
    assert slow and all(r["seed"] % 4 == 0 for r in slow)
    assert all(r["fitness"] == t.penalty and "wall-time limit" in r["error"] for r in slow)
    assert res.summary["timed_out_evaluations"] == len(slow)
    assert res.summary["evaluations"] == 60


_STOPPED_CHILD = """
import json, sys, time
from skilldsl.optimize.harness import run_jobs
from skilldsl.tasks.quadratic import NoisyQuadratic

class Busy(NoisyQuadratic):
    def evaluate(self, values, seed):
        print("started", flush=True)
        t = time.perf_counter()
        while time.perf_counter() - t < float(sys.argv[1]):   # wall time, stops included
            time.sleep(0.01)
        return super().evaluate(values, seed)

t = Busy()
print(json.dumps(run_jobs(t, [({f"p{i}": 0.0 for i in range(t.n)}, 1)], time_limit=1.0)), flush=True)
"""


def _run_stopped(tmp_path, wall_s: float, stop_s: float) -> dict:
    """Run one evaluation of `wall_s` seconds of wall time in a child process whose limit is
    1 s, stopped with SIGSTOP for `stop_s` seconds in the middle (as Ctrl-Z does)."""
    import signal
    import subprocess
    import sys
    script = tmp_path / "child.py"
    script.write_text(_STOPPED_CHILD)
    child = subprocess.Popen([sys.executable, str(script), str(wall_s)], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "started"
        time.sleep(0.2)
        child.send_signal(signal.SIGSTOP)
        time.sleep(stop_s)
        child.send_signal(signal.SIGCONT)
        out, _ = child.communicate(timeout=60)
    finally:
        child.kill()
    return json.loads(out)[0]


def test_time_the_process_spent_stopped_does_not_count_against_the_limit(tmp_path):
    """Ctrl-Z for longer than the limit, then fg: the evaluation in flight is not a penalty."""
    r = _run_stopped(tmp_path, wall_s=2.5, stop_s=2.0)   # 0.5 s running, 2 s stopped
    assert r["error"] is None and not r.get("timeout")
    assert r["fitness"] != NoisyQuadratic.penalty


def test_an_evaluation_that_runs_past_the_limit_around_a_stop_is_still_stopped(tmp_path):
    r = _run_stopped(tmp_path, wall_s=60.0, stop_s=2.0)   # would run for a minute
    assert r.get("timeout") and "wall-time limit" in r["error"]
    assert r["wall"] < 10


class Slow(NoisyQuadratic):
    def evaluate(self, values, seed):
        if seed % 4 == 0:
            time.sleep(0.4)
        return super().evaluate(values, seed)


def test_the_limit_holds_on_executors_that_cannot_be_interrupted(tmp_path):
    """On a thread (a Dask worker thread, say) the evaluation cannot be stopped, but an answer
    that came past the limit is still scored the penalty."""
    from concurrent.futures import ThreadPoolExecutor
    t = Slow()
    kw = {k: v for k, v in KW.items() if k != "workers"}
    with ThreadPoolExecutor(2) as ex:
        res = optimize(t, t.space(), executor=ex, eval_timeout=0.2, **{**kw, "budget": 12})
    assert res.summary["timed_out_evaluations"] >= 1


@pytest.mark.parametrize("kw, message", [
    ({"seed": -1}, "seed must be a whole number >= 0"),
    ({"popsize": 1, "algo": "cma"}, "CMA-ES needs a population of at least 2"),
    ({"sigma0": 0.0}, "sigma0 must be a positive finite number"),
    ({"sigma0": float("nan")}, "sigma0"),
    ({"sigma0": float("inf")}, "sigma0"),
    ({"sigma0": -1.0}, "sigma0"),
    ({"eval_timeout": -1.0}, "time limit"),
    ({"reeval_runs": 0}, "re-evaluation runs"),
])
def test_bad_options_are_refused_before_anything_runs(tmp_path, kw, message):
    t = NoisyQuadratic()
    with pytest.raises(RunError, match=message):
        optimize(t, t.space(), out=tmp_path / "r", **{**KW, **kw})
    assert not (tmp_path / "r").exists()
