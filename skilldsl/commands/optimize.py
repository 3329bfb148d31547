"""optimize, evaluate, compare-algorithms: the optimisation harness on the command line."""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

DEFAULTS = {"budget": 450, "popsize": 10, "avg": 3}


def _err(msg: str) -> int:
    print(f"skilldsl: {msg}", file=sys.stderr)
    return 2


def _add_task_args(p, params_help="parameter file (TOML or UT tab form): starting values"):
    p.add_argument("skillfile", help="the .skill file holding the skill")
    p.add_argument("--skill", required=True, help="the skill to optimise / evaluate, e.g. WalkFront_S")
    p.add_argument("--task", default="walk_front", help="walk_front | walk_back | walk_side | turn | kick")
    p.add_argument("--params", action="append", default=[], metavar="FILE", help=params_help)
    p.add_argument("--no-noise", action="store_true", help="turn the simulator's noise off")


def _add_exec_args(p):
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores; 1: serial)")
    p.add_argument("--dask", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786 (pip install skilldsl[dask])")
    p.add_argument("--dask-local", type=int, metavar="N", help="start a Dask LocalCluster of N workers")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")


def register(sub):
    p = sub.add_parser("optimize", help="optimise a skill's parameters on a task (CMA-ES or a baseline)",
                       description="Optimise a skill's PARAMs on the simulator; writes a run folder.")
    _add_task_args(p)
    p.add_argument("--algo", default="cma", choices=["cma", "hc", "cem", "ga", "rwg"])
    p.add_argument("--budget", type=int, default=DEFAULTS["budget"],
                   help=f"simulations in the search: generations x popsize x avg (default {DEFAULTS['budget']}; the paper: 15000)")
    p.add_argument("--popsize", type=int, default=DEFAULTS["popsize"], help=f"population size (default {DEFAULTS['popsize']})")
    p.add_argument("--avg", type=int, default=DEFAULTS["avg"], help=f"noisy runs averaged per candidate (default {DEFAULTS['avg']}; the paper: 5 or 10)")
    p.add_argument("--seed", type=int, default=0, help="master seed (default 0)")
    p.add_argument("--sigma0", type=float, default=1.0,
                   help="scale of every initial step size: CMA-ES's sigma in units of each PARAM's SIGMA, the "
                        "baselines' degree steps (default 1: the paper's settings)")
    p.add_argument("--out", help="run folder (default runs/SKILL-TASK-ALGO-sSEED)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint")
    _add_exec_args(p)
    p.set_defaults(func=cmd_optimize)

    e = sub.add_parser("evaluate", help="mean and standard error of a skill's fitness over noisy runs")
    _add_task_args(e, "parameter file (TOML or UT tab form), e.g. a run's best_params.toml")
    e.add_argument("--runs", type=int, default=10)
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--format", choices=["text", "json"], default="text")
    _add_exec_args(e)
    e.set_defaults(func=cmd_evaluate)

    c = sub.add_parser("compare-algorithms", help="the five algorithms at one budget over R repetitions (Figure 3)",
                       description="Runs cma, hc, cem, ga, rwg at an equal budget, R repetitions each, and draws "
                                   "Figure 3(a) (final re-evaluated fitness per algorithm) and 3(c) (learning curves); "
                                   "--configs sweeps CMA-ES over generations x averaging (Figure 3(b)).")
    _add_task_args(c)
    c.add_argument("--budget", type=int, default=600)
    c.add_argument("--reps", type=int, default=2, help="repetitions per algorithm (seeds SEED, SEED+1, ...)")
    c.add_argument("--algos", default="cma,hc,cem,ga,rwg")
    c.add_argument("--popsize", type=int, help="one population size for all (default: the paper's per algorithm, scaled to the budget)")
    c.add_argument("--avg", type=int, help="one averaging count for all")
    c.add_argument("--configs", nargs="?", const="default", metavar="PxA,...",
                   help="sweep CMA-ES over population x averaging pairs at the budget (Figure 3(b)); "
                        "default 30x1,30x2,30x5,30x10,15x5,15x10")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--out", default="runs/compare")
    _add_exec_args(c)
    c.set_defaults(func=cmd_compare)


# ---------------------------------------------------------------------------------------------

def _load_task(args):
    """(task, exit code or None)."""
    from ..diagnostics import Severity, render_all
    from ..lang.paramfile import read_many
    from ..tasks import make_task
    values, diags = read_many(args.params) if args.params else ({}, [])
    if any(d.severity is Severity.ERROR for d in diags):
        print(render_all(diags, color=sys.stderr.isatty()), file=sys.stderr)
        return None, 1
    if not Path(args.skillfile).exists():
        return None, _err(f"{args.skillfile}: no such file")
    task, tdiags = make_task(args.task, args.skillfile, args.skill, params=values, noise=not args.no_noise)
    diags += tdiags
    if diags:
        print(render_all(diags, color=sys.stderr.isatty()), file=sys.stderr)
    if task is None:
        return None, 1
    return task, None


def _executor(args):
    from ..optimize import make_executor
    return make_executor(args.workers, dask=args.dask, dask_local=args.dask_local)


def _fmt_stats(s: dict, unit: str) -> str:
    t = f"{s['mean']:.3f} ± {s['stderr']:.3f} {unit} over {s['runs']} runs"
    if "speed_mps" in s:
        t += f" ({s['speed_mps']:.3f} m/s)"
    if "falls" in s:
        t += f"; fell in {s['falls']} of {s['runs']}"
    if s.get("pitch_mean_deg") is not None:
        t += f"; torso pitch {s['pitch_mean_deg']:.1f}°"
    if s.get("flight_fraction") is not None:
        t += f"; flight {100 * s['flight_fraction']:.0f}% of the time"
    return t


def _command_line(args) -> str:
    parts = ["skilldsl", "optimize", args.skillfile, "--skill", args.skill, "--task", args.task, "--algo", args.algo,
             "--budget", str(args.budget), "--popsize", str(args.popsize), "--avg", str(args.avg),
             "--seed", str(args.seed), "--out", str(args.out)]
    if args.sigma0 != 1.0:
        parts += ["--sigma0", repr(args.sigma0)]
    for p in args.params:
        parts += ["--params", p]
    if args.no_noise:
        parts.append("--no-noise")
    return shlex.join(parts)


def _default_out(base: str) -> Path:
    out = Path(base)
    n = 2
    while out.exists() and ((out / "summary.json").exists() or (out / "checkpoint.pkl").exists()):
        out = Path(f"{base}-{n}")
        n += 1
    return out


def cmd_optimize(args) -> int:
    from ..optimize import Interrupted, RunError, optimize
    from ..optimize.progress import default_progress
    if args.resume and not args.out:
        return _err("--resume needs --out (the run folder to continue)")
    task, code = _load_task(args)
    if task is None:
        return code
    space = task.space()
    args.out = str(Path(args.out) if args.out else _default_out(f"runs/{args.skill}-{args.task}-{args.algo}-s{args.seed}"))
    try:
        handle = _executor(args)
    except (RuntimeError, OSError, ValueError) as e:
        return _err(str(e))
    label = f"{args.algo} on {args.task}: {args.skill}, {len(space)} parameters"
    try:
        with handle:
            res = optimize(task, space, algo=args.algo, budget=args.budget, popsize=args.popsize, avg=args.avg,
                           seed=args.seed, executor=handle, out=args.out, resume=args.resume, sigma0=args.sigma0,
                           progress=default_progress(label, args.quiet), command=_command_line(args))
    except RunError as e:
        return _err(str(e))
    except Interrupted:
        print(f"interrupted; nothing finished is lost. Continue with:\n  {_command_line(args)} --resume",
              file=sys.stderr)
        return 130
    _print_run(res.summary, args.out, task.unit)
    return 0


def _print_run(s, out, unit):
    print(f"seed  : {_fmt_stats(s['seed_fitness'], unit)}")
    print(f"answer: {_fmt_stats(s['final'], unit)}  [{s['answer']}, re-evaluated with fresh noise]")
    print(f"verdict: {s['verdict']}")
    if s["failed_evaluations"]:
        print(f"{s['failed_evaluations']} evaluation(s) failed and were scored as penalties (see evaluations.jsonl)")
    print(f"{s['evaluations']} of {s['budget']} simulations in {s['wall_seconds']:.0f} s; results in {out}/ "
          f"(best_params.toml, best_params.txt, summary.json, curve.png)")


def cmd_evaluate(args) -> int:
    from ..optimize import Interrupted, evaluate
    task, code = _load_task(args)
    if task is None:
        return code
    space = task.space()
    values = space.mapping(space.defaults)
    try:
        handle = _executor(args)
    except (RuntimeError, OSError, ValueError) as e:
        return _err(str(e))
    from ..optimize import RunError
    try:
        with handle:
            s = evaluate(task, values, runs=args.runs, seed=args.seed, executor=handle)
    except RunError as e:
        return _err(str(e))
    except Interrupted:
        print("interrupted", file=sys.stderr)
        return 130
    from ..optimize.harness import verdict
    if args.format == "json":
        print(json.dumps({"task": task.name, "skill": args.skill, "params": values, **s,
                          "verdict": verdict(s)}, indent=2))
    else:
        print(f"{args.skill} on {task.name}: {_fmt_stats(s, task.unit)}")
        print(f"verdict: {verdict(s)}")
    return 0


def cmd_compare(args) -> int:
    from ..optimize import RunError
    from ..optimize.compare import compare_algorithms, parse_configs
    task, code = _load_task(args)
    if task is None:
        return code
    algos = [a.strip() for a in args.algos.split(",") if a.strip()]
    try:
        configs = parse_configs(args.configs, args.budget) if args.configs else None
        handle = _executor(args)
    except (RuntimeError, OSError, ValueError) as e:
        return _err(str(e))
    try:
        with handle:
            res = compare_algorithms(task, task.space(), algos=algos, budget=args.budget, reps=args.reps,
                                     seed=args.seed, out=args.out, executor=handle, popsize=args.popsize,
                                     avg=args.avg, configs=configs, quiet=args.quiet)
    except RunError as e:
        return _err(str(e))
    except KeyboardInterrupt:
        print(f"interrupted; finished runs are kept in {args.out}/ and are reused when you run the same command again",
              file=sys.stderr)
        return 130
    for row in res["algorithms"]:
        print(f"{row['algo']:>4}: {row['mean']:.3f} ± {row['stderr']:.3f} {task.unit} over {row['reps']} repetition(s) "
              f"(popsize {row['popsize']}, avg {row['avg']}); falls in re-evaluation: {row['falls']}")
    for row in res.get("configs", []):
        print(f"cma {row['label']:>10}: {row['mean']:.3f} ± {row['stderr']:.3f}; falls {row['falls']}")
    print(f"figures: {', '.join(res['figures'])}")
    return 0
