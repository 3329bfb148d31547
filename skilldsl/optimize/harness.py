"""The optimisation harness: budget, averaging, seeds, executors, checkpoints, re-evaluation.

    result = optimize(task, space, algo="cma", budget=1500, popsize=10, avg=5, seed=0, out="runs/x")

- Budget = simulations in the search: generations x population x averaging runs. The number of
  generations is budget // (popsize * avg); no algorithm ever gets more (we drive pycma's
  generations ourselves, so its between-generation maxfevals check never matters).
  Re-evaluations (the seed before, the answer after: 10 runs each) are reported separately.
- One master seed. Every evaluation's seed is SeedSequence(master, spawn_key=key) with
  key (0, generation, candidate, run) in the search and (2, run) for both re-evaluations, the
  seed's before and the answer's after: the two see the same noise, so their difference is
  paired (summary.json's `answer_minus_seed`, mean and standard error). Runs before 2026-12-23
  evaluated the seed on key (1, run), fresh noise of its own. The algorithm's own generator uses
  key (3,). So a run gives the same numbers on any executor and any number of workers.
- `common_seeds=True` (common random numbers): the search's key is (5, generation, run), so
  every candidate of a generation runs the same `avg` trials, and the algorithm ranks them on the
  same noise; each generation draws new trials. Where most of a trial does not depend on the
  candidate (a skill the agent seldom plays), the difference between two candidates then comes
  only from the trials where they differ. Re-evaluations are unchanged.
  Where the trial decides much of a run, a generation's mean moves with its trials' draw;
  `seed_reference` (the default with common seeds) also runs the seed on the generation's trials
  (log phase "reference"; not told to the algorithm, not counted in the budget), and the curve
  gives the generation's mean and best minus the seed there, paired trial by trial
  (`mean_minus_seed`, `best_minus_seed`, each with its standard error): a learning curve the
  trials' draw does not move. A run checkpointed before it existed resumes without it. Each
  generation's `trial_share` says how much of a run the trial decides.
- A checkpoint after every generation, written atomically (temp file + os.replace). Ctrl-C
  writes one too, including the evaluations of the unfinished generation already done, so
  `resume=True` loses nothing and ends exactly where an uninterrupted run would. The checkpoint
  is data only (checkpoint.json; the algorithm is rebuilt by replaying its ask/tell history, see
  checkpoint.py): a run folder from elsewhere cannot run code.
- A fresh run goes only into a missing or empty folder; nothing the tool did not write is
  deleted or overwritten, and a resume refuses an evaluation log that is not what the run wrote.
- An evaluation that raises, returns NaN/inf or a blown-up value, or runs past the wall-time
  limit (`eval_timeout`, default 60 s), is logged with a warning and scored `task.penalty`; it
  never ends the run.
- The run's phases are objects (SeedPhase, SearchPhase, FinalPhase) over one shared _Run; its
  checkpoint is a CheckpointStore and its log an EvaluationLog.
- `finalists=K` (default 0: the algorithm's own answer, as the paper) adds a selection before
  the final re-evaluation: the algorithm's answer, the K best search candidates (by their
  averaged fitness) and the seed are each re-evaluated on the same `reeval_runs` seeds (key
  (6, run)); the best that falls (and veers) in at most 1 of 10 runs is the answer, and only then
  re-evaluated on the final seeds, so its reported figure is not the selection's lucky draw. If
  the seed wins, the answer is the seed and the run says so. `finalist_margin=Z` keeps the
  algorithm's answer unless another finalist beats it by more than Z standard errors of the
  paired difference (summary.json's selection gives each one's `minus_answer`, in fitness).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import signal
import sys
import threading
import time
import traceback
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import interrupts
from ..params import ParamSpace
from ..provenance import git_commit
from . import checkpoint as ckpt
from .algorithms import make_algorithm
from .checkpoint import CHECKPOINT, FORMAT, LEGACY_CHECKPOINT
from .executors import ExecutorHandle, make_executor

REEVAL_RUNS = 10
OPTIONAL_CONFIG = {"finalists": 0, "common_seeds": False, "finalist_margin": 0.0}   # settings a run's config holds only when not the default
EVAL_TIMEOUT = 60.0        # wall seconds one simulation may take (a walk takes about 0.25 s)


class RunError(Exception):
    """A problem with the run's set-up (bad budget, an existing run folder, a checkpoint that
    belongs to another configuration). The CLI prints it and exits 2."""


class Interrupted(Exception):
    """Ctrl-C during a run; the checkpoint is written and `result` holds what was done."""

    def __init__(self, result=None):
        super().__init__("interrupted")
        self.result = result


def as_handle(executor) -> ExecutorHandle:
    """An ExecutorHandle for any concurrent.futures.Executor (left open: its owner closes it)."""
    if isinstance(executor, ExecutorHandle):
        return executor
    n = getattr(executor, "_max_workers", None) or 2
    return ExecutorHandle(executor, int(n), type(executor).__name__)


def derive_seed(master: int, *key: int) -> int:
    ss = np.random.SeedSequence(int(master), spawn_key=tuple(int(k) for k in key))
    return int(ss.generate_state(1, np.uint32)[0])


def evaluation_seeds(seed: int, runs: int) -> list[int]:
    """The noise seeds of `evaluate(..., runs=runs, seed=seed)` (`skilldsl evaluate --seed`),
    seed keys (4, run): no search or re-evaluation of `optimize` uses them."""
    return [derive_seed(seed, 4, i) for i in range(runs)]


# ---------------------------------------------------------------------------------------------
# Evaluations (run in workers)

class EvaluationTimeout(BaseException):
    """Raised inside an evaluation that ran past its wall-time limit (a BaseException, so that a
    task's own `except Exception` cannot swallow it)."""


class _RunClock:
    """The wall time an evaluation has had to run: time.perf_counter, less the stretches in which
    its process was stopped (Ctrl-Z, SIGSTOP, a suspended batch job), so that a run paused for a
    while does not find every evaluation it was in the middle of past the limit.

    It advances in ticks (`advance()`, called by the SIGALRM timer every `tick` seconds and once
    when the evaluation returns). A tick that comes much later than asked for means the process
    was stopped, or its main thread sat in one long C call (a rollout): a stopped process used no
    CPU in the gap, a busy one as much as the gap, so the gap counts only up to the CPU time used
    in it (time.process_time: all threads), plus one tick. `tick=None`: plain wall time (where no
    timer can be set, there are no regular ticks to compare with)."""

    def __init__(self, limit: float | None, tick: float | None = None):
        self.limit, self.tick = limit, tick
        self.used = 0.0
        self.last = time.perf_counter()
        self.cpu = time.process_time()

    def advance(self) -> float:
        now, cpu = time.perf_counter(), time.process_time()
        gap = now - self.last
        if self.tick and gap > 2 * self.tick + 0.5:
            gap = min(gap, self.tick + max(0.0, cpu - self.cpu))
        self.used += gap
        self.last, self.cpu = now, cpu
        return self.used

    def over(self) -> bool:
        """Past the limit, counting up to now."""
        return bool(self.limit) and self.advance() > self.limit


@contextmanager
def _wall_limit(seconds):
    """Interrupt the body once it has run `seconds` of wall time (a _RunClock: time stopped does
    not count), where that is possible: on the main thread of a process (the serial executor,
    process-pool workers), by a SIGALRM timer ticking every few seconds. Elsewhere (threads, Dask
    worker threads) the limit is checked when the evaluation returns. Yields the clock."""
    usable = (seconds and hasattr(signal, "setitimer")
              and threading.current_thread() is threading.main_thread())
    if not usable:
        yield _RunClock(seconds)
        return
    tick = min(2.0, float(seconds) / 8)
    clock = _RunClock(float(seconds), tick)

    def on_tick(signum, frame):
        if clock.advance() >= clock.limit:
            signal.setitimer(signal.ITIMER_REAL, 0)
            raise EvaluationTimeout

    old = signal.signal(signal.SIGALRM, on_tick)
    signal.setitimer(signal.ITIMER_REAL, tick, tick)
    try:
        yield clock
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def run_jobs(task, jobs, time_limit: float | None = None):
    """Worker entry point: jobs = [(values, seed), ...] -> [result dict, ...]. Never raises for
    a failing simulation: the error is returned and the harness scores it as a penalty. An
    evaluation that runs past `time_limit` seconds of wall time is stopped and scored the same
    way (its result carries "timeout": True)."""
    out = []
    i = 0
    many = getattr(task, "evaluate_many", None)
    while i < len(jobs):
        # consecutive jobs of one candidate (the avg noisy runs) go to the task in one batch,
        # which simulates them in one rollout call; any trouble and they run one by one
        j = i + 1
        while j < len(jobs) and _same(jobs[j][0], jobs[i][0]):
            j += 1
        if many is not None and j - i > 1:
            batch = _evaluate_batch(task, jobs[i:j], time_limit)
            if batch is not None:
                out.extend(batch)
                i = j
                continue
        for values, seed in jobs[i:j]:
            out.append(_evaluate_one(task, values, seed, time_limit))
        i = j
    return out


def _same(a, b) -> bool:
    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    return a == b


def _score(task, ev) -> tuple[float, dict, str | None]:
    f = float(ev.fitness) if not isinstance(ev, (int, float)) else float(ev)
    info = dict(getattr(ev, "info", {}) or {})
    err = None
    if not math.isfinite(f):
        err = f"non-finite fitness ({f})"
    elif abs(f) > getattr(task, "blowup", 1e6):
        err = f"simulation blew up (fitness {f:.3g})"
    if err is not None:
        f = float(task.penalty)
    return f, info, err


def _evaluate_batch(task, jobs, time_limit):
    """Results of jobs [(values, seed)] sharing one candidate via task.evaluate_many, or None when
    the batch raised or ran past its wall-time limit (the caller then runs them one by one)."""
    t0 = time.perf_counter()
    try:
        with _wall_limit(None if not time_limit else time_limit * len(jobs)):
            evs = task.evaluate_many(jobs[0][0], [s for _, s in jobs])
    except Exception:  # noqa: BLE001 - EvaluationTimeout included: retried one by one
        return None
    wall = (time.perf_counter() - t0) / len(jobs)
    if len(evs) != len(jobs):
        return None
    out = []
    for ev in evs:
        f, info, err = _score(task, ev)
        out.append({"fitness": f, "wall": wall, "info": _jsonable(info), "error": err})
    return out


def _evaluate_one(task, values, seed, time_limit):
    t0 = time.perf_counter()
    err = None
    info = {}
    timed_out = False
    try:
        with _wall_limit(time_limit) as clock:
            ev = task.evaluate(values, seed)
        f, info, err = _score(task, ev)
        if clock.over():
            timed_out, err = True, None
    except EvaluationTimeout:
        timed_out = True
        f = float("nan")
    except Exception as e:  # noqa: BLE001 - any failure of one simulation is a penalty
        err = f"{type(e).__name__}: {e}"
        info = {"traceback": traceback.format_exc(limit=4)}
        f = float("nan")
    if timed_out:
        err = f"wall-time limit: the evaluation ran past {time_limit:g} s"
    if err is not None:
        f = float(task.penalty)
    r = {"fitness": f, "wall": time.perf_counter() - t0, "info": _jsonable(info), "error": err}
    if timed_out:
        r["timeout"] = True
    return r


def _jsonable(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, (np.floating, np.integer)):
            v = v.item()
        elif isinstance(v, np.ndarray):
            v = v.tolist()
        elif isinstance(v, (list, tuple)):
            v = [x.item() if isinstance(x, (np.floating, np.integer)) else x for x in v]
        if isinstance(v, float) and not math.isfinite(v):
            v = None
        out[k] = v
    return out


class _Partial(Exception):
    """A batch stopped early: by Ctrl-C (reason None) or a dead executor (reason: why)."""

    def __init__(self, done: dict, reason: str | None = None):
        self.done = done
        self.reason = reason


def dispatch(task, jobs: list, handle: ExecutorHandle, *, done: dict | None = None, on_result=None,
             time_limit: float | None = None) -> list:
    """Run jobs [(values, seed)] on the executor; results in job order. `done` maps job index ->
    result already known (from an interrupted run). On Ctrl-C raises _Partial with what finished.
    `time_limit`: wall seconds per evaluation (None: no limit)."""
    from concurrent.futures import FIRST_COMPLETED, wait

    results = dict(done or {})
    todo = [i for i in range(len(jobs)) if i not in results]
    if on_result and results:
        on_result([results[i] for i in sorted(results)])
    if not todo:
        return [results[i] for i in range(len(jobs))]
    # small chunks: a generation waits for its slowest chunk (falls make some runs longer)
    chunk = 1 if handle.workers <= 1 else max(1, math.ceil(len(todo) / (handle.workers * 12)))
    # ... of whole candidates where jobs come in runs of one candidate (its avg noisy runs), so a
    # worker simulates each candidate's runs in one batch (run_jobs)
    group = 1
    while group < len(todo) and todo[group] == todo[0] + group and _same(jobs[todo[group]][0], jobs[todo[0]][0]):
        group += 1
    if group > 1 and hasattr(task, "evaluate_many"):
        chunk = group * (chunk // group) if chunk >= group else (group if handle.workers <= 1 else chunk)
    chunks = [todo[i:i + chunk] for i in range(0, len(todo), chunk)]
    futures = {}
    from concurrent.futures import BrokenExecutor
    try:
        for c in chunks:
            if time_limit:
                fut = handle.executor.submit(run_jobs, task, [jobs[i] for i in c], time_limit)
            else:
                fut = handle.executor.submit(run_jobs, task, [jobs[i] for i in c])
            futures[fut] = c
            if fut.done():  # serial executor: report as we go
                _collect(fut, c, results, on_result)
            interrupts.check()      # a Ctrl-C / SIGTERM whose KeyboardInterrupt Python dropped
        pending = {f for f in futures if not f.done()}
        while pending:
            finished, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for f in finished:
                _collect(f, futures[f], results, on_result)
            interrupts.check()
    except KeyboardInterrupt:
        _salvage(futures, results, cancel_rest=True)
        raise _Partial(results) from None
    except BrokenExecutor as e:
        _salvage(futures, results)
        raise _Partial(results, f"the executor broke ({type(e).__name__}: {e}); "
                                f"a worker process probably died{_broken_pool_hint()}") from None
    for f, c in futures.items():
        if c[0] not in results:
            _collect(f, c, results, on_result)
    return [results[i] for i in range(len(jobs))]


def _broken_pool_hint() -> str:
    """The likely cause when a process pool breaks under a user's own script."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None) or ""
    if not path or os.path.basename(os.path.dirname(os.path.abspath(path))) == "skilldsl" \
            or os.path.basename(path) in ("skilldsl", "pytest", "__main__.py"):
        return ""
    return (f". If {os.path.basename(path)} calls optimize() or evaluate() at its top level, that is the cause: "
            f"worker processes start by importing the main script, so its code must sit under "
            f"`if __name__ == \"__main__\":`")


def _salvage(futures, results, cancel_rest: bool = False) -> None:
    """Keep every finished evaluation when a run stops early; cancel the rest if asked."""
    for f, c in futures.items():
        if f.done() and not f.cancelled() and c[0] not in results:
            try:
                _collect(f, c, results, None)
            except Exception:  # noqa: BLE001 - a failed one is simply not kept
                pass
        elif cancel_rest and not f.done():
            f.cancel()


def _collect(fut, idx, results, on_result):
    if idx[0] in results:
        return
    from concurrent.futures import BrokenExecutor
    try:
        res = fut.result()
    except BrokenExecutor:
        raise
    except Exception as e:  # noqa: BLE001 - the call failed as a whole: every job in it is a penalty
        res = [{"fitness": None, "wall": 0.0, "info": {}, "error": f"worker failed: {type(e).__name__}: {e}"}
               for _ in idx]
    for i, r in zip(idx, res):
        results[i] = r
    if on_result:
        on_result(res)


# Tasks whose robot should keep its heading: a re-evaluation run that turns more than this many
# degrees veers. A task object may set its own `heading_limit_deg` (None: no veer check).
HEADING_LIMIT_DEG = 45.0
_WALKS = ("walk_front", "walk_back", "walk_side")


def heading_limit(task) -> float | None:
    if hasattr(task, "heading_limit_deg"):
        v = task.heading_limit_deg
        return None if v is None else float(v)
    return HEADING_LIMIT_DEG if getattr(task, "name", None) in _WALKS else None


def stats(results: list, penalty: float | None = None, heading_limit_deg: float | None = None,
          detail: bool = False) -> dict:
    """Mean, standard error and the walking figures (falls, pitch, flight) over runs. With
    `heading_limit_deg`, `veers` counts the runs whose heading changed by more than that; with
    `detail`, `per_run_gait` lists each run's fitness, fall, sideways displacement and heading."""
    f = np.array([r["fitness"] if r["fitness"] is not None else (penalty if penalty is not None else np.nan)
                  for r in results], dtype=float)
    n = len(f)
    out = {"mean": float(np.mean(f)) if n else float("nan"),
           "stderr": float(np.std(f, ddof=1) / math.sqrt(n)) if n > 1 else 0.0,
           "runs": n, "failed": sum(1 for r in results if r.get("error"))}
    timeouts = sum(1 for r in results if r.get("timeout"))
    if timeouts:
        out["timed_out"] = timeouts
    infos = [r.get("info") or {} for r in results]
    if any("fell" in i for i in infos):
        out["falls"] = sum(1 for i in infos if i.get("fell"))
    for key in ("pitch_mean_deg", "pitch_peak_deg", "flight_fraction", "forward_m", "lateral_drift_m"):
        vals = [i[key] for i in infos if isinstance(i.get(key), (int, float))]
        if vals:
            out[key] = float(np.mean(vals))
    turns = [i.get("turn_deg") for i in infos]
    if heading_limit_deg is not None and any(isinstance(t, (int, float)) for t in turns):
        out["heading_limit_deg"] = float(heading_limit_deg)
        out["veers"] = sum(1 for t in turns if isinstance(t, (int, float)) and abs(t) > heading_limit_deg)
    if detail and any(k in i for i in infos for k in ("turn_deg", "lateral_m", "fell")):
        out["per_run_gait"] = [{"fitness": float(fi), "fell": i.get("fell"), "lateral_m": i.get("lateral_m"),
                                "lateral_drift_m": i.get("lateral_drift_m"), "turn_deg": i.get("turn_deg")}
                               for fi, i in zip(f, infos)]
    return out


FINAL_KEY = 2      # the seeds of both re-evaluations: (2, run)


def tied_generations(told) -> int:
    """How many generations' candidates all scored the same (to rounding). With common seeds that
    means the values searched changed nothing on that generation's trials (a skill the agent did
    not play there): the algorithm was told nothing it could rank, and moved at random."""
    n = 0
    for fs in told:
        if len(fs) > 1:
            lo, hi = min(fs), max(fs)
            if hi - lo <= 1e-9 * max(1.0, abs(lo), abs(hi)):
                n += 1
    return n


def _fitness_matrix(per: list, penalty: float) -> np.ndarray:
    """candidates x runs of fitness (a failed or non-finite one: the penalty)."""
    def fit(r):
        f = r.get("fitness")
        return float(f) if f is not None and math.isfinite(float(f)) else float(penalty)
    return np.array([[fit(r) for r in p] for p in per], dtype=float)


def trial_share(per: list, penalty: float) -> float | None:
    """With common seeds, the share of a run's fitness variance that belongs to the trial, the
    same for every candidate of the generation (an intraclass correlation: the variance of the
    trials' means less what the candidates' spread puts there, over that plus the spread within a
    trial). Near 1 the trial decides most of a run and common trials cancel it between candidates;
    near 0 the candidates' runs on one trial are as different as on different trials (in time to
    score a changed threshold changes the whole game), and common seeds buy nothing. None when it
    cannot be told (fewer than 2 candidates or runs, or no variance at all)."""
    f = _fitness_matrix(per, penalty)
    if f.ndim != 2 or f.shape[0] < 2 or f.shape[1] < 2:
        return None
    within = float(np.mean(np.var(f, axis=0, ddof=1)))
    trial = max(0.0, float(np.var(f.mean(axis=0), ddof=1)) - within / f.shape[0])
    total = trial + within
    return trial / total if total > 1e-12 else None


def against_reference(per: list, ref: list, best: int, penalty: float) -> dict:
    """A common-seeds generation against the seed on its own trials: the population's mean and
    candidate `best` minus the seed, trial by trial (`per[c][r]`, `ref[r]`: the results), with the
    standard errors of those paired differences. Fitness units: positive is better than the seed."""
    f = _fitness_matrix(per, penalty)
    s = _fitness_matrix([ref], penalty)[0]
    out = {"seed_ref": float(np.mean(s))}
    for key, d in (("mean_minus_seed", f.mean(axis=0) - s), ("best_minus_seed", f[best] - s)):
        out[key] = float(np.mean(d))
        out[f"{key}_stderr"] = float(np.std(d, ddof=1) / math.sqrt(len(d))) if len(d) > 1 else 0.0
    return out


def paired_difference(a: dict, b: dict) -> dict | None:
    """Re-evaluation a's fitness minus b's, run by run, where the two saw the same noise (the same
    key, the same number of runs): the mean, its standard error and the runs that pair; None where
    they did not, either lacks its per-run fitnesses, or fewer than 2 runs pair."""
    fa, fb = a.get("run_fitness"), b.get("run_fitness")
    if a.get("key") != b.get("key") or not fa or not fb or len(fa) != len(fb):
        return None
    d = np.array([x - y for x, y in zip(fa, fb) if x is not None and y is not None], dtype=float)
    if len(d) < 2:
        return None
    return {"mean": float(np.mean(d)), "stderr": float(np.std(d, ddof=1) / math.sqrt(len(d))), "runs": len(d)}


def answer_minus_seed(final: dict, seed: dict) -> dict:
    """The answer's re-evaluation minus the seed's (fitness units; positive: the answer is
    better): the mean and its standard error, paired run by run where the two saw the same noise
    (both on key 2, as every run since 2026-12-23 does), else from the two standard errors."""
    d = paired_difference(final, seed)
    if d is not None:
        return {**d, "paired": True}
    se = math.sqrt(float(final.get("stderr") or 0.0) ** 2 + float(seed.get("stderr") or 0.0) ** 2)
    return {"mean": float(final["mean"] - seed["mean"]), "stderr": se,
            "runs": int(final.get("runs") or 0), "paired": False}


def _public(ev: dict) -> dict:
    """A re-evaluation as summary.json shows it: without the per-run list the checkpoint keeps."""
    return {k: v for k, v in ev.items() if k != "run_fitness"}


def _allowed(runs: int, rate: float) -> int:
    return int(runs * rate + 0.5)          # 1 of 10 (or 9), 3 of 30


def verdict(final: dict, max_fall_rate: float = 0.1, seed: dict | None = None, seed_won: bool = False) -> str:
    """"ok", or "NOT A RESULT" when the answer fell in more than 1 of every 10 re-evaluation
    runs (rounded to the nearest whole run: 1 of 10 or of 9, 3 of 30 allowed) or veered (its
    heading changed by more than `heading_limit_deg` in more than 1 of 10); and, given the seed's
    re-evaluation, "NO BETTER THAN THE SEED" when the answer's mean is not above the seed's, or
    (`seed_won`) when the seed itself won the finalists' selection."""
    runs = int(final.get("runs") or 0)
    if runs == 0:
        return "NOT A RESULT: no runs were evaluated"
    allowed = _allowed(runs, max_fall_rate)
    bad, notes = [], []
    falls = final.get("falls")
    if falls is not None:
        if falls > allowed:
            bad.append(f"the answer fell in {falls} of {runs} re-evaluation runs (at most {allowed} allowed: 1 in 10)")
        elif falls:
            notes.append(f"{falls} fall(s) in {runs} re-evaluation runs")
    veers, limit = final.get("veers"), final.get("heading_limit_deg")
    if veers is not None and limit is not None:
        if veers > allowed:
            bad.append(f"it veers: the heading changed by more than {limit:g}° in {veers} of {runs} runs "
                       f"(at most {allowed} allowed: 1 in 10)")
        elif veers:
            notes.append(f"heading changed by more than {limit:g}° in {veers} of {runs}")
    worse = None
    if seed_won:
        worse = ("the seed won the selection among the finalists: no candidate of the search did better "
                 "(best_params holds the seed's values)")
    elif seed and seed.get("mean") is not None and final.get("mean") is not None:
        d = final["mean"] - seed["mean"]
        se = math.hypot(final.get("stderr") or 0.0, seed.get("stderr") or 0.0)
        if d <= 0:
            worse = (f"the answer's {final['mean']:.4g} is not above the seed's {seed['mean']:.4g} "
                     f"(best_params holds it anyway, marked as such)")
        elif d < 2 * se:
            notes.append(f"not clearly better than the seed: +{d:.3g}, within twice its standard error {se:.2g}")
    if bad:
        return "NOT A RESULT: " + "; ".join(bad + ([f"and no better than the seed: {worse}"] if worse else []))
    if worse:
        return "NO BETTER THAN THE SEED: " + worse
    return "ok" + (f" ({'; '.join(notes)})" if notes else "")


# ---------------------------------------------------------------------------------------------
# The run

@dataclass
class OptimizationResult:
    """What optimize() returns: the run folder, its summary, the answer (name -> value) and the
    learning curve; `interrupted` where it stopped early (Ctrl-C, a broken executor: its checkpoint
    resumes it)."""
    out: Path | None
    summary: dict
    params: dict
    curve: list = field(default_factory=list)
    interrupted: bool = False


class _Quiet:
    def start(self, **kw): pass
    def phase(self, name, total, label=""): pass
    def advance(self, results): pass
    def generation(self, row): pass
    def message(self, text): pass
    def close(self): pass


class CallbackProgress:
    """Progress for Python callers: `optimize(..., progress=fn)` calls fn(event) with a dict:

    - {"event": "start", "generations", "budget", "gen", "evals", "executor"}
    - {"event": "phase", "phase": "seed" | "search" | "final", "total", "label"}
    - {"event": "progress", "phase", "done", "total"} after every finished evaluation batch
    - {"event": "generation", "phase": "search", **curve row} after every generation
    - {"event": "message", "text"} (warnings, the seed's figures)
    - {"event": "done"}
    """

    def __init__(self, fn):
        self.fn = fn
        self.phase_name, self.done, self.total = None, 0, 0

    def start(self, **kw):
        self.fn({"event": "start", **kw})

    def phase(self, name, total, label=""):
        self.phase_name, self.done, self.total = name, 0, int(total)
        self.fn({"event": "phase", "phase": name, "total": int(total), "label": label})

    def advance(self, results):
        self.done += len(results)
        self.fn({"event": "progress", "phase": self.phase_name, "done": self.done, "total": self.total})

    def generation(self, row):
        self.done = row["evaluations"] + row.get("reference_evaluations", 0)
        self.fn({"event": "generation", "phase": "search", **row})

    def message(self, text):
        self.fn({"event": "message", "text": text})

    def close(self):
        self.fn({"event": "done"})


def as_progress(progress):
    """None -> quiet; a callable (not a progress object) -> CallbackProgress; else itself, with
    `phase` added where an older progress object lacks it."""
    if progress is None:
        return _Quiet()
    if callable(progress) and not hasattr(progress, "start"):
        return CallbackProgress(progress)
    if not hasattr(progress, "phase"):
        progress.phase = lambda name, total, label="": None
    return progress


# --- the run's pieces -------------------------------------------------------------------------

LOG = "evaluations.jsonl"
_OWN_FILES = ("best_params.toml", "best_params.txt", "summary.json", "curve.csv", "curve.png", LOG,
              "command.txt", CHECKPOINT)


class EvaluationLog:
    """evaluations.jsonl: one JSON record per simulation, appended as the run goes. The checkpoint
    keeps its length and SHA-256, so a resume continues a log that is exactly what the run wrote
    (one cut short, extended or edited is refused, never padded or silently truncated)."""

    def __init__(self, path: Path | None):
        self.path = path
        self.fh = None
        self.bytes = 0
        self.hash = hashlib.sha256()

    @classmethod
    def fresh(cls, path: Path | None) -> "EvaluationLog":
        log = cls(path)
        if path is not None:
            log.fh = open(path, "xb")          # never over a file: the folder was checked empty
        return log

    @classmethod
    def resume(cls, path: Path, nbytes: int, sha256: str) -> "EvaluationLog":
        log = cls(path)
        how = (f"restore it as the run left it, or start again with another --out (nothing was changed)")
        if nbytes:
            if not path.exists():
                raise RunError(f"{path}: missing, but the checkpoint records {nbytes} bytes of it; {how}")
            size = path.stat().st_size
            if size < nbytes:
                raise RunError(f"{path}: {size} bytes, shorter than the {nbytes} the checkpoint records "
                               f"(it was cut or replaced after the run wrote it); {how}")
            with open(path, "rb") as fh:
                left = nbytes
                while left:
                    b = fh.read(min(left, 1 << 20))
                    if not b:
                        break
                    log.hash.update(b)
                    left -= len(b)
            if log.hash.hexdigest() != sha256:
                raise RunError(f"{path}: its first {nbytes} bytes differ from what the run wrote "
                               f"(it was edited after the checkpoint); {how}")
        log.fh = open(path, "r+b" if path.exists() else "xb")
        log.fh.truncate(nbytes)        # records after the checkpoint: a generation it does not hold
        log.fh.seek(nbytes)
        log.bytes = nbytes
        return log

    def write(self, records) -> None:
        if self.fh is None:
            return
        data = b"".join((json.dumps(r, allow_nan=False, default=str) + "\n").encode() for r in records)
        self.fh.write(data)
        self.fh.flush()
        self.hash.update(data)
        self.bytes += len(data)

    @property
    def sha256(self) -> str:
        return self.hash.hexdigest()

    def close(self) -> None:
        if self.fh is not None:
            self.fh.close()
            self.fh = None

    @staticmethod
    def record(phase, values, seed_, r, **extra) -> dict:
        rec = {"phase": phase, **extra, "seed": seed_, "params": values, "fitness": r["fitness"],
               "wall": round(r["wall"], 6)}
        if r.get("error"):
            rec["error"] = r["error"]
        if r.get("timeout"):
            rec["timeout"] = True
        if r.get("info"):
            rec["info"] = {k: v for k, v in r["info"].items() if k != "traceback"}
        return rec


class CheckpointStore:
    """The run folder's checkpoint (checkpoint.json, data only: see checkpoint.py), and the rules
    for a folder: a fresh run goes only into a missing or empty folder; a resume needs the
    folder's own checkpoint with the same configuration. Nothing the tool did not write is ever
    deleted or overwritten."""

    def __init__(self, outdir: Path | None):
        self.outdir = outdir
        self.path = outdir / CHECKPOINT if outdir is not None else None

    def open(self, config: dict, resume: bool) -> dict | None:
        """The state to continue (resume) or None (fresh); RunError when the folder does not allow it."""
        d = self.outdir
        if d is None:
            if resume:
                raise RunError("resume needs a run folder (out=...)")
            return None
        legacy = d / LEGACY_CHECKPOINT
        if d.exists() and not d.is_dir():
            raise RunError(f"{d}: exists and is not a folder; choose another --out")
        if resume:
            if self.path.exists():
                try:
                    state = ckpt.load(self.path)
                except ckpt.CheckpointError as e:
                    raise RunError(f"{e}; nothing was changed") from None
            elif legacy.exists():
                raise RunError(ckpt.legacy_message(legacy))
            else:
                raise RunError(f"{d}: no checkpoint to resume ({CHECKPOINT} missing)")
            keys = list(config) + [k for k in OPTIONAL_CONFIG if k not in config]
            diff = [k for k in keys if state["config"].get(k, OPTIONAL_CONFIG.get(k))
                    != config.get(k, OPTIONAL_CONFIG.get(k))]
            if diff:
                raise RunError(f"{d}: the checkpoint belongs to a run with different "
                               f"{', '.join(diff)}; resume with the same options or choose another --out")
            return state
        if self.path.exists() or (d / "summary.json").exists():
            raise RunError(f"{d} already holds a run; pass --resume to continue it or choose another --out")
        if legacy.exists():
            raise RunError(f"{d} already holds a run of an older skilldsl ({LEGACY_CHECKPOINT}, which is no "
                           f"longer loaded: a pickle can run code); choose another --out")
        if d.exists():
            try:
                found = sorted(f.name for f in d.iterdir())
            except OSError as e:
                raise RunError(f"{d}: cannot list the folder ({e.strerror or e})") from None
            if found:
                names = ", ".join(found[:5]) + (f" and {len(found) - 5} more" if len(found) > 5 else "")
                raise RunError(f"{d} is not empty and holds no skilldsl run ({names}); a run never writes "
                               f"over files it did not make: choose another --out, or empty the folder yourself")
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise RunError(f"{d}: cannot make the run folder ({e.strerror or e})") from None
        return None

    def save(self, state: dict) -> None:
        if self.path is not None:
            ckpt.save(self.path, state)


def _roundtrip(o):
    """`o` as it reads back from JSON (tuples become lists, non-finite floats null)."""
    return json.loads(json.dumps(ckpt._clean(o)))


class _Run:
    """What the phases share: the task, the space, seeds, executor, progress, state, log, store."""

    def __init__(self, task, space, *, seed, handle, rep, state, log, store, reeval_runs, time_limit, hlimit,
                 finalists: "Finalists"):
        self.task, self.space, self.seed, self.handle, self.rep = task, space, seed, handle, rep
        self.state, self.log, self.store = state, log, store
        self.reeval_runs, self.time_limit, self.hlimit = reeval_runs, time_limit, hlimit
        self.penalty = float(task.penalty)
        self.t_start = time.perf_counter() - state["wall"]
        self.finalists = finalists

    def checkpoint(self) -> None:
        self.state["wall"] = time.perf_counter() - self.t_start
        self.state["log_bytes"], self.state["log_sha256"] = self.log.bytes, self.log.sha256
        self.store.save(self.state)

    def warn_failures(self, results, where) -> None:
        for r in results:
            if r.get("error"):
                self.state["failed"] += 1
                if r.get("timeout"):
                    self.state["timed_out"] = self.state.get("timed_out", 0) + 1
                self.rep.message(f"warning: {where}: {r['error']} -> scored {self.penalty:g}")
                if r["fitness"] is None:
                    self.rep.message(f"warning: {where}: no fitness -> scored {self.penalty:g}")
                    r["fitness"] = self.penalty

    def dispatch(self, jobs, done, on_result=None):
        return dispatch(self.task, jobs, self.handle, done=done, on_result=on_result, time_limit=self.time_limit)

    def evaluate_fixed(self, phase, values, key0, label):
        """The `reeval_runs`-run re-evaluation of one parameter set (the seed or the answer)."""
        state = self.state
        jobs = [(values, derive_seed(self.seed, key0, i)) for i in range(self.reeval_runs)]
        done = state["partial"].get(phase, {})
        self.rep.phase(phase, len(jobs), label)
        try:
            res = self.dispatch(jobs, done, on_result=self.rep.advance)
        except _Partial as p:
            state["partial"] = {phase: p.done}
            raise
        self.warn_failures(res, f"{phase} evaluation")
        self.log.write([EvaluationLog.record(phase, values, s, r, run=i)
                        for i, ((_, s), r) in enumerate(zip(jobs, res))])
        state["partial"] = {}
        out = stats(res, self.penalty, self.hlimit, detail=True)
        # which noise the runs saw, and each run's fitness: a paired comparison needs both
        out["key"] = int(key0)
        f = [r["fitness"] if r["fitness"] is not None else self.penalty for r in res]
        out["run_fitness"] = [float(x) if x is not None and math.isfinite(x) else None for x in f]
        return out


class SeedPhase:
    """1. The seed, re-evaluated like the answer will be, on the same seeds (key 2), so the two
    re-evaluations pair run by run."""

    name = "seed"

    def run(self, run: _Run, algorithm) -> None:
        st = run.state
        if st["seed_eval"] is not None:
            return
        seed_values = run.space.mapping(run.space.defaults)
        st["seed_eval"] = run.evaluate_fixed("seed", seed_values, FINAL_KEY,
                                             f"re-evaluating the seed ({run.reeval_runs} runs)")
        st["phase"] = "search"
        run.checkpoint()
        run.rep.message(f"seed: {_fmt(st['seed_eval'])}")


class SearchPhase:
    """2. The search: `generations` generations of ask, evaluate (popsize x avg), tell."""

    name = "search"

    def __init__(self, algo, popsize, avg, generations, budget, out_label, common_seeds: bool = False,
                 reference: bool = False):
        self.algo, self.popsize, self.avg, self.generations, self.budget = algo, popsize, avg, generations, budget
        self.out_label, self.common_seeds = out_label, common_seeds
        self.reference = bool(reference and common_seeds)     # the seed on each generation's common trials

    def seed(self, master: int, g: int, c: int, r: int) -> int:
        """Run r of candidate c in generation g: its own trial, or with common_seeds the
        generation's r-th trial, the same for every candidate."""
        return derive_seed(master, 5, g, r) if self.common_seeds else derive_seed(master, 0, g, c, r)

    def run(self, run: _Run, algorithm) -> None:
        st, space, rep, popsize, avg = run.state, run.space, run.rep, self.popsize, self.avg
        if st["gen"] >= self.generations:
            return
        ref = self.reference
        extra = self.generations * avg if ref else 0
        rep.phase("search", self.budget + extra, f"search ({self.algo}, {self.generations} generations"
                  + (", the seed on each one's trials" if ref else "") + ")")
        done_before = st["evals"] + st.get("reference_evals", 0)
        if done_before:
            rep.advance([None] * done_before)
        seed_values = space.mapping(space.defaults)
        while st["gen"] < self.generations:
            interrupts.check()          # between generations: the checkpoint of the last one stands
            g = st["gen"]
            xs = algorithm.ask()
            if len(xs) != popsize:
                raise RunError(f"algorithm {self.algo} asked {len(xs)} candidates, expected {popsize}")
            values = [space.mapping(space.clip(space.from_unit(x))) for x in xs]
            jobs = [(values[c], self.seed(run.seed, g, c, r)) for c in range(popsize) for r in range(avg)]
            n = len(jobs)
            if ref:         # after the candidates, so a partial generation's indices stay theirs
                jobs += [(seed_values, self.seed(run.seed, g, 0, r)) for r in range(avg)]
            try:
                res = run.dispatch(jobs, st["partial"].get("search"), on_result=rep.advance)
            except _Partial as p:
                st["partial"] = {"search": p.done}
                raise
            run.warn_failures(res, f"generation {g + 1}")
            res, res_ref = res[:n], res[n:]
            per = [res[c * avg:(c + 1) * avg] for c in range(popsize)]
            cand = [stats(p, run.penalty) for p in per]
            fs = np.array([c["mean"] for c in cand])
            algorithm.tell(xs, fs)
            run.finalists.offer(g, xs, fs)
            st["evals"] += n
            run.log.write([EvaluationLog.record("search", values[c], jobs[c * avg + r][1], per[c][r], gen=g, cand=c, run=r)
                           for c in range(popsize) for r in range(avg)]
                          + [EvaluationLog.record("reference", seed_values, jobs[n + r][1], res_ref[r], gen=g, run=r)
                             for r in range(len(res_ref))])
            ib = int(np.argmax(fs))
            s_all = stats([r for p in per for r in p], run.penalty)
            row = {"generation": g + 1, "evaluations": st["evals"],
                   "best": float(fs[ib]), "best_stderr": cand[ib]["stderr"],
                   "mean": float(np.mean(fs)),
                   "mean_stderr": float(np.std(fs, ddof=1) / math.sqrt(len(fs))) if len(fs) > 1 else 0.0,
                   "best_so_far": float(max([fs[ib]] + [r["best"] for r in st["curve"]])),
                   "fall_rate": (s_all["falls"] / s_all["runs"]) if "falls" in s_all else None,
                   "pitch_mean_deg": s_all.get("pitch_mean_deg"), "flight_fraction": s_all.get("flight_fraction"),
                   "failed": s_all["failed"], "wall_seconds": time.perf_counter() - run.t_start}
            if self.common_seeds:
                row["trial_share"] = trial_share(per, run.penalty)
            if ref:
                st["reference_evals"] = st.get("reference_evals", 0) + len(res_ref)
                row.update(against_reference(per, res_ref, ib, run.penalty),
                           reference_evaluations=st["reference_evals"])
            st["curve"].append(row)
            st["told"].append([float(f) for f in fs])
            st["asked"].append(ckpt.digest(xs))
            st["gen"] = g + 1
            st["partial"] = {}
            run.checkpoint()
            if run.store.outdir is not None:      # the learning curve so far, for long runs
                from .outputs import plot_curve, write_curve_csv
                write_curve_csv(run.store.outdir, st["curve"])
                if st["gen"] % 5 == 0 and st["gen"] < self.generations:
                    plot_curve(st["curve"], run.store.outdir / "curve.png",
                               title=f"{self.out_label}, generation {st['gen']} of {self.generations})",
                               unit=run.task.unit, seed_fitness=st["seed_eval"])
            rep.generation(row)


class Finalists:
    """The `k` best candidates the search has scored (by their averaged fitness), fed generation by
    generation, by the search and by the replay of a resumed run alike."""

    def __init__(self, k: int):
        self.k = int(k)
        self.rows: list[tuple[float, int, int, np.ndarray]] = []     # (fitness, generation, candidate, x)

    def offer(self, g: int, xs, fs) -> None:
        if self.k <= 0:
            return
        for c, (x, f) in enumerate(zip(xs, fs)):
            if math.isfinite(float(f)):
                self.rows.append((float(f), g, c, np.array(x, dtype=float)))
        self.rows.sort(key=lambda r: (-r[0], r[1], r[2]))
        del self.rows[4 * self.k:]          # slack for candidates that clip to the same values

    def pool(self, space: ParamSpace, answer: dict, answer_label: str, seed_values: dict) -> list[dict]:
        """The finalists: the algorithm's answer, the k best distinct search candidates, the seed."""
        out = [{"label": answer_label, "values": answer}]
        for f, g, c, x in self.rows:
            if len(out) > self.k:
                break
            v = space.mapping(space.clip(space.from_unit(x)))
            if all(v != o["values"] for o in out):
                out.append({"label": f"generation {g + 1}, candidate {c + 1} (search mean {f:.4g})", "values": v})
        if all(seed_values != o["values"] for o in out):
            out.append({"label": "the seed", "values": seed_values, "seed": True})
        return out


def _ok(s: dict, runs: int) -> bool:
    allowed = _allowed(runs, 0.1)
    return (s.get("falls") or 0) <= allowed and (s.get("veers") or 0) <= allowed


def choose(selection: list[dict], margin: float = 0.0) -> int:
    """The finalist to keep: the best mean among those that fall and veer in at most 1 of 10 runs;
    when none does, the one with the fewest such runs (then the best mean).

    With `margin` > 0 the algorithm's own answer (finalist 0) is kept unless one that passes beats
    it by more than `margin` standard errors of the paired difference on the selection runs: with
    finalists this close, the best of several means on a few hundred noisy runs is mostly the
    noise's pick. Among those that beat it so, the best mean; an answer that falls or veers too
    often is not kept this way (the rule without the margin decides)."""
    if margin > 0 and selection and selection[0]["ok"]:
        ref = selection[0]
        better = []
        for i, s in enumerate(selection[1:], start=1):
            d = paired_difference(s, ref)
            if s["ok"] and d is not None and d["mean"] > margin * d["stderr"]:
                better.append(i)
        return max(better, key=lambda i: (selection[i]["mean"], -i)) if better else 0

    def key(i):
        s = selection[i]
        bad = (s.get("falls") or 0) + (s.get("veers") or 0)
        m = s["mean"] if s.get("mean") is not None and math.isfinite(s["mean"]) else -math.inf
        return (1, 0, m) if s["ok"] else (0, -bad, m)
    return max(range(len(selection)), key=lambda i: (key(i), -i))


class FinalPhase:
    """3. The answer, re-evaluated over fresh noise; with finalists, chosen among them first."""

    name = "final"

    def __init__(self, answer_label: str = "the algorithm's answer", margin: float = 0.0):
        self.answer_label, self.margin = answer_label, float(margin)

    def select(self, run: _Run, answer: dict) -> dict:
        """Re-evaluate every finalist on the same selection seeds (key 6); the chosen one's values."""
        st, space = run.state, run.space
        if "selection_pool" not in st:
            st["selection_pool"] = run.finalists.pool(space, answer, self.answer_label,
                                                      space.mapping(space.defaults))
            st["selection"] = []
        pool, sel = st["selection_pool"], st["selection"]
        st["phase"] = "select"
        for i in range(len(sel), len(pool)):
            f = pool[i]
            s = run.evaluate_fixed("select", f["values"], 6,
                                   f"selecting: finalist {i + 1} of {len(pool)}, {f['label']} ({run.reeval_runs} runs)")
            s.pop("per_run_gait", None)
            sel.append({"label": f["label"], **s, "ok": _ok(s, s["runs"]), "seed": bool(f.get("seed"))})
            run.checkpoint()
        i = choose(sel, self.margin)
        st["chosen"] = i
        run.rep.message(f"selected finalist {i + 1} of {len(pool)}: {pool[i]['label']} "
                        f"({_fmt(sel[i])} on the selection seeds)")
        if self.margin > 0 and i == 0:
            best = choose(sel)
            d = paired_difference(sel[best], sel[0]) if best != 0 else None
            if d is not None and d["stderr"] > 0:
                run.rep.message(f"  the best mean there, {pool[best]['label']}, beat it by {abs(d['mean']):.4g} "
                                f"({d['stderr']:.2g}) paired, {d['mean'] / d['stderr']:.2g} standard errors: "
                                f"not more than the finalist margin's {self.margin:g}")
        return pool[i]["values"]

    def run(self, run: _Run, algorithm) -> None:
        st = run.state
        if st.get("final") is not None:       # (a resumed finished run has it already)
            return
        answer = run.space.mapping(run.space.clip(run.space.from_unit(algorithm.answer())))
        if run.finalists.k > 0:
            answer = self.select(run, answer)
        st["phase"] = "final"
        st["final"] = run.evaluate_fixed("final", answer, FINAL_KEY, f"re-evaluating the answer ({run.reeval_runs} runs)")
        st["phase"] = "done"
        run.checkpoint()


class RecordedCandidates:
    """The candidates each finished generation evaluated, as the run's evaluation log holds them
    (natural units, mapped back to the unit box), read only when a replay needs them: on another
    machine pycma can sample other candidates than the machine that started the run (LAPACK builds
    for other CPUs give eigenvectors other signs; docs/optimize.md). The log's first `nbytes` are
    the part the checkpoint vouches for; a record that is not finite numbers for every parameter
    counts as missing, and values are clipped to the box. The log's fitnesses must average to what
    the checkpoint says each candidate was told (else one of the two was edited: refused)."""

    def __init__(self, path: Path, nbytes: int, space: ParamSpace, generations: int, avg: int, penalty: float):
        self.path, self.nbytes, self.space, self.generations = Path(path), int(nbytes), space, int(generations)
        self.avg, self.penalty = int(avg), float(penalty)
        self._by_gen: dict[int, dict[int, tuple[np.ndarray, dict[int, float]]]] | None = None

    def _load(self) -> dict:
        by_gen: dict[int, dict[int, tuple[np.ndarray, dict[int, float]]]] = {}
        try:
            with open(self.path, "rb") as fh:
                data = fh.read(self.nbytes)
        except OSError:
            return by_gen
        names = self.space.names
        for line in data.splitlines():
            try:
                r = json.loads(line)
            except ValueError:
                continue
            if not (isinstance(r, dict) and r.get("phase") == "search" and isinstance(r.get("params"), dict)):
                continue
            g, c, k, f = r.get("gen"), r.get("cand"), r.get("run"), r.get("fitness")
            if not (all(isinstance(i, int) and not isinstance(i, bool) for i in (g, c, k)) and 0 <= g < self.generations):
                continue
            vals = r["params"]
            if not all(isinstance(vals.get(n), (int, float)) and not isinstance(vals.get(n), bool)
                       and math.isfinite(vals[n]) for n in names):
                continue
            x, fs = by_gen.setdefault(g, {}).setdefault(
                c, (np.clip(self.space.to_unit(np.array([float(vals[n]) for n in names])), 0.0, 1.0), {}))
            fs[k] = float(f) if isinstance(f, (int, float)) and not isinstance(f, bool) else self.penalty
        return by_gen

    def __call__(self, g: int, popsize: int, told) -> list[np.ndarray] | None:
        """Generation `g`'s candidates, or None when the log does not hold them all."""
        if self._by_gen is None:
            self._by_gen = self._load()
        row = self._by_gen.get(g, {})
        if sorted(row) != list(range(popsize)):
            return None
        for c in range(popsize):
            fs = row[c][1]
            if sorted(fs) != list(range(self.avg)):
                return None
            mean = float(np.mean([fs[k] for k in range(self.avg)]))
            if not math.isclose(mean, float(told[c]), rel_tol=1e-9, abs_tol=1e-9):
                raise RunError(f"the checkpoint cannot be continued: generation {g + 1}, candidate {c + 1} was told "
                               f"{float(told[c]):.6g} but its runs in evaluations.jsonl average {mean:.6g} (one of "
                               f"the two files was edited); start again with another --out")
        return [row[c][0] for c in range(popsize)]

    def vouches_for(self, told: list, popsize: int) -> bool:
        """Every finished generation's candidates are in the log, with the fitnesses told."""
        return all(self(g, popsize, fs) is not None for g, fs in enumerate(told))


def _rebuild(algo, space, popsize, seed, generations, sigma0, state, finalists: Finalists | None = None,
             recorded: RecordedCandidates | None = None):
    """A fresh algorithm, replayed through the generations the checkpoint holds (feeding
    `finalists` the candidates it replays). Where the fresh algorithm asks other candidates than
    the run did (another machine: see RecordedCandidates), it is told the candidates the run
    evaluated, read from `recorded`; the returned note (None when the replay was exact) says from
    which generation and by how much the two differed."""
    algorithm = make_algorithm(algo, space, popsize, derive_seed(seed, 3), generations, sigma0=sigma0)
    note = None
    for g, (fs, dg) in enumerate(zip(state["told"], state["asked"])):
        xs = algorithm.ask()
        if ckpt.digest(xs) != dg:
            if note is None and not (recorded is not None and recorded.vouches_for(state["told"], popsize)):
                raise RunError(f"the checkpoint cannot be continued: replaying generation {g + 1} gives other "
                               f"candidates than the run had (another version of pycma or numpy, or another "
                               f"machine), and the run's evaluations.jsonl does not hold every finished generation's "
                               f"candidates to replay instead; start again with another --out")
            rec = recorded(g, popsize, fs)
            diff = max(float(np.max(np.abs(np.asarray(a) - b))) for a, b in zip(xs, rec))
            if note is None:
                note = {"from_generation": g + 1, "max_unit_diff": diff}
            note["max_unit_diff"] = max(note["max_unit_diff"], diff)
            xs = rec
        algorithm.tell(xs, np.asarray(fs, dtype=float))
        if finalists is not None:
            finalists.offer(g, xs, fs)
    return algorithm, note


def _check_options(algo, budget, popsize, avg, seed, sigma0, reeval_runs, eval_timeout, finalists=0):
    for name, v in (("budget", budget), ("population size", popsize), ("averaging runs", avg),
                    ("seed", seed), ("re-evaluation runs", reeval_runs), ("finalists", finalists)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise RunError(f"{name} must be a whole number, not {v!r}")
    if popsize < 1 or avg < 1:
        raise RunError("population size and averaging runs must be at least 1")
    if algo == "hc" and popsize < 2:
        raise RunError("hill climbing needs a population of at least 2 (the current point and a neighbour)")
    if algo == "cma" and popsize < 2:
        raise RunError("CMA-ES needs a population of at least 2 (it adapts from the ranking of candidates)")
    if seed < 0:
        raise RunError(f"the seed must be a whole number >= 0, not {seed}")
    if reeval_runs < 1:
        raise RunError("re-evaluation runs must be at least 1")
    if finalists < 0:
        raise RunError(f"finalists must be a whole number >= 0 (0: the algorithm's answer alone), not {finalists}")
    if not (isinstance(sigma0, (int, float)) and math.isfinite(sigma0) and sigma0 > 0):
        raise RunError(f"sigma0 must be a positive finite number (a scale of the step sizes), not {sigma0!r}")
    if eval_timeout is not None and not (isinstance(eval_timeout, (int, float)) and eval_timeout >= 0
                                         and not math.isnan(eval_timeout)):
        raise RunError(f"the evaluation time limit must be a number of seconds >= 0 (0: none), not {eval_timeout!r}")


def optimize(task, space: ParamSpace, *, algo: str = "cma", budget: int = 1500, popsize: int = 10,
             avg: int = 5, seed: int = 0, executor: ExecutorHandle | None = None, workers: int | None = None,
             out: str | Path | None = None, resume: bool = False, reeval_runs: int = REEVAL_RUNS,
             progress=None, command: str | None = None, meta: dict | None = None,
             write_params=None, sigma0: float = 1.0, eval_timeout: float | None = EVAL_TIMEOUT,
             finalists: int = 0, common_seeds: bool = False, finalist_margin: float = 0.0,
             seed_reference: bool | None = None) -> OptimizationResult:
    """Optimise `space` for `task`. See the module docstring. Raises RunError for a bad set-up
    and Interrupted (after checkpointing) on Ctrl-C. `progress`: None, a progress object
    (progress.py) or a callable taking event dicts (see CallbackProgress). `eval_timeout`: wall
    seconds one simulation may take before it is stopped and scored the task's penalty (0 or None:
    no limit). `finalists`: how many of the search's best candidates compete with the algorithm's
    answer and the seed in a selection before the final re-evaluation; `common_seeds`: every
    candidate of a generation on the same trials (module docstring); `finalist_margin`: the
    algorithm's answer is kept unless a finalist beats it by more than this many paired standard
    errors (0: the best mean; see `choose`); `seed_reference`: with common seeds, the seed also runs
    on each generation's trials, for the curve's paired columns (None: whenever `common_seeds`; a
    resumed run keeps what it began with)."""
    _check_options(algo, budget, popsize, avg, seed, sigma0, reeval_runs, eval_timeout, finalists)
    try:
        finalist_margin = float(finalist_margin)
    except (TypeError, ValueError):
        raise RunError(f"the finalist margin must be a number of standard errors >= 0, not {finalist_margin!r}") from None
    if not math.isfinite(finalist_margin) or finalist_margin < 0:
        raise RunError(f"the finalist margin must be a number of standard errors >= 0, not {finalist_margin}")
    if finalist_margin > 0 and not int(finalists):
        raise RunError("a finalist margin needs finalists to weigh against the answer (--finalists K, K >= 1)")
    budget, popsize, avg, seed, finalists = int(budget), int(popsize), int(avg), int(seed), int(finalists)
    per_gen = popsize * avg
    generations = budget // per_gen
    if generations < 1:
        raise RunError(f"budget {budget} is smaller than one generation ({popsize} x {avg} = {per_gen} simulations)")
    if len(space) == 0:
        raise RunError("the skill has no parameters to optimise (declare some with PARAM)")
    config = _roundtrip({"task": task.describe(), "algo": algo, "budget": budget, "popsize": popsize, "avg": avg,
                         "seed": seed, "generations": generations, "params": space.to_list(),
                         "reeval_runs": reeval_runs, "format": FORMAT, "sigma0": float(sigma0),
                         **({"finalists": finalists} if finalists else {}),
                         **({"common_seeds": True} if common_seeds else {}),
                         **({"finalist_margin": finalist_margin} if finalist_margin else {})})
    rep = as_progress(progress)
    commit = git_commit()           # the code this process runs (a resumed run: the last part's)
    outdir = Path(out) if out is not None else None
    store = CheckpointStore(outdir)
    state = store.open(config, resume)
    fresh = state is None
    if fresh:
        state = {"format": FORMAT, "config": config, "gen": 0, "evals": 0, "curve": [], "told": [], "asked": [],
                 "seed_eval": None, "final": None, "partial": {}, "wall": 0.0, "failed": 0, "timed_out": 0,
                 "log_bytes": 0, "log_sha256": hashlib.sha256().hexdigest(), "phase": "seed",
                 "seed_reference": bool(common_seeds and (seed_reference is None or seed_reference))}
    pool = Finalists(finalists)
    if outdir is None:
        log = EvaluationLog(None)
    elif fresh:
        store.save(state)                 # first: a folder the tool made always holds its checkpoint
        log = EvaluationLog.fresh(outdir / LOG)
    else:
        log = EvaluationLog.resume(outdir / LOG, state["log_bytes"], state["log_sha256"])
    try:
        recorded = (RecordedCandidates(outdir / LOG, state["log_bytes"], space, generations, avg, task.penalty)
                    if not fresh else None)
        algorithm, replay_note = _rebuild(algo, space, popsize, seed, generations, sigma0, state, pool, recorded)
    except BaseException:
        log.close()
        raise
    if replay_note is not None:
        # the unfinished generation's evaluations belong to candidates the rebuilt algorithm will not ask
        dropped = len(state["partial"].get("search", {})) if state["phase"] == "search" else 0
        if dropped:
            state["partial"] = {k: v for k, v in state["partial"].items() if k != "search"}
        replay_note.update({"resumed_at_generation": state["gen"], "dropped_partial": dropped})
        state.setdefault("replays", []).append(replay_note)
    if command and outdir is not None:
        (outdir / "command.txt").write_text(command + "\n")

    own = executor is None
    handle = as_handle(executor) if executor is not None else make_executor(workers)
    run = _Run(task, space, seed=seed, handle=handle, rep=rep, state=state, log=log, store=store,
               reeval_runs=reeval_runs, time_limit=float(eval_timeout) if eval_timeout else None,
               hlimit=heading_limit(task), finalists=pool)
    own_answer = "distribution mean" if algo in ("cma", "cem") else "best candidate"
    phases = [SeedPhase(), SearchPhase(algo, popsize, avg, generations, budget,
                                       f"{algo} on {task.name} (seed {seed}", common_seeds=common_seeds,
                                       reference=bool(state.get("seed_reference"))),
              FinalPhase(answer_label=own_answer, margin=finalist_margin)]
    interrupted = False
    broken = None
    try:
        rep.start(generations=generations, budget=budget, gen=state["gen"], evals=state["evals"],
                  executor=handle.description)
        if replay_note is not None:
            n = replay_note
            rep.message(f"resumed on another machine's arithmetic: from generation {n['from_generation']} the "
                        f"rebuilt {algo} asked other candidates than the run had (by up to {n['max_unit_diff']:.2g} "
                        f"of a parameter's range), so it was told the candidates the run evaluated "
                        f"(evaluations.jsonl) and goes on from the same state up to rounding; the rest of the run "
                        f"is not bit-identical to an uninterrupted one"
                        + (f"; the {n['dropped_partial']} evaluations of the unfinished generation "
                           f"{state['gen'] + 1} are for candidates it will not ask again and are redone"
                           if n["dropped_partial"] else ""))
        for phase in phases:
            phase.run(run, algorithm)
    except _Partial as p:
        interrupted = True
        if outdir is not None:
            run.checkpoint()
        if p.reason:
            broken = p.reason
        rep.message(f"interrupted: checkpoint written to {outdir / CHECKPOINT}" if outdir else "interrupted")
    except KeyboardInterrupt:
        # outside an evaluation batch (between generations): the last checkpoint stands as written
        interrupted = True
        raise Interrupted(None) from None
    finally:
        rep.close()
        log.close()
        if own:
            handle.close(cancel=interrupted)

    answer = space.mapping(space.clip(space.from_unit(algorithm.answer())))
    answer_label, seed_won = own_answer, False
    if state.get("chosen") is not None:
        chosen = state["selection_pool"][state["chosen"]]
        answer, answer_label, seed_won = dict(chosen["values"]), chosen["label"], bool(chosen.get("seed"))
    final, seed_eval = state.get("final"), state.get("seed_eval")
    summary = {
        "task": task.name, "algo": algo, "budget": budget, "evaluations": state["evals"],
        "generations": state["gen"], "planned_generations": generations, "popsize": popsize, "avg": avg,
        "seed": seed, "sigma0": float(sigma0), "executor": handle.description,
        "seed_fitness": seed_eval, "final": final,
        "verdict": verdict(final, seed=seed_eval, seed_won=seed_won) if final else "interrupted: no final re-evaluation yet",
        "failed_evaluations": state["failed"], "timed_out_evaluations": state.get("timed_out", 0),
        "eval_timeout_s": float(eval_timeout) if eval_timeout else None,
        "wall_seconds": time.perf_counter() - run.t_start,
        "unit": task.unit, "interrupted": interrupted, "answer": answer_label,
        "params": answer, "task_config": task.describe(), "git_commit": commit,
    }
    if state.get("replays"):
        summary["replays"] = state["replays"]
    if finalists:
        summary["finalists"] = finalists
        if finalist_margin:
            summary["finalist_margin"] = finalist_margin
        if state.get("selection") is not None:
            sel = state["selection"]
            summary["selection"] = [{**_public(r), "chosen": i == state.get("chosen"),
                                     **({"minus_answer": paired_difference(r, sel[0])} if i and sel else {})}
                                    for i, r in enumerate(sel)]
    if common_seeds:
        summary["common_seeds"] = True
        summary["tied_generations"] = tied_generations(state["told"])
        summary["seed_reference"] = bool(state.get("seed_reference"))
        shares = [r["trial_share"] for r in state["curve"] if r.get("trial_share") is not None]
        if shares:
            summary["trial_share"] = float(np.mean(shares))
        if state.get("reference_evals"):
            summary["reference_evaluations"] = int(state["reference_evals"])
    if final and seed_eval:
        summary["better_than_seed"] = bool(final["mean"] > seed_eval["mean"]) and not seed_won
        summary["answer_minus_seed"] = answer_minus_seed(final, seed_eval)
    if final:
        summary["final"] = {**_public(final), **task.extra_summary(final["mean"])}
    if seed_eval:
        summary["seed_fitness"] = {**_public(seed_eval), **task.extra_summary(seed_eval["mean"])}
    if meta:
        summary.update(meta)
    result = OptimizationResult(outdir, summary, answer, state["curve"], interrupted)
    if outdir is not None:
        from .outputs import write_outputs
        write_outputs(outdir, result, space, write_params=write_params)
    if broken:
        raise RunError(f"{broken}. Everything finished is in the checkpoint"
                       + (f"; continue with resume (--resume --out {outdir})" if outdir else ""))
    if interrupted:
        raise Interrupted(result)
    return result


def _fmt(s: dict) -> str:
    t = f"{s['mean']:.3f} ± {s['stderr']:.3f} over {s['runs']} runs"
    if "falls" in s:
        t += f", {s['falls']} fell"
    return t


def evaluate(task, values: dict, *, runs: int = REEVAL_RUNS, seed: int = 0, executor: ExecutorHandle | None = None,
             workers: int | None = None) -> dict:
    """Mean and standard error of one parameter set over `runs` noisy runs (seed keys (4, run)),
    with each run's gait figures (`per_run_gait`) and, for walks, how many veered."""
    for name, v, lo in (("runs", runs, 1), ("seed", seed, 0)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise RunError(f"{name} must be a whole number >= {lo}, not {v!r}")
    own = executor is None
    handle = as_handle(executor) if executor is not None else make_executor(workers)
    try:
        jobs = [(values, s) for s in evaluation_seeds(seed, runs)]
        try:
            res = dispatch(task, jobs, handle)
        except _Partial as p:
            if p.reason:
                raise RunError(p.reason) from None
            raise Interrupted(stats([p.done[i] for i in sorted(p.done)], task.penalty) if p.done else None) from None
        for r in res:
            if r.get("error"):
                print(f"warning: {r['error']} -> scored {task.penalty:g}", file=sys.stderr)
        s = stats(res, task.penalty, heading_limit(task), detail=True)
        s.update(task.extra_summary(s["mean"]))
        s["per_run"] = [r["fitness"] for r in res]
        return s
    finally:
        if own:
            handle.close()
