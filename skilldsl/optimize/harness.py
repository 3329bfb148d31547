"""The optimisation harness: budget, averaging, seeds, executors, checkpoints, re-evaluation.

    result = optimize(task, space, algo="cma", budget=1500, popsize=10, avg=5, seed=0, out="runs/x")

- Budget = simulations in the search: generations x population x averaging runs. The number of
  generations is budget // (popsize * avg); no algorithm ever gets more (we drive pycma's
  generations ourselves, so its between-generation maxfevals check never matters).
  Re-evaluations (the seed before, the answer after: 10 runs each) are reported separately.
- One master seed. Every evaluation's seed is SeedSequence(master, spawn_key=key) with
  key (0, generation, candidate, run) in the search, (1, run) for the seed's evaluation and
  (2, run) for the final re-evaluation; the algorithm's own generator uses key (3,). So a run
  gives the same numbers on any executor and any number of workers.
- A checkpoint after every generation, written atomically (temp file + os.replace). Ctrl-C
  writes one too, including the evaluations of the unfinished generation already done, so
  `resume=True` loses nothing and ends exactly where an uninterrupted run would.
- An evaluation that raises, returns NaN/inf or a blown-up value is logged with a warning and
  scored `task.penalty`; it never ends the run.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..params import ParamSpace
from .algorithms import make_algorithm
from .executors import ExecutorHandle, make_executor

CHECKPOINT = "checkpoint.pkl"
FORMAT = 1
REEVAL_RUNS = 10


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


# ---------------------------------------------------------------------------------------------
# Evaluations (run in workers)

def run_jobs(task, jobs):
    """Worker entry point: jobs = [(values, seed), ...] -> [result dict, ...]. Never raises for
    a failing simulation: the error is returned and the harness scores it as a penalty."""
    out = []
    for values, seed in jobs:
        t0 = time.perf_counter()
        err = None
        info = {}
        try:
            ev = task.evaluate(values, seed)
            f = float(ev.fitness) if not isinstance(ev, (int, float)) else float(ev)
            info = dict(getattr(ev, "info", {}) or {})
            if not math.isfinite(f):
                err = f"non-finite fitness ({f})"
            elif abs(f) > getattr(task, "blowup", 1e6):
                err = f"simulation blew up (fitness {f:.3g})"
        except Exception as e:  # noqa: BLE001 - any failure of one simulation is a penalty
            err = f"{type(e).__name__}: {e}"
            info = {"traceback": traceback.format_exc(limit=4)}
            f = float("nan")
        if err is not None:
            f = float(task.penalty)
        out.append({"fitness": f, "wall": time.perf_counter() - t0, "info": _jsonable(info), "error": err})
    return out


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


def dispatch(task, jobs: list, handle: ExecutorHandle, *, done: dict | None = None, on_result=None) -> list:
    """Run jobs [(values, seed)] on the executor; results in job order. `done` maps job index ->
    result already known (from an interrupted run). On Ctrl-C raises _Partial with what finished."""
    from concurrent.futures import FIRST_COMPLETED, wait

    results = dict(done or {})
    todo = [i for i in range(len(jobs)) if i not in results]
    if on_result and results:
        on_result([results[i] for i in sorted(results)])
    if not todo:
        return [results[i] for i in range(len(jobs))]
    # small chunks: a generation waits for its slowest chunk (falls make some runs longer)
    chunk = 1 if handle.workers <= 1 else max(1, math.ceil(len(todo) / (handle.workers * 12)))
    chunks = [todo[i:i + chunk] for i in range(0, len(todo), chunk)]
    futures = {}
    from concurrent.futures import BrokenExecutor
    try:
        for c in chunks:
            fut = handle.executor.submit(run_jobs, task, [jobs[i] for i in c])
            futures[fut] = c
            if fut.done():  # serial executor: report as we go
                _collect(fut, c, results, on_result)
        pending = {f for f in futures if not f.done()}
        while pending:
            finished, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for f in finished:
                _collect(f, futures[f], results, on_result)
    except KeyboardInterrupt:
        _salvage(futures, results, cancel_rest=True)
        raise _Partial(results) from None
    except BrokenExecutor as e:
        _salvage(futures, results)
        raise _Partial(results, f"the executor broke ({type(e).__name__}: {e}); "
                                f"a worker process probably died") from None
    for f, c in futures.items():
        if c[0] not in results:
            _collect(f, c, results, on_result)
    return [results[i] for i in range(len(jobs))]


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


def stats(results: list, penalty: float | None = None) -> dict:
    """Mean, standard error and the walking figures (falls, pitch, flight) over runs."""
    f = np.array([r["fitness"] if r["fitness"] is not None else (penalty if penalty is not None else np.nan)
                  for r in results], dtype=float)
    n = len(f)
    out = {"mean": float(np.mean(f)) if n else float("nan"),
           "stderr": float(np.std(f, ddof=1) / math.sqrt(n)) if n > 1 else 0.0,
           "runs": n, "failed": sum(1 for r in results if r.get("error"))}
    infos = [r.get("info") or {} for r in results]
    if any("fell" in i for i in infos):
        out["falls"] = sum(1 for i in infos if i.get("fell"))
    for key in ("pitch_mean_deg", "pitch_peak_deg", "flight_fraction", "forward_m", "lateral_drift_m"):
        vals = [i[key] for i in infos if isinstance(i.get(key), (int, float))]
        if vals:
            out[key] = float(np.mean(vals))
    return out


def verdict(final: dict, max_fall_rate: float = 0.1) -> str:
    """"ok", or "NOT A RESULT" when the answer fell in more than 1 of every 10 re-evaluation
    runs, rounded to the nearest whole fall (1 of 10 or of 9, 3 of 30 allowed)."""
    falls = final.get("falls")
    if falls is None:
        return "ok"
    runs = int(final.get("runs") or 0)
    allowed = int(runs * max_fall_rate + 0.5)      # 1 of 10 (or 9), 3 of 30
    if falls > allowed:
        return (f"NOT A RESULT: the answer fell in {falls} of {runs} re-evaluation runs "
                f"(at most {allowed} allowed: 1 in 10)")
    return "ok" if falls == 0 else f"ok ({falls} fall(s) in {runs} re-evaluation runs)"


# ---------------------------------------------------------------------------------------------
# The run

@dataclass
class RunResult:
    out: Path | None
    summary: dict
    params: dict
    curve: list = field(default_factory=list)
    interrupted: bool = False


class _Quiet:
    def start(self, **kw): pass
    def advance(self, results): pass
    def generation(self, row): pass
    def message(self, text): pass
    def close(self): pass


def optimize(task, space: ParamSpace, *, algo: str = "cma", budget: int = 1500, popsize: int = 10,
             avg: int = 5, seed: int = 0, executor: ExecutorHandle | None = None, workers: int | None = None,
             out: str | Path | None = None, resume: bool = False, reeval_runs: int = REEVAL_RUNS,
             progress=None, command: str | None = None, meta: dict | None = None,
             write_params=None, sigma0: float = 1.0) -> RunResult:
    """Optimise `space` for `task`. See the module docstring. Raises RunError for a bad set-up
    and Interrupted (after checkpointing) on Ctrl-C."""
    budget, popsize, avg = int(budget), int(popsize), int(avg)
    if popsize < 1 or avg < 1:
        raise RunError("population size and averaging runs must be at least 1")
    if algo == "hc" and popsize < 2:
        raise RunError("hill climbing needs a population of at least 2 (the current point and a neighbour)")
    per_gen = popsize * avg
    generations = budget // per_gen
    if generations < 1:
        raise RunError(f"budget {budget} is smaller than one generation ({popsize} x {avg} = {per_gen} simulations)")
    if len(space) == 0:
        raise RunError("the skill has no parameters to optimise (declare some with PARAM)")
    config = {"task": task.describe(), "algo": algo, "budget": budget, "popsize": popsize, "avg": avg,
              "seed": int(seed), "generations": generations, "params": space.to_list(),
              "reeval_runs": reeval_runs, "format": FORMAT, "sigma0": float(sigma0)}
    rep = progress or _Quiet()
    outdir = Path(out) if out is not None else None
    log = None
    state = None
    if outdir is not None:
        outdir.mkdir(parents=True, exist_ok=True)
        ck = outdir / CHECKPOINT
        if resume:
            if not ck.exists():
                raise RunError(f"{outdir}: no checkpoint to resume ({CHECKPOINT} missing)")
            try:
                with open(ck, "rb") as fh:
                    state = pickle.load(fh)
            except Exception as e:  # noqa: BLE001
                raise RunError(f"{ck}: cannot read the checkpoint ({type(e).__name__}: {e})") from None
            diff = [k for k in config if state["config"].get(k) != config[k]]
            if diff:
                raise RunError(f"{outdir}: the checkpoint belongs to a run with different "
                               f"{', '.join(diff)}; resume with the same options or choose another --out")
        elif ck.exists() or (outdir / "summary.json").exists():
            raise RunError(f"{outdir} already holds a run; pass --resume to continue it or choose another --out")
        if command:
            (outdir / "command.txt").write_text(command + "\n")
        logpath = outdir / "evaluations.jsonl"
        if state is not None:
            with open(logpath, "a+b") as fh:
                fh.truncate(state["log_bytes"])
        else:
            logpath.write_bytes(b"")
        log = open(logpath, "ab")
    if state is None:
        algorithm = make_algorithm(algo, space, popsize, derive_seed(seed, 3), generations, sigma0=sigma0)
        state = {"config": config, "algo": pickle.dumps(algorithm), "gen": 0, "evals": 0, "curve": [],
                 "seed_eval": None, "partial": {}, "wall": 0.0, "failed": 0, "log_bytes": 0, "phase": "seed"}
    algorithm = pickle.loads(state["algo"])

    own = executor is None
    handle = as_handle(executor) if executor is not None else make_executor(workers)
    t_start = time.perf_counter() - state["wall"]
    penalty = float(task.penalty)

    def write_log(records):
        if log is None:
            return
        for r in records:
            log.write((json.dumps(r, allow_nan=False, default=str) + "\n").encode())
        log.flush()
        state["log_bytes"] = log.tell()

    def checkpoint():
        if outdir is None:
            return
        state["wall"] = time.perf_counter() - t_start
        tmp = outdir / (CHECKPOINT + ".tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(state, fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, outdir / CHECKPOINT)

    def record(phase, values, seed_, r, **extra):
        rec = {"phase": phase, **extra, "seed": seed_, "params": values, "fitness": r["fitness"],
               "wall": round(r["wall"], 6)}
        if r.get("error"):
            rec["error"] = r["error"]
        if r.get("info"):
            rec["info"] = {k: v for k, v in r["info"].items() if k != "traceback"}
        return rec

    def warn_failures(results, where):
        for r in results:
            if r.get("error"):
                state["failed"] += 1
                rep.message(f"warning: {where}: {r['error']} -> scored {penalty:g}")
                if r["fitness"] is None:
                    r["fitness"] = penalty

    def evaluate_fixed(phase, values, key0):
        jobs = [(values, derive_seed(seed, key0, i)) for i in range(reeval_runs)]
        done = state["partial"].get(phase, {})
        try:
            res = dispatch(task, jobs, handle, done=done)
        except _Partial as p:
            state["partial"] = {phase: p.done}
            raise
        warn_failures(res, f"{phase} evaluation")
        write_log([record(phase, values, s, r, run=i) for i, ((_, s), r) in enumerate(zip(jobs, res))])
        state["partial"] = {}
        return stats(res, penalty), res

    interrupted = False
    broken = None
    try:
        rep.start(generations=generations, budget=budget, gen=state["gen"], evals=state["evals"],
                  executor=handle.description)
        # 1. the seed, re-evaluated like the answer will be
        if state["seed_eval"] is None:
            seed_values = space.mapping(space.defaults)
            state["seed_eval"], _ = evaluate_fixed("seed", seed_values, 1)
            state["phase"] = "search"
            checkpoint()
            rep.message(f"seed: {_fmt(state['seed_eval'])}")
        # 2. the search
        while state["gen"] < generations:
            g = state["gen"]
            before = state["algo"]
            xs = algorithm.ask()
            if len(xs) != popsize:
                raise RunError(f"algorithm {algo} asked {len(xs)} candidates, expected {popsize}")
            values = [space.mapping(space.clip(space.from_unit(x))) for x in xs]
            jobs = [(values[c], derive_seed(seed, 0, g, c, r)) for c in range(popsize) for r in range(avg)]
            try:
                res = dispatch(task, jobs, handle, done=state["partial"].get("search"), on_result=rep.advance)
            except _Partial as p:
                state["algo"] = before
                state["partial"] = {"search": p.done}
                raise
            warn_failures(res, f"generation {g + 1}")
            per = [res[c * avg:(c + 1) * avg] for c in range(popsize)]
            cand = [stats(p, penalty) for p in per]
            fs = np.array([c["mean"] for c in cand])
            algorithm.tell(xs, fs)
            state["evals"] += len(jobs)
            write_log([record("search", values[c], jobs[c * avg + r][1], per[c][r], gen=g, cand=c, run=r)
                       for c in range(popsize) for r in range(avg)])
            ib = int(np.argmax(fs))
            allr = [r for p in per for r in p]
            s_all = stats(allr, penalty)
            row = {"generation": g + 1, "evaluations": state["evals"],
                   "best": float(fs[ib]), "best_stderr": cand[ib]["stderr"],
                   "mean": float(np.mean(fs)),
                   "mean_stderr": float(np.std(fs, ddof=1) / math.sqrt(len(fs))) if len(fs) > 1 else 0.0,
                   "best_so_far": float(max([fs[ib]] + [r["best"] for r in state["curve"]])),
                   "fall_rate": (s_all["falls"] / s_all["runs"]) if "falls" in s_all else None,
                   "pitch_mean_deg": s_all.get("pitch_mean_deg"), "flight_fraction": s_all.get("flight_fraction"),
                   "failed": s_all["failed"], "wall_seconds": time.perf_counter() - t_start}
            state["curve"].append(row)
            state["gen"] = g + 1
            state["algo"] = pickle.dumps(algorithm)
            state["partial"] = {}
            checkpoint()
            if outdir is not None:      # the learning curve so far, for long runs
                from .outputs import plot_curve, write_curve_csv
                write_curve_csv(outdir, state["curve"])
                if state["gen"] % 5 == 0 and state["gen"] < generations:
                    plot_curve(state["curve"], outdir / "curve.png", title=f"{algo} on {task.name} (seed {seed}, "
                               f"generation {state['gen']} of {generations})", unit=task.unit,
                               seed_fitness=state["seed_eval"])
            rep.generation(row)
        # 3. the answer, re-evaluated over fresh noise
        if state.get("final") is None:       # (a resumed finished run has it already)
            answer = space.mapping(space.clip(space.from_unit(algorithm.answer())))
            state["phase"] = "final"
            final, _ = evaluate_fixed("final", answer, 2)
            state["final"] = final
            state["phase"] = "done"
            checkpoint()
    except _Partial as p:
        interrupted = True
        checkpoint()
        if p.reason:
            broken = p.reason
        rep.message(f"interrupted: checkpoint written to {outdir / CHECKPOINT}" if outdir else "interrupted")
    except KeyboardInterrupt:
        # outside an evaluation batch (between generations): the last checkpoint stands as written
        interrupted = True
        raise Interrupted(None) from None
    finally:
        rep.close()
        if log is not None:
            log.close()
        if own:
            handle.close(cancel=interrupted)

    answer = space.mapping(space.clip(space.from_unit(algorithm.answer())))
    summary = {
        "task": task.name, "algo": algo, "budget": budget, "evaluations": state["evals"],
        "generations": state["gen"], "planned_generations": generations, "popsize": popsize, "avg": avg,
        "seed": int(seed), "sigma0": float(sigma0), "executor": handle.description,
        "seed_fitness": state["seed_eval"], "final": state.get("final"),
        "verdict": verdict(state["final"]) if state.get("final") else "interrupted: no final re-evaluation yet",
        "failed_evaluations": state["failed"], "wall_seconds": time.perf_counter() - t_start,
        "unit": task.unit, "interrupted": interrupted, "answer": "distribution mean" if algo in ("cma", "cem") else "best candidate",
        "params": answer, "task_config": task.describe(),
    }
    if state.get("final"):
        summary["final"] = {**state["final"], **task.extra_summary(state["final"]["mean"])}
    if state.get("seed_eval"):
        summary["seed_fitness"] = {**state["seed_eval"], **task.extra_summary(state["seed_eval"]["mean"])}
    if meta:
        summary.update(meta)
    result = RunResult(outdir, summary, answer, state["curve"], interrupted)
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
    """Mean and standard error of one parameter set over `runs` noisy runs (seed keys (4, run))."""
    own = executor is None
    handle = as_handle(executor) if executor is not None else make_executor(workers)
    try:
        jobs = [(values, derive_seed(seed, 4, i)) for i in range(runs)]
        try:
            res = dispatch(task, jobs, handle)
        except _Partial as p:
            if p.reason:
                raise RunError(p.reason) from None
            raise Interrupted(stats([p.done[i] for i in sorted(p.done)], task.penalty) if p.done else None) from None
        for r in res:
            if r.get("error"):
                print(f"warning: {r['error']} -> scored {task.penalty:g}", file=sys.stderr)
        s = stats(res, task.penalty)
        s.update(task.extra_summary(s["mean"]))
        s["per_run"] = [r["fitness"] for r in res]
        return s
    finally:
        if own:
            handle.close()
