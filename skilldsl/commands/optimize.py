"""optimize, evaluate, compare-algorithms: the optimisation harness on the command line."""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

from .argtypes import SEED, positive, whole
from .report import fail, use_color

DEFAULTS = {"budget": 450, "popsize": 10, "avg": 3}
EVAL_TIMEOUT = 60.0          # = skilldsl.optimize.harness.EVAL_TIMEOUT (not imported: numpy stays unloaded for lint)
REEVAL_RUNS = 10             # = skilldsl.optimize.harness.REEVAL_RUNS (likewise)
TASKS_HELP = ("walk_front (default: metres forward in 15 s, the paper's metric) | walk_back | walk_back_stop "
              "(3 s back, then it must stop) | walk_side | walk_front_interleaved (metres forward in "
              "four walks split by stops and turns, 3 m a fall) | "
              "turn (deg/s) | kick (ball metres) | getup (one get-up from a realistic fall: 1 up, 0 not) | time_to_score (with an .agent file: the skill node "
              "optimised inside the agent, fitness minus the seconds to score)")


def _add_task_args(p, params_help="parameter file (TOML or UT tab form): starting values"):
    p.add_argument("skillfile", help="the .skill file holding the skill, or an .agent file (task time_to_score)")
    p.add_argument("--skill", help="the skill to optimise / evaluate, e.g. WalkFront_S "
                                    "(with an agent: the skill node); required unless --behaviour")
    p.add_argument("--behaviour", "--behavior", action="store_true",
                   help="with an agent: optimise its behaviour's thresholds (the paper's A5) instead of a skill")
    p.add_argument("--thresholds", metavar="NAMES", default="",
                   help="with an agent and --skill: also these thresholds of its behaviour (comma-separated, "
                        "e.g. settle_s,step_settle_s), optimised together with the skill; with --behaviour: "
                        "only these thresholds, the others keep the agent's values")
    p.add_argument("--task", default="walk_front", help=TASKS_HELP)
    p.add_argument("--params", action="append", default=[], metavar="FILE", help=params_help)
    p.add_argument("--no-noise", action="store_true", help="turn the simulator's noise off")
    p.add_argument("--robot", metavar="FILE.toml",
                   help="a robot profile of your own (laid out as library/robots/nao.toml, e.g. with another "
                        "servo) to run the skill task on instead of the library's Nao")
    p.add_argument("--fall-cost", type=positive(allow_zero=True), default=0.0, metavar="M",
                   help="walk_front / walk_back: metres a run that falls loses besides the time its get-up "
                        "takes (default 0, the paper's metric); walk_front_interleaved: metres each fall loses "
                        "(default 3)")


def _add_exec_args(p):
    p.add_argument("--workers", type=whole(1), default=None, help="worker processes (default: all cores; 1: serial)")
    p.add_argument("--dask", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786 (pip install skilldsl[dask])")
    p.add_argument("--dask-local", type=whole(1), metavar="N", help="start a Dask LocalCluster of N workers")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")


def register(sub):
    p = sub.add_parser("optimize", help="optimise a skill's parameters on a task (CMA-ES or a baseline)",
                       description="Optimise a skill's PARAMs on the simulator; writes a run folder.")
    _add_task_args(p)
    p.add_argument("--algo", default="cma", choices=["cma", "hc", "cem", "ga", "rwg"],
                   help="cma: CMA-ES (default); the paper's baselines: hc hill climbing, cem cross-entropy, "
                        "ga genetic algorithm, rwg random weight guessing")
    p.add_argument("--budget", type=whole(1), default=DEFAULTS["budget"],
                   help=f"simulations in the search: generations x popsize x avg (default {DEFAULTS['budget']}; the paper: 15000)")
    p.add_argument("--popsize", type=whole(1), default=DEFAULTS["popsize"],
                   help=f"population size (default {DEFAULTS['popsize']}; CMA-ES and hc need at least 2)")
    p.add_argument("--avg", type=whole(1), default=DEFAULTS["avg"], help=f"noisy runs averaged per candidate (default {DEFAULTS['avg']}; the paper: 5 or 10)")
    p.add_argument("--seed", type=SEED, default=0, help="master seed, a whole number >= 0 (default 0)")
    p.add_argument("--sigma0", type=positive(), default=1.0,
                   help="scale of every initial step size: CMA-ES's sigma in units of each PARAM's SIGMA, the "
                        "baselines' degree steps (default 1: the paper's settings)")
    p.add_argument("--finalists", type=whole(0), default=0, metavar="K",
                   help="before the final re-evaluation, re-evaluate the algorithm's answer, the search's K best "
                        "candidates and the seed on the same --reeval seeds and keep the best that falls in at "
                        "most 1 of 10 (default 0: the algorithm's answer, as the paper)")
    p.add_argument("--finalist-margin", type=positive(allow_zero=True), default=0.0, metavar="Z",
                   help="with --finalists: keep the algorithm's answer unless a finalist beats it by more than Z "
                        "standard errors of the paired difference on the selection trials (default 0: the best "
                        "mean)")
    p.add_argument("--common-seeds", action="store_true",
                   help="every candidate of a generation runs the same --avg trials (common random numbers; each "
                        "generation new ones), so the search ranks them on the same noise; the seed runs on each "
                        "generation's trials too, for a learning curve paired against it")
    p.add_argument("--no-seed-reference", dest="seed_reference", action="store_false",
                   help="with --common-seeds: do not run the seed on each generation's trials (saves 1 in "
                        "--popsize simulations; curve.csv then has no columns against the seed)")
    p.add_argument("--reeval", type=whole(1), default=REEVAL_RUNS, metavar="N",
                   help=f"noisy runs re-evaluating the seed, each finalist and the answer (default {REEVAL_RUNS})")
    p.add_argument("--out", help="run folder (default runs/SKILL-TASK-ALGO-sSEED)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint")
    p.add_argument("--cap", type=positive(), default=None, metavar="SECONDS",
                   help="time_to_score: a trial's cap (default 300 s, the paper's; shorter for quick runs)")
    p.add_argument("--out-agent", metavar="FILE.agent",
                   help="with an agent: write the answer as the node's parameter file (beside FILE, "
                        "NODE_params.toml) and a copy of the agent that uses it (FILE), ready for the next step")
    p.add_argument("--eval-timeout", type=positive(allow_zero=True), default=EVAL_TIMEOUT, metavar="S",
                   help=f"wall seconds one simulation may take before it is stopped and scored the task's "
                        f"penalty (default {EVAL_TIMEOUT:g}; 0: no limit)")
    _add_exec_args(p)
    p.set_defaults(func=cmd_optimize)

    e = sub.add_parser("evaluate", help="mean and standard error of a skill's fitness over noisy runs")
    _add_task_args(e, "parameter file (TOML or UT tab form), e.g. a run's best_params.toml")
    e.add_argument("--runs", type=whole(1), default=10, help="noisy runs to average (default 10)")
    e.add_argument("--seed", type=SEED, default=0,
                   help="master seed of the runs' noise, a whole number >= 0 (default 0)")
    e.add_argument("--format", choices=["text", "json"], default="text", help="text (default) or json")
    _add_exec_args(e)
    e.set_defaults(func=cmd_evaluate)

    c = sub.add_parser("compare-algorithms", help="the five algorithms at one budget over R repetitions (Figure 3)",
                       description="Runs cma, hc, cem, ga, rwg at an equal budget, R repetitions each, and draws "
                                   "Figure 3(a) (final re-evaluated fitness per algorithm) and 3(c) (learning curves); "
                                   "--configs sweeps CMA-ES over generations x averaging (Figure 3(b)).")
    _add_task_args(c)
    c.add_argument("--budget", type=whole(1), default=600, help="simulations per run (default 600; the paper: 15000)")
    c.add_argument("--reps", type=whole(1), default=2, help="repetitions per algorithm (seeds SEED, SEED+1, ...; default 2)")
    c.add_argument("--algos", default="cma,hc,cem,ga,rwg",
                   help="comma-separated algorithms to compare (default cma,hc,cem,ga,rwg); rows of others "
                        "already in OUT are kept")
    c.add_argument("--popsize", type=whole(1), help="one population size for all (default: the paper's per algorithm, scaled to the budget)")
    c.add_argument("--avg", type=whole(1), help="one averaging count for all")
    c.add_argument("--configs", nargs="?", const="default", metavar="PxA,...",
                   help="sweep CMA-ES over population x averaging pairs at the budget (Figure 3(b)); "
                        "default 30x1,30x2,30x5,30x10,15x5,15x10")
    c.add_argument("--seed", type=SEED, default=0, help="master seed of the first repetition (default 0)")
    c.add_argument("--out", default="runs/compare", help="folder of the runs, figures and results.json "
                                                         "(default runs/compare; a rerun adds to it)")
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
        print(render_all(diags, color=use_color(sys.stderr)), file=sys.stderr)
        return None, 1
    if not Path(args.skillfile).exists():
        return None, fail(f"{args.skillfile}: no such file")
    is_agent = Path(args.skillfile).suffix.lower() == ".agent"
    if getattr(args, "behaviour", False):
        if not is_agent:
            return None, fail("--behaviour needs an .agent file (the behaviour it names is optimised)")
        if args.skill:
            return None, fail("give --skill or --behaviour, not both")
        from ..tasks.score import TimeToScore
        args.skill = TimeToScore.BEHAVIOUR
    if not args.skill:
        return None, fail("--skill is required (the skill to optimise)" + (" or --behaviour" if is_agent else ""))
    thresholds = _thresholds(args)
    if thresholds and not is_agent:
        return None, fail("--thresholds needs an .agent file (they are its behaviour's)")
    if getattr(args, "cap", None) is not None and not is_agent:
        return None, fail("--cap applies to an agent's time_to_score only")
    if args.fall_cost:
        from ..tasks.skills import TASKS
        takes = [n for n, c in TASKS.items() if c.fall_cost_option]
        if is_agent or args.task not in takes:
            return None, fail(f"--fall-cost applies to the {', '.join(takes[:-1])} and {takes[-1]} tasks only "
                              "(walk_back_stop, walk_side and turn have their own fall cost; time_to_score pays "
                              "falls in time)")
    if getattr(args, "robot", None) and is_agent:
        return None, fail("--robot applies to a skill's own task; time_to_score runs the library's Nao")
    if is_agent or args.task == "time_to_score":
        if not is_agent:
            return None, fail(f"--task time_to_score needs an .agent file, not {args.skillfile}")
        if args.task == "walk_front":        # the default: an agent's task is time to score
            args.task = "time_to_score"
        if args.task != "time_to_score":
            return None, fail(f"an agent is optimised under --task time_to_score, not {args.task}")
        if args.params:
            return None, fail("--params does not apply to an agent: the node's values come from its WITH file")
        if args.no_noise:
            return None, fail("time_to_score runs with noise on (the paper's protocol)")
        from .sim import mujoco_problem
        why = mujoco_problem()
        if why:
            return None, fail(why)
        from ..tasks.score import TimeToScore
        cap = getattr(args, "cap", None)
        task, tdiags = TimeToScore.load(args.skillfile, args.skill, **({"cap_s": cap} if cap else {}),
                                        **({"thresholds": thresholds} if thresholds else {}))
        if tdiags:
            print(render_all(tdiags, color=use_color(sys.stderr)), file=sys.stderr)
        return (task, None) if task is not None else (None, 2)
    from .sim import mujoco_problem
    why = mujoco_problem()          # (every simulation would fail: say why once, before any runs)
    if why:
        return None, fail(why)
    task, tdiags = make_task(args.task, args.skillfile, args.skill, params=values, noise=not args.no_noise,
                             **({"fall_cost": float(args.fall_cost)} if args.fall_cost else {}),
                             **({"robot_file": args.robot} if getattr(args, "robot", None) else {}))
    diags += tdiags
    if task is not None and args.params:
        diags += _unused_params(args, task)
    if diags:
        print(render_all(diags, color=use_color(sys.stderr)), file=sys.stderr)
    if task is None:
        return None, 1
    return task, None


def _unused_params(args, task) -> list:
    """P020 warnings (as lint gives them) for parameter-file names that no skill of the file
    declares, one per file, so a file meant for another skill is not ignored without a word."""
    from ..lang import load_file
    from ..lang.paramfile import read_params, unknown_names
    known = list(load_file(args.skillfile).params.names)
    out = []
    for f in args.params:
        values, _ = read_params(f)
        unused = unknown_names(values, known, str(f))
        if unused and len(unused) == len(values):
            from ..diagnostics import warning
            out.append(warning("P021", f"none of the {len(values)} parameter(s) in {f} belongs to {args.skillfile}: "
                                       f"is it a file for another skill? (the skill runs with its own defaults)"))
        out += unused
    return out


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
    what = ["--behaviour"] if getattr(args, "behaviour", False) else ["--skill", args.skill]
    if getattr(args, "thresholds", ""):
        what += ["--thresholds", args.thresholds]
    parts = ["skilldsl", "optimize", args.skillfile, *what, "--task", args.task, "--algo", args.algo,
             "--budget", str(args.budget), "--popsize", str(args.popsize), "--avg", str(args.avg),
             "--seed", str(args.seed), "--out", str(args.out)]
    if getattr(args, "cap", None):
        parts += ["--cap", repr(args.cap)]
    if getattr(args, "out_agent", None):
        parts += ["--out-agent", str(args.out_agent)]
    if args.sigma0 != 1.0:
        parts += ["--sigma0", repr(args.sigma0)]
    if getattr(args, "finalists", 0):
        parts += ["--finalists", str(args.finalists)]
    if getattr(args, "finalist_margin", 0.0):
        parts += ["--finalist-margin", repr(args.finalist_margin)]
    if getattr(args, "common_seeds", False):
        parts += ["--common-seeds"]
    if not getattr(args, "seed_reference", True):
        parts += ["--no-seed-reference"]
    if getattr(args, "reeval", REEVAL_RUNS) != REEVAL_RUNS:
        parts += ["--reeval", str(args.reeval)]
    if args.eval_timeout != EVAL_TIMEOUT:
        parts += ["--eval-timeout", repr(args.eval_timeout)]
    for p in args.params:
        parts += ["--params", p]
    if args.no_noise:
        parts.append("--no-noise")
    if getattr(args, "robot", None):
        parts += ["--robot", args.robot]
    if args.fall_cost:
        parts += ["--fall-cost", f"{args.fall_cost:g}"]
    return shlex.join(parts)


def _default_out(base: str) -> Path:
    out = Path(base)
    n = 2
    while out.exists() and (not out.is_dir() or any(out.iterdir())):       # a run goes only into an empty folder
        out = Path(f"{base}-{n}")
        n += 1
    return out


def cmd_optimize(args) -> int:
    from ..optimize import Interrupted, RunError, optimize
    from ..optimize.progress import default_progress
    if args.resume and not args.out:
        return fail("--resume needs --out (the run folder to continue)")
    task, code = _load_task(args)
    if task is None:
        return code
    space = task.space()
    args.out = str(Path(args.out) if args.out else _default_out(f"runs/{args.skill}-{args.task}-{args.algo}-s{args.seed}"))
    from ..files import same_file
    from ..optimize.harness import _OWN_FILES
    for p in [args.skillfile, *(args.params or ())]:     # the run's files must not be its inputs (issue 12)
        if any(same_file(Path(args.out) / n, p) for n in _OWN_FILES):
            return fail(f"{p} is one of the files the run writes in {args.out}: refusing to overwrite it; "
                        "copy it elsewhere first")
    if getattr(args, "out_agent", None):      # refused now, not after the run (issue 12: nothing lost)
        from ..files import OutputRefused
        from ..graph.decouple import check_out_agent
        behaviour = args.skill == "behaviour"
        try:
            check_out_agent(args.skillfile, args.out_agent, node=None if behaviour else args.skill,
                            behaviour=behaviour or bool(_thresholds(args)))
        except (OSError, ValueError, OutputRefused) as e:
            return fail(f"--out-agent {args.out_agent}: {e}")
    try:
        handle = _executor(args)
    except (RuntimeError, OSError, ValueError) as e:
        return fail(str(e))
    label = f"{args.algo} on {args.task}: {args.skill}, {len(space)} parameters"
    tied = getattr(task, "tied", ())
    if tied:
        print(f"{args.skill}'s values also go into {', '.join(tied)}: "
              f"{'they read' if len(tied) > 1 else 'it reads'} the same parameter file")
    try:
        with handle:
            res = optimize(task, space, algo=args.algo, budget=args.budget, popsize=args.popsize, avg=args.avg,
                           seed=args.seed, executor=handle, out=args.out, resume=args.resume, sigma0=args.sigma0,
                           eval_timeout=args.eval_timeout, finalists=args.finalists, reeval_runs=args.reeval,
                           common_seeds=args.common_seeds, finalist_margin=args.finalist_margin,
                           seed_reference=None if args.seed_reference else False,
                           progress=default_progress(label, args.quiet), command=_command_line(args))
    except RunError as e:
        return fail(str(e))
    except Interrupted:
        print(f"interrupted; nothing finished is lost. Continue with:\n  {_command_line(args)} --resume",
              file=sys.stderr)
        return 130
    _print_run(res.summary, args.out, task.unit)
    if getattr(args, "out_agent", None):
        return _write_agent(args, res.summary)
    return 0


def _write_agent(args, summary) -> int:
    """The answer as the node's parameter file and a copy of the agent whose node uses it."""
    from ..files import OutputRefused
    from ..graph.decouple import with_behaviour, with_params
    thresholds = _thresholds(args)
    comment = _agent_comment(args, summary)
    try:
        if args.skill == "behaviour":
            values, origin = summary["params"], None
            if thresholds:        # the answer holds those thresholds; the file holds all of them
                from ..tasks.score import _scoring
                values = {**_scoring(args.skillfile, False)[2].spec.values, **values}
                origin = f"{', '.join(thresholds)} optimised, the others from agent {Path(args.skillfile).stem}"
            agent_path, params_path = with_behaviour(args.skillfile, values, args.out_agent, comment=comment,
                                                     origin=origin)
        elif thresholds:
            return _write_agent_with_thresholds(args, summary, thresholds, comment)
        else:
            agent_path, params_path = with_params(args.skillfile, args.skill, summary["params"], args.out_agent,
                                                  comment=comment)
    except (OSError, ValueError, OutputRefused) as e:
        return fail(str(e))
    what = "behaviour" if args.skill == "behaviour" else args.skill
    print(f"agent : {agent_path} (its {what} reads {params_path})")
    return 0


def _agent_comment(args, summary) -> str:
    """The new agent's leading comment: where it comes from (the source agent's own comment
    described the source, not this answer)."""
    what = "its behaviour's thresholds" if args.skill == "behaviour" else args.skill
    thresholds = _thresholds(args)
    if thresholds:
        what = (f"its behaviour's thresholds {', '.join(thresholds)}" if args.skill == "behaviour"
                else what + f" and the thresholds {', '.join(thresholds)}")
    fin = summary.get("final") or {}
    lines = [f"Agent {Path(args.out_agent).stem}: {args.skillfile} with {what} optimised inside it under time to score:",
             f"  {_command_line(args)}"]
    if fin.get("mean") is not None:
        lines.append(f"The answer's re-evaluation: fitness {fin['mean']:.4g} +- {fin.get('stderr') or 0.0:.2g} "
                     f"over {fin.get('runs', '?')} trials (minus the seconds to score). Verdict: {summary.get('verdict', '?')}")
    return "\n".join(lines)


def _thresholds(args) -> tuple[str, ...]:
    """The behaviour thresholds `--thresholds a,b` names (none without the option)."""
    return tuple(t.strip() for t in (getattr(args, "thresholds", "") or "").split(",") if t.strip())


def _write_agent_with_thresholds(args, summary, thresholds, comment=None) -> int:
    """A skill optimised with some thresholds: the node's parameter file, a behaviour file (the
    agent's own thresholds with the new values) and the agent reading both
    (decouple.with_params_and_behaviour)."""
    from ..files import OutputRefused
    from ..graph.decouple import with_params_and_behaviour
    from ..tasks.score import _scoring
    out = Path(args.out_agent)
    vals = summary["params"]
    own = {k: v for k, v in vals.items() if k not in thresholds}
    thr = {**_scoring(args.skillfile, False)[2].spec.values, **{k: vals[k] for k in thresholds if k in vals}}
    try:
        agent_path, params_path, behaviour_path = with_params_and_behaviour(
            args.skillfile, args.skill, own, thr, out,
            note=f"{args.skill}'s own values under agent {out.stem} (from agent {args.skillfile})",
            origin=f"with {args.skill}: {', '.join(thresholds)}, from {args.skillfile}", comment=comment)
    except (OSError, ValueError, OutputRefused) as e:
        return fail(str(e))
    print(f"agent : {agent_path} (its {args.skill} reads {params_path}, its behaviour {behaviour_path})")
    return 0


def _print_runs(s: dict, unit: str, what: str) -> None:
    """One line per re-evaluation run: fitness, fall, and where the task measures them the
    sideways displacement, drift and heading change (a get-up or a kick has none of them)."""
    rows = s.get("per_run_gait")
    if not rows:
        return
    limit = s.get("heading_limit_deg")
    num = lambda v, f: format(v, f) if isinstance(v, (int, float)) else "-"  # noqa: E731
    cols = [(k, head, f, u) for k, head, f, u in (("lateral_m", "sideways", "+7.2f", " m"),
                                                  ("lateral_drift_m", "drift", "5.2f", " m"),
                                                  ("turn_deg", "heading", "+7.1f", "°"))
            if any(isinstance(r.get(k), (int, float)) for r in rows)]
    print(f"{what} runs" + (f" (a heading change beyond ±{limit:g}° veers):" if limit else ":"))
    print(f"  {'run':>3}  {'fitness':>9}  {'fell':>4}" + "".join(f"  {h:>{len(num(0.0, f)) + len(u)}}"
                                                          for _, h, f, u in cols))
    for i, r in enumerate(rows, 1):
        t = r.get("turn_deg")
        flag = "  veers" if limit and isinstance(t, (int, float)) and abs(t) > limit else ""
        fell = "-" if r.get("fell") is None else ("yes" if r["fell"] else "no")
        print(f"  {i:>3}  {num(r['fitness'], '9.3f')}  {fell:>4}"
              + "".join(f"  {num(r.get(k), f):>{len(num(0.0, f))}}{u}" for k, _, f, u in cols) + flag)


def tied_note(s: dict) -> str:
    """The line saying that some generations of a common-seeds run told the search nothing."""
    t, g = int(s["tied_generations"]), int(s.get("generations") or 0)
    return (f"{t} of {g} generation(s) tied: every candidate scored the same on the generation's common "
            f"trials, so the search could rank nothing there (the values searched did not change those "
            f"trials: a skill the agent did not play in them)")


def trial_share_note(s: dict) -> str:
    """The line saying how much of a run the common trials share between candidates."""
    x = float(s["trial_share"])
    what = ("the candidates' runs on one trial are nearly as different as on different trials: common seeds "
            "cancel little of the noise here" if x < 0.2 else
            "the trial decides most of a run: common seeds cancel most of the noise between candidates" if x > 0.5
            else "common seeds cancel part of the noise between candidates")
    return f"common trials: the trial's share of a run's variance {x:.2f} (0 to 1): {what}"


def _print_run(s, out, unit):
    print(f"seed  : {_fmt_stats(s['seed_fitness'], unit)}")
    for i, r in enumerate(s.get("selection") or [], 1):
        print(f"finalist {i}: {_fmt_stats(r, unit)}  [{r['label']}{'' if r['ok'] else ', falls or veers too often'}]"
              + ("  <- chosen" if r.get("chosen") else ""))
    print(f"answer: {_fmt_stats(s['final'], unit)}  [{s['answer']}, re-evaluated with fresh noise]")
    d = s.get("answer_minus_seed")
    if d:
        print(f"answer minus seed: {d['mean']:+.4g} ± {d['stderr']:.2g} {unit}".rstrip()
              + (f" (paired over the same {d['runs']} runs)" if d.get("paired") else " (unpaired: the two saw different noise)"))
    _print_runs(s["final"], unit, "the answer's re-evaluation")
    print(f"verdict: {s['verdict']}")
    if s.get("tied_generations"):
        print(tied_note(s))
    if s.get("trial_share") is not None:
        print(trial_share_note(s))
    if s.get("better_than_seed") is False:
        print(f"best_params.toml/.txt hold the answer anyway, marked NOT BETTER THAN THE SEED: keep the seed")
    if s["failed_evaluations"]:
        print(f"{s['failed_evaluations']} evaluation(s) failed and were scored as penalties (see evaluations.jsonl)"
              + (f"; {s['timed_out_evaluations']} ran past the {s['eval_timeout_s']:g} s limit"
                 if s.get("timed_out_evaluations") else ""))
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
        return fail(str(e))
    from ..optimize import RunError
    try:
        with handle:
            s = evaluate(task, values, runs=args.runs, seed=args.seed, executor=handle)
    except RunError as e:
        return fail(str(e))
    except Interrupted:
        print("interrupted", file=sys.stderr)
        return 130
    from ..optimize.harness import verdict
    from ..optimize.outputs import _clean
    if args.format == "json":       # strict JSON: a non-finite number is null
        print(json.dumps(_clean({"task": task.name, "skill": args.skill, "params": values, **s,
                                 "verdict": verdict(s)}), indent=2, allow_nan=False))
    else:
        robot = f" (robot {args.robot})" if getattr(args, "robot", None) else ""
        print(f"{args.skill} on {task.name}{robot}: {_fmt_stats(s, task.unit)}")
        _print_runs(s, task.unit, f"{args.skill}'s")
        print(f"verdict: {verdict(s)}")
    return 0


def cmd_compare(args) -> int:
    from ..optimize import Interrupted, RunError
    from ..optimize.compare import compare_algorithms, parse_configs
    task, code = _load_task(args)
    if task is None:
        return code
    algos = [a.strip() for a in args.algos.split(",") if a.strip()]
    skipped: list = []
    try:
        configs = parse_configs(args.configs, args.budget, skipped) if args.configs else None
    except ValueError as e:
        return fail(str(e))
    for p, a in skipped:
        print(f"skilldsl: warning: --configs {p}x{a} skipped: one generation needs {p * a} simulations, more "
              f"than the budget {args.budget}", file=sys.stderr)
    try:
        handle = _executor(args)
    except (RuntimeError, OSError, ValueError) as e:
        return fail(str(e))
    try:
        with handle:
            res = compare_algorithms(task, task.space(), algos=algos, budget=args.budget, reps=args.reps,
                                     seed=args.seed, out=args.out, executor=handle, popsize=args.popsize,
                                     avg=args.avg, configs=configs, quiet=args.quiet)
    except RunError as e:
        return fail(str(e))
    except (KeyboardInterrupt, Interrupted):       # the harness turns Ctrl-C / SIGTERM into Interrupted
        print(f"interrupted; finished runs are kept in {args.out}/ and are reused when you run the same command "
              f"again (the interrupted one resumes from its checkpoint)", file=sys.stderr)
        return 130
    for row in res["algorithms"]:
        print(f"{row['algo']:>4}: {row['mean']:.3f} ± {row['stderr']:.3f} {task.unit} over {row['reps']} repetition(s) "
              f"(popsize {row['popsize']}, avg {row['avg']}); falls in re-evaluation: {row['falls']}")
    for row in res.get("configs", []):
        print(f"cma {row['label']:>10}: {row['mean']:.3f} ± {row['stderr']:.3f}; falls {row['falls']}")
    print(f"figures: {', '.join(res['figures'])}")
    return 0
