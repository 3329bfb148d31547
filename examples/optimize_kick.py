"""Optimise a skill through skilldsl's Python API: the library's Kick_L, on the kick task.

    python examples/optimize_kick.py                       # a tiny run: ~15 simulations, seconds
    python examples/optimize_kick.py --budget 450 --workers 2 --out runs/kick-demo

The same as `skilldsl optimize library/skills/kick.skill --skill Kick_L --task kick`, from
Python. The `if __name__ == "__main__":` guard is needed whenever evaluations run in worker
processes (--workers 2 or more): each worker imports this file again, and without the guard
it would start an optimisation of its own (Python's multiprocessing "spawn" rule).
"""

from __future__ import annotations

import argparse

from skilldsl.optimize import make_executor, optimize
from skilldsl.resources import library_path
from skilldsl.tasks import make_task


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=8, help="simulations in the search (default 8)")
    ap.add_argument("--popsize", type=int, default=4, help="candidates per generation (default 4)")
    ap.add_argument("--avg", type=int, default=1, help="noisy runs averaged per candidate (default 1)")
    ap.add_argument("--reeval", type=int, default=2, help="re-evaluation runs of the seed and the answer (default 2)")
    ap.add_argument("--workers", type=int, default=1, help="worker processes (default 1: serial)")
    ap.add_argument("--out", default=None, help="a run folder to write (default: none)")
    args = ap.parse_args(argv)

    task, diags = make_task("kick", library_path("skills", "kick.skill"), "Kick_L")
    for d in diags:
        print(d.render())
    space = task.space()                       # the skill's PARAMs; defaults = the seed
    print(f"{len(space)} parameters: {', '.join(space.names)}")
    with make_executor(args.workers) as ex:
        res = optimize(task, space, algo="cma", budget=args.budget, popsize=args.popsize, avg=args.avg,
                       seed=0, executor=ex, out=args.out, reeval_runs=args.reeval)
    seed, final = res.summary["seed_fitness"], res.summary["final"]
    print(f"seed {seed['mean']:.3f}, answer {final['mean']:.3f} ({task.unit}; {final['runs']} runs)")
    print("answer:", {k: round(v, 3) for k, v in res.params.items()})
    return res.summary


if __name__ == "__main__":
    main()
