"""Time-to-score throughput: trials per second and simulated seconds per wall second. Prints
figures; not a test.

    python benchmarks/bench_score.py [--trials 6] [--cap 300] [--agent library/agents/A0.agent]

Runs K trials of the agent (seeds 0..K-1, the command's own score_trial) serially and on a
process pool of 2 workers, each after a warm-up that builds every worker's world, and next to
them the walk_front evaluation (a 15 s walk, as `skilldsl optimize` runs it; see
bench_optimize.py) in simulated seconds per wall second, serially: a time-to-score trial runs the
skill machine and the behaviour at every decision point, so its rate per simulated second is
what to compare.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def _trials(agent: str, seeds, workers: int, cap: float):
    from concurrent.futures import wait

    from skilldsl.optimize import make_executor
    from skilldsl.tasks.score import score_trial
    with make_executor(workers) as h:
        warm = [h.executor.submit(score_trial, agent, 10_000 + i, cap_s=min(cap, 5.0)) for i in range(max(1, workers))]
        wait(warm)
        t0 = time.perf_counter()
        futs = [h.executor.submit(score_trial, agent, s, cap_s=cap) for s in seeds]
        res = [f.result() for f in futs]
        dt = time.perf_counter() - t0
    return res, dt


def _walk_front(evals: int):
    """(simulated seconds per evaluation, wall seconds per evaluation) of walk_front, serially."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_optimize import _steps_per_eval, _task
    task = _task()
    space = task.space()
    values = space.mapping(space.defaults)
    steps, sim = _steps_per_eval(task, space)        # also the warm-up
    t0 = time.perf_counter()
    for i in range(evals):
        task.evaluate(values, 1 + i)
    dt = (time.perf_counter() - t0) / evals
    return steps * sim.timestep, dt


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=6, help="trials per executor (default 6)")
    ap.add_argument("--cap", type=float, default=300.0, help="the trials' cap in seconds (default 300)")
    ap.add_argument("--agent", default=None, help="the agent (default the library's A0)")
    ap.add_argument("--walk-evals", type=int, default=10, help="walk_front evaluations timed (default 10)")
    a = ap.parse_args()
    from skilldsl.resources import library_path
    agent = str(Path(a.agent).resolve()) if a.agent else str(library_path("agents", "A0.agent"))
    seeds = list(range(a.trials))
    rows = {}
    for w in (1, 2):
        res, dt = _trials(agent, seeds, w, a.cap)
        sim = sum(r.sim_seconds for r in res)
        goals = sum(r.scored for r in res)
        mean = sum(r.time_s for r in res) / len(res)
        rows[w] = sim / dt
        print(f"score  {w} worker(s): {len(res)} trials in {dt:6.2f} s = {len(res) / dt:5.2f} trials/s, "
              f"{sim:7.1f} s simulated = {sim / dt:6.1f} simulated s per wall s "
              f"({goals} goals, mean {mean:.1f} s, {sum(r.falls for r in res)} falls)")
    if [r.time_s for r in _trials(agent, seeds[:2], 1, a.cap)[0]] != \
            [r.time_s for r in _trials(agent, seeds[:2], 2, a.cap)[0]]:
        print("WARNING: the same seeds gave other times on 1 and 2 workers")
    per_eval_sim, per_eval_wall = _walk_front(a.walk_evals)
    walk = per_eval_sim / per_eval_wall
    print(f"walk_front 1 worker: {1 / per_eval_wall:5.2f} evaluations/s of {per_eval_sim:.2f} s simulated = "
          f"{walk:6.1f} simulated s per wall s")
    print(f"ratio score / walk_front per simulated second, 1 worker: {rows[1] / walk:.2f}  "
          f"(1.0: the machine and behaviour cost nothing)")


if __name__ == "__main__":
    main()
