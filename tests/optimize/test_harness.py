"""The harness: outputs, seeds, resume, executors, failures, Ctrl-C."""

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from skilldsl.optimize import Interrupted, RunError, make_executor, optimize
from skilldsl.optimize.harness import CHECKPOINT, derive_seed
from skilldsl.tasks.quadratic import NoisyQuadratic

KW = dict(budget=600, popsize=10, avg=3, seed=11)


def _search_records(out):
    return [json.loads(line) for line in (Path(out) / "evaluations.jsonl").read_text().splitlines()]


def _same(a, b):
    assert a.params == b.params
    assert a.summary["final"] == b.summary["final"]
    strip = lambda c: [{k: v for k, v in r.items() if k != "wall_seconds"} for r in c]  # noqa: E731
    assert strip(a.curve) == strip(b.curve)


@pytest.mark.parametrize("algo", ["cma", "ga"])
def test_run_folder_contents(tmp_path, algo):
    task = NoisyQuadratic()
    res = optimize(task, task.space(), algo=algo, workers=1, out=tmp_path / "r", command="skilldsl optimize x", **KW)
    out = tmp_path / "r"
    for f in ("best_params.toml", "best_params.txt", "evaluations.jsonl", "curve.csv", "curve.png",
              "summary.json", "command.txt", CHECKPOINT):
        assert (out / f).exists(), f
    s = json.loads((out / "summary.json").read_text())
    for k in ("task", "algo", "budget", "evaluations", "seed_fitness", "final", "wall_seconds"):
        assert k in s
    assert set(s["final"]) >= {"mean", "stderr", "runs"}
    recs = _search_records(out)
    search = [r for r in recs if r["phase"] == "search"]
    assert len(search) == s["evaluations"] == 600
    # every evaluation its own seed, except that the seed's and the answer's re-evaluations share
    # theirs (a paired comparison)
    own = [r for r in recs if r["phase"] != "seed"]
    assert len({r["seed"] for r in own}) == len(own)
    assert ({r["run"]: r["seed"] for r in recs if r["phase"] == "seed"}
            == {r["run"]: r["seed"] for r in recs if r["phase"] == "final"})
    assert all({"params", "seed", "fitness", "wall"} <= set(r) for r in recs)
    assert (out / "curve.csv").read_text().count("\n") == s["generations"] + 1
    assert "p0\t" in (out / "best_params.txt").read_text()
    assert (out / "command.txt").read_text().strip() == "skilldsl optimize x"
    assert res.summary["final"]["mean"] > res.summary["seed_fitness"]["mean"]
    # a second run into the same folder is refused rather than overwriting it
    with pytest.raises(RunError, match="already holds a run"):
        optimize(task, task.space(), algo=algo, workers=1, out=out, **KW)


def test_seeds_come_from_the_master_seed():
    assert derive_seed(1, 0, 2, 3, 4) == derive_seed(1, 0, 2, 3, 4)
    assert len({derive_seed(1, 0, 0, c, r) for c in range(10) for r in range(10)}) == 100
    assert derive_seed(1, 0, 0, 0, 0) != derive_seed(2, 0, 0, 0, 0)


def test_budget_smaller_than_a_generation_is_refused():
    task = NoisyQuadratic()
    with pytest.raises(RunError, match="smaller than one generation"):
        optimize(task, task.space(), budget=20, popsize=10, avg=3, workers=1)


@pytest.mark.parametrize("algo", ["cma", "hc", "cem", "ga", "rwg"])
def test_ctrl_c_then_resume_equals_uninterrupted(tmp_path, algo):
    ref = optimize(NoisyQuadratic(), NoisyQuadratic().space(), algo=algo, workers=1, **KW)
    task = NoisyQuadratic(interrupt_at=10 + 3 * 30 + 17)        # in the middle of generation 4
    with pytest.raises(Interrupted) as ei:
        optimize(task, task.space(), algo=algo, workers=1, out=tmp_path / "r", **KW)
    part = ei.value.result
    assert part.interrupted and part.summary["generations"] == 3
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["interrupted"] is True
    ck = json.loads((tmp_path / "r" / CHECKPOINT).read_text())
    assert len(ck["partial"]["search"]) == 16                  # finished evaluations are kept
    resumed = optimize(task, task.space(), algo=algo, workers=1, out=tmp_path / "r", resume=True, **KW)
    assert task.calls == 10 + 600 + 10 + 1                     # nothing evaluated twice
    _same(ref, resumed)
    assert len([r for r in _search_records(tmp_path / "r") if r["phase"] == "search"]) == 600


def _ctrl_c_in_a_finaliser():
    """Ctrl-C arriving while Python runs a weakref callback (matplotlib frees its transforms so
    while the curve is drawn): the handler's KeyboardInterrupt is printed as "Exception ignored"
    and dropped; only skilldsl.interrupts' flag is left."""
    import weakref

    from skilldsl.cli import _stop

    class Obj:
        pass
    o = Obj()
    ref = weakref.ref(o, lambda _: _stop(signal.SIGINT, None))
    del o                                               # runs the callback; its exception is lost
    assert ref() is None


class DroppedCtrlC(NoisyQuadratic):
    def __init__(self, drop_at: int):
        super().__init__()
        self.drop_at = drop_at

    def evaluate(self, values, seed):
        if self.calls + 1 == self.drop_at:
            _ctrl_c_in_a_finaliser()
        return super().evaluate(values, seed)


@pytest.fixture
def no_stop_requested():
    from skilldsl import interrupts
    interrupts.clear()
    yield
    interrupts.clear()


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")   # the dropped one
def test_a_ctrl_c_that_python_dropped_still_stops_the_run(tmp_path, no_stop_requested):
    """The stop is remembered: the dispatch sees it after the evaluation, and the run ends as an
    interrupted one (checkpoint kept), which resumes to the uninterrupted answer."""
    from skilldsl import interrupts
    ref = optimize(NoisyQuadratic(), NoisyQuadratic().space(), algo="cma", workers=1, **KW)
    task = DroppedCtrlC(drop_at=10 + 3 * 30 + 17)
    with pytest.raises(Interrupted) as ei:
        optimize(task, task.space(), algo="cma", workers=1, out=tmp_path / "r", **KW)
    assert interrupts.requested() and ei.value.result.interrupted
    assert ei.value.result.summary["generations"] == 3
    interrupts.clear()
    resumed = optimize(task, task.space(), algo="cma", workers=1, out=tmp_path / "r", resume=True, **KW)
    _same(ref, resumed)


KILL_SCRIPT = textwrap.dedent("""
    import os, signal, sys
    from skilldsl.optimize import optimize
    from skilldsl.tasks.quadratic import NoisyQuadratic

    class Killer(NoisyQuadratic):
        n = 0
        def evaluate(self, values, seed):
            Killer.n += 1
            if Killer.n == int(sys.argv[2]):
                os.kill(os.getpid(), signal.SIGKILL)
            return super().evaluate(values, seed)

    t = Killer()
    optimize(t, t.space(), algo="cma", workers=1, out=sys.argv[1], budget=600, popsize=10, avg=3, seed=11)
""")


def test_killed_process_resumes_to_the_same_end(tmp_path):
    script = tmp_path / "kill.py"
    script.write_text(KILL_SCRIPT)
    out = tmp_path / "r"
    p = subprocess.run([sys.executable, str(script), str(out), str(10 + 5 * 30 + 4)], capture_output=True)
    assert p.returncode == -signal.SIGKILL
    assert (out / CHECKPOINT).exists()
    resumed = optimize(NoisyQuadratic(), NoisyQuadratic().space(), algo="cma", workers=1, out=out, resume=True, **KW)
    ref = optimize(NoisyQuadratic(), NoisyQuadratic().space(), algo="cma", workers=1, **KW)
    _same(ref, resumed)
    search = [r for r in _search_records(out) if r["phase"] == "search"]
    assert len(search) == 600                                 # the half-written generation was dropped
    assert [r["seed"] for r in search] == sorted({r["seed"] for r in search}, key=[r["seed"] for r in search].index)


@pytest.fixture
def other_lapack(monkeypatch):
    """Another machine's LAPACK: the same eigenvalues, eigenvectors of the other sign (which is
    all an eigenvector's sign is: arbitrary, and what differed between two of our machines)."""
    eigh = np.linalg.eigh

    def flipped(a, *args, **kw):
        w, v = eigh(a, *args, **kw)
        return w, -v
    monkeypatch.setattr(np.linalg, "eigh", flipped)


def _state_of(es):
    ps = getattr(es.adapt_sigma, "ps", np.zeros_like(es.mean))          # made by the first tell
    return np.concatenate([es.mean, [es.sigma], es.sm.C.ravel(), ps, es.pc])


def test_a_run_resumed_on_another_machine_goes_on_from_the_same_state(tmp_path, request):
    from skilldsl.optimize import checkpoint as ckpt
    from skilldsl.optimize.harness import RecordedCandidates, _rebuild, make_algorithm
    task = NoisyQuadratic(interrupt_at=10 + 3 * 30 + 17)        # in the middle of generation 4
    with pytest.raises(Interrupted):
        optimize(task, task.space(), algo="cma", workers=1, out=tmp_path / "r", **KW)
    state = ckpt.load(tmp_path / "r" / CHECKPOINT)
    space = task.space()
    here, _ = _rebuild("cma", space, 10, 11, 20, 1.0, state)                 # this machine: exact
    request.getfixturevalue("other_lapack")
    with pytest.raises(RunError, match="does not hold every finished generation"):
        _rebuild("cma", space, 10, 11, 20, 1.0, state)                     # no log to replay from
    rec = RecordedCandidates(tmp_path / "r" / "evaluations.jsonl", state["log_bytes"], space, 20, 3, task.penalty)
    there, note = _rebuild("cma", space, 10, 11, 20, 1.0, state, recorded=rec)
    assert note["from_generation"] == 2 and note["max_unit_diff"] > 1e-3  # really other candidates
    assert np.allclose(_state_of(there.es), _state_of(here.es), rtol=1e-9, atol=1e-12)
    fresh = make_algorithm("cma", space, 10, 0, 20)
    assert not np.allclose(_state_of(fresh.es), _state_of(here.es))      # the comparison can fail

    # through optimize(): the run finishes, says so, and nothing is evaluated twice but the
    # unfinished generation's 16 evaluations (candidates this machine will not ask)
    res = optimize(task, task.space(), algo="cma", workers=1, out=tmp_path / "r", resume=True, **KW)
    assert task.calls == 10 + 600 + 16 + 10 + 1
    assert res.summary["replays"] == [{"from_generation": 2, "max_unit_diff": note["max_unit_diff"],
                                       "resumed_at_generation": 3, "dropped_partial": 16}]
    search = [r for r in _search_records(tmp_path / "r") if r["phase"] == "search"]
    assert len(search) == 600 and res.summary["generations"] == 20
    assert ckpt.load(tmp_path / "r" / CHECKPOINT)["replays"] == res.summary["replays"]


@pytest.mark.parametrize("algo", ["hc", "cem", "ga", "rwg"])
def test_every_algorithm_replays_from_the_recorded_candidates(tmp_path, algo, monkeypatch):
    """Where no digest matches (as on another machine), each baseline rebuilt from the log's
    candidates goes on to the uninterrupted run's answer (the candidates are the same numbers,
    to rounding, so the search is)."""
    from skilldsl.optimize import harness
    ref = optimize(NoisyQuadratic(), NoisyQuadratic().space(), algo=algo, workers=1, **KW)
    task = NoisyQuadratic(interrupt_at=10 + 3 * 30 + 17)
    with pytest.raises(Interrupted):
        optimize(task, task.space(), algo=algo, workers=1, out=tmp_path / "r", **KW)
    real = harness.ckpt.digest
    monkeypatch.setattr(harness.ckpt, "digest", lambda xs: "0" * 32)          # nothing matches
    res = optimize(task, task.space(), algo=algo, workers=1, out=tmp_path / "r", resume=True, **KW)
    monkeypatch.setattr(harness.ckpt, "digest", real)
    assert res.summary["replays"][0]["from_generation"] == 1
    assert res.summary["replays"][0]["max_unit_diff"] < 1e-12
    assert res.summary["generations"] == 20
    for k, v in ref.params.items():
        assert res.params[k] == pytest.approx(v, rel=1e-9, abs=1e-9)


def test_resume_with_other_options_is_refused(tmp_path):
    t = NoisyQuadratic()
    optimize(t, t.space(), workers=1, out=tmp_path / "r", **KW)
    with pytest.raises(RunError, match="different"):
        optimize(t, t.space(), workers=1, out=tmp_path / "r", resume=True, **{**KW, "avg": 2})
    with pytest.raises(RunError, match="no checkpoint"):
        optimize(t, t.space(), workers=1, out=tmp_path / "empty", resume=True, **KW)


def test_nan_and_raising_fitness_are_survived(tmp_path, capsys):
    task = NoisyQuadratic(nan_every=7, raise_every=11)
    res = optimize(task, task.space(), algo="cma", workers=1, out=tmp_path / "r", **KW)
    s = res.summary
    assert s["evaluations"] == 600 and s["final"] is not None
    assert s["failed_evaluations"] > 30
    recs = _search_records(tmp_path / "r")
    bad = [r for r in recs if "error" in r]
    assert bad and all(r["fitness"] == task.penalty for r in bad)
    assert any("RuntimeError: injected failure" in r["error"] for r in bad)
    assert any("non-finite" in r["error"] for r in bad)
    assert all(np.isfinite(r["fitness"]) for r in recs)


class BlowsUp(NoisyQuadratic):
    def evaluate(self, values, seed):
        ev = super().evaluate(values, seed)
        if seed % 5 == 0:
            ev.fitness = 1e12
        return ev


def test_blown_up_simulation_is_a_penalty():
    task = BlowsUp()
    res = optimize(task, task.space(), workers=1, **KW)
    assert res.summary["failed_evaluations"] > 0
    assert res.summary["final"]["mean"] < 0


def test_serial_process_pool_and_dask_agree():
    task = NoisyQuadratic(n=3)
    kw = dict(budget=240, popsize=8, avg=3, seed=5, algo="cma")
    serial = optimize(task, task.space(), workers=1, **kw)
    with make_executor(2) as pool:
        pooled = optimize(task, task.space(), executor=pool, **kw)
    _same(serial, pooled)
    pytest.importorskip("distributed")
    with make_executor(dask_local=2) as dask:
        dasked = optimize(task, task.space(), executor=dask, **kw)
    _same(serial, dasked)
    assert "LocalCluster" in dasked.summary["executor"]


def test_any_concurrent_futures_executor_works():
    from concurrent.futures import ThreadPoolExecutor

    from skilldsl.optimize import ExecutorHandle
    task = NoisyQuadratic(n=3)
    kw = dict(budget=240, popsize=8, avg=3, seed=5, algo="ga")
    serial = optimize(task, task.space(), workers=1, **kw)
    with ExecutorHandle(ThreadPoolExecutor(3), 3, "threads") as h:
        threaded = optimize(task, task.space(), executor=h, **kw)
    _same(serial, threaded)


def test_a_plain_executor_can_be_passed_directly():
    from concurrent.futures import ThreadPoolExecutor
    task = NoisyQuadratic(n=3)
    kw = dict(budget=240, popsize=8, avg=3, seed=5, algo="cem")
    serial = optimize(task, task.space(), workers=1, **kw)
    with ThreadPoolExecutor(2) as ex:
        threaded = optimize(task, task.space(), executor=ex, **kw)
        assert ex.submit(int, 3).result() == 3          # not closed by the harness
    _same(serial, threaded)


class DiesOnce(NoisyQuadratic):
    """Kills its worker process the first time it sees seed-call number `at` (a marker file)."""

    def __init__(self, marker, **kw):
        super().__init__(**kw)
        self.marker = str(marker)

    def evaluate(self, values, seed):
        if seed % 17 == 0 and not os.path.exists(self.marker):
            open(self.marker, "w").close()
            os._exit(3)
        return super().evaluate(values, seed)


def test_a_dead_worker_stops_the_run_with_a_checkpoint_and_resume_finishes_it(tmp_path):
    task = DiesOnce(tmp_path / "died")
    with pytest.raises(RunError, match="worker process probably died"):
        optimize(task, task.space(), algo="cma", workers=2, out=tmp_path / "r", **KW)
    assert (tmp_path / "died").exists()
    resumed = optimize(task, task.space(), algo="cma", workers=2, out=tmp_path / "r", resume=True, **KW)
    _same(optimize(NoisyQuadratic(), NoisyQuadratic().space(), algo="cma", workers=1, **KW), resumed)
