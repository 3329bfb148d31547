"""progression: the paper's A0 -> A5 sequence (its Table 3) in one command.

    skilldsl progression [--from library/agents/A0.agent] --out DIR [--budget N] [--popsize P]
                         [--avg A] [--seed S] [--cap S] [--reeval R] [--workers W] [--quick]
                         [--resume] [--steps A1,A2,...] [--role-thresholds] [--common-seeds] [-q]

`--from AGENT --steps A3,A4,A5` (any later first step) begins the progression there: AGENT, copied
into DIR as A2.agent with every file it reads (decouple.frozen_copy), stands for the step before,
and progression.json records it under "given".

Each step is an ordinary optimisation run folder under DIR (DIR/A1-WalkFront_S/, ...: the
checkpoint, evaluations.jsonl, curve and summary of `skilldsl optimize`), followed by the agent
it makes, written into DIR:

- A1: WalkFront_S optimised under time-to-score in --from (A0)                   -> A1.agent
- A2: WalkFront_F decoupled from A1's WalkFront_S (A2_start.agent, its starting values in
      walk_front_f_start.toml, its behaviour file behaviour_a2.toml with the role
      walk_front_fast = "WalkFront_F"), then optimised with WalkFront_S fixed     -> A2.agent
- A3: the behaviour given walk_back = "WalkBack_S" (A3_start.agent, behaviour_a3.toml), then
      WalkBack_S optimised                                                       -> A3.agent
- A4: WalkBack_F decoupled from WalkBack_S (A4_start.agent; the role walk_back_fast where the
      behaviour has one), then optimised                                         -> A4.agent
- A5: the behaviour's thresholds optimised (behaviour_a5.toml)                   -> A5.agent

With --role-thresholds, A2-A4 optimise their node together with the thresholds that decide when
its role plays (Step.thresholds); the start then reads behaviour_ak_start.toml, the step's agent
behaviour_ak.toml. A threshold that is 0 there, a use of the role switched off (A2's
dribble_fast_dist: the dribble with the fast walk), starts at Step.starts' value.

DIR/progression.json (written atomically after each step) records the options and, per step,
its agent, budget, wall time and the answer's re-evaluated time to score (mean, standard
error, goals, caps, falls) read from the step's own re-evaluation. `--resume` skips finished
steps and continues a half-finished one from its checkpoint (optimize's own resume).
"""

from __future__ import annotations

import json
import math
import os
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .argtypes import SEED, positive, whole
from .report import fail, use_color

STATE = "progression.json"
DEFAULTS = {"budget": 450, "popsize": 10, "avg": 3, "cap": 300.0, "reeval": 10}
QUICK = {"budget": 8, "popsize": 4, "avg": 1, "cap": 60.0, "reeval": 3}
SETTINGS = ("from", "budget", "popsize", "avg", "seed", "cap_s", "reeval_runs", "sigma0", "finalists",
            "common_seeds", "finalist_margin")   # what --resume must find unchanged
SETTING_DEFAULTS = {"sigma0": 1.0, "finalists": 0, "common_seeds": False, "finalist_margin": 0.0}   # a record written before the setting existed ran with this


@dataclass(frozen=True)
class Step:
    name: str                     # the agent the step makes: A1 ... A5
    node: str                     # the skill node optimised, or "behaviour"
    decouple_from: str | None = None
    role: str | None = None       # the behaviour role the step gives the node (before optimising it)
    what: str = ""
    thresholds: tuple[str, ...] = ()   # with --role-thresholds: the thresholds that decide when the
                                       # role plays, optimised together with the node
    starts: tuple[tuple[str, float], ...] = ()   # with them: where such a threshold is 0 (that use
                                                 # of the role off), the value the step starts it at

    @property
    def folder(self) -> str:
        return f"{self.name}-{self.node}"

    @property
    def behaviour(self) -> bool:
        return self.node == "behaviour"


STEPS = (
    Step("A1", "WalkFront_S", what="WalkFront_S optimised under time-to-score"),
    Step("A2", "WalkFront_F", "WalkFront_S", "walk_front_fast",
         "WalkFront_F decoupled from WalkFront_S, used as walk_front_fast, optimised with WalkFront_S fixed",
         ("fast_dist", "fast_heading_deg", "dribble_fast_dist"), (("dribble_fast_dist", 2.0),)),
    Step("A3", "WalkBack_S", None, "walk_back", "WalkBack_S used as walk_back, optimised",
         ("back_dist", "back_bearing_deg", "close_ball_x")),
    Step("A4", "WalkBack_F", "WalkBack_S", "walk_back_fast",
         "WalkBack_F decoupled from WalkBack_S, optimised", ("back_fast_dist",)),
    Step("A5", "behaviour", what="the behaviour's thresholds optimised"),
)
NAMES = tuple(s.name for s in STEPS)


def _with_unit(threshold: str, value: float) -> str:
    from ..behaviours.drive import SPACE
    unit = next((p.unit for p in SPACE.params if p.name == threshold), "")
    return f"{value:g} {unit}".strip()


def register(sub):
    p = sub.add_parser("progression", help="the paper's A0 -> A5 sequence: each step an optimisation run (Table 3)",
                       description="Runs the paper's progression A0 -> A1 -> ... -> A5 under time-to-score: "
                                   "each step optimises one skill node (or, for A5, the behaviour's thresholds) "
                                   "in a resumable run folder under --out and writes the next agent there. "
                                   "Docs: docs/optimize.md, 'The progression'.")
    p.add_argument("--from", dest="source", metavar="AGENT.agent", default=None,
                   help="the agent step A1 starts from (default: the library's A0.agent); with --steps "
                        "beginning later (A3,A4,A5), the agent that first step starts from, in place of the "
                        "step before's: it is copied into --out with the files it reads, as that step's agent")
    p.add_argument("--out", required=True, metavar="DIR", help="folder of the steps' run folders, agents and progression.json")
    p.add_argument("--budget", type=whole(1), default=None,
                   help=f"simulations per step (default {DEFAULTS['budget']}; --quick {QUICK['budget']}; the paper: 15000)")
    p.add_argument("--popsize", type=whole(2), default=None,
                   help=f"CMA-ES population (default {DEFAULTS['popsize']}; --quick {QUICK['popsize']})")
    p.add_argument("--avg", type=whole(1), default=None,
                   help=f"trials averaged per candidate (default {DEFAULTS['avg']}; --quick {QUICK['avg']})")
    p.add_argument("--seed", type=SEED, default=0, help="master seed of every step's run (default 0)")
    p.add_argument("--cap", type=positive(), default=None, metavar="SECONDS",
                   help=f"a trial's cap (default {DEFAULTS['cap']:g} s, the paper's; --quick {QUICK['cap']:g})")
    p.add_argument("--sigma0", type=positive(), default=1.0,
                   help="scale of CMA-ES's initial step in units of each PARAM's SIGMA (default 1, the paper's "
                        "settings; a smaller one keeps the first generations near a seed that a full step breaks)")
    p.add_argument("--finalists", type=whole(0), default=0, metavar="K",
                   help="per step, re-evaluate CMA-ES's answer, the search's K best candidates and the starting "
                        "values on the same --reeval trials and keep the best that falls at most 1 in 10 "
                        "(default 0: CMA-ES's answer)")
    p.add_argument("--finalist-margin", type=positive(allow_zero=True), default=0.0, metavar="Z",
                   help="with --finalists: keep CMA-ES's answer unless a finalist beats it by more than Z "
                        "standard errors of the paired difference on the selection trials (default 0: the best "
                        "mean)")
    p.add_argument("--common-seeds", action="store_true",
                   help="in each step's search, every candidate of a generation runs the same --avg trials "
                        "(common random numbers): a skill the agent seldom plays is then compared on the trials "
                        "where it matters; the seed of each step runs on each generation's trials too, for a "
                        "learning curve paired against it")
    p.add_argument("--no-seed-reference", dest="seed_reference", action="store_false",
                   help="with --common-seeds: do not run each step's seed on its generations' trials")
    p.add_argument("--reeval", type=whole(1), default=None, metavar="N",
                   help=f"trials re-evaluating the seed and the answer of each step (default {DEFAULTS['reeval']}; "
                        f"--quick {QUICK['reeval']})")
    p.add_argument("--role-thresholds", action="store_true",
                   help="steps A2-A4 also optimise the thresholds that decide when the role they give their node "
                        "plays, together with the node (A2: " + ", ".join(STEPS[1].thresholds) + "; A3: "
                        + ", ".join(STEPS[2].thresholds) + "; A4: " + ", ".join(STEPS[3].thresholds)
                        + "; where " + ", ".join(f"{k} is 0 (off) it starts at {_with_unit(k, v)}"
                                                  for st in STEPS for k, v in st.starts)
                        + "); each step's record lists them (default: the node alone, as the paper)")
    p.add_argument("--quick", action="store_true",
                   help="a few minutes on 2 cores: budget 8, popsize 4, avg 1, cap 60 s, 3 re-evaluation trials "
                        "(options given explicitly still win)")
    p.add_argument("--steps", default=None, metavar="A1,A2,...",
                   help="the steps to run, in order (default all: A1,A2,A3,A4,A5); a step starts from the "
                        "agent of the one before it in --out")
    p.add_argument("--resume", action="store_true",
                   help="continue the progression in --out: finished steps are skipped, a half-finished one "
                        "continues from its checkpoint")
    p.add_argument("--workers", type=whole(1), default=None, help="worker processes (default: all cores; 1: serial)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_progression)


# ---------------------------------------------------------------------------------------------

def _display(p: Path) -> str:
    """A path as short as it honestly is: relative to the working folder where it lies below it."""
    try:
        return str(Path(os.path.abspath(p)).relative_to(Path.cwd()))
    except ValueError:
        return str(p)


def default_source() -> str:
    from ..resources import library_path
    return _display(library_path("agents", "A0.agent"))


def parse_steps(text: str | None) -> list[Step]:
    """The steps named (comma-separated, any order, each once), in the progression's order;
    ValueError naming an unknown one."""
    if text is None or text.strip().lower() == "all":
        return list(STEPS)
    want = [t.strip() for t in text.split(",") if t.strip()]
    if not want:
        raise ValueError("--steps names no step (the steps: " + ", ".join(NAMES) + ")")
    from ..diagnostics import did_you_mean
    for w in want:
        if w.upper() not in NAMES:
            hint = did_you_mean(w.upper(), NAMES)
            raise ValueError(f"unknown step '{w}' in --steps (the steps: {', '.join(NAMES)})"
                             + (f"; {hint}" if hint else ""))
    up = {w.upper() for w in want}
    return [s for s in STEPS if s.name in up]


def fast_role(step: Step) -> str | None:
    """The role the step gives its node, or None where the behaviour has no such role (then the
    node is decoupled and optimised, but the behaviour never asks for it)."""
    if step.role is None:
        return None
    from ..behaviours.drive import ROLES
    return step.role if step.role in ROLES else None


def step_thresholds(step: Step, on: bool) -> tuple[str, ...]:
    """The thresholds the step optimises with its node: with --role-thresholds, those of a role
    the behaviour has and the step gives (none for A1 and A5, nor where the role is missing)."""
    return step.thresholds if on and fast_role(step) else ()


def _begun_with(run: Path) -> set[str] | None:
    """The parameters a half-finished step's run optimises (its checkpoint's), or None."""
    try:
        state = json.loads((run / "checkpoint.json").read_text(encoding="utf-8"))
        return {p["name"] for p in state["config"]["params"]}
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        return None


def start_values(step: Step, thresholds, prev: Path) -> dict[str, float]:
    """The thresholds the step's start sets (Step.starts): those it optimises that are 0 in the
    agent it starts from, that is, a use of its role switched off there. (0 is the bottom of the
    range and any value above it switches that use on almost everywhere: a search starting there
    compares only the two.)"""
    if not thresholds or not step.starts:
        return {}
    from ..behaviours import load_behaviour
    from ..graph.load import load_agent
    agent = load_agent(prev)          # only its thresholds: no world is built
    spec, _ = load_behaviour(agent.behaviour.path if agent.behaviour else None, list(agent.nodes))
    now = spec.values if spec is not None else {}
    return {k: float(v) for k, v in step.starts if k in thresholds and float(now.get(k, 0.0)) == 0.0}


def _with_node_and_thresholds(start: Path, step: Step, values, thresholds, agent_out: Path, out: Path,
                              settings: dict, kept: str):
    """The step's agent when its node was optimised with some thresholds: the node's parameter
    file, the behaviour file (the start's thresholds with the new values, its roles) and the agent
    reading both (decouple.with_params_and_behaviour). Returns (agent, node's file, behaviour
    file)."""
    from ..graph.decouple import params_file_name, with_params_and_behaviour
    from ..tasks.score import _scoring
    own = {k: v for k, v in values.items() if k not in thresholds}
    thr = {**_scoring(str(start), False)[2].spec.values, **{k: values[k] for k in thresholds if k in values}}
    what = "optimised answer" if kept == "answer" else "starting values, kept"
    return with_params_and_behaviour(
        start, step.node, own, thr, agent_out, params=out / params_file_name(step.node),
        behaviour=out / f"behaviour_{step.name.lower()}.toml",
        note=f"{step.node}'s values for agent {step.name} (skilldsl progression: the {what})",
        origin=f"with {step.node}: {', '.join(thresholds)} (skilldsl progression: the {what})",
        comment=_comment(step, start, out, settings))


def _inside(path: Path, folder: Path) -> bool:
    real, root = os.path.realpath(path), os.path.realpath(folder)
    return real == root or real.startswith(root.rstrip(os.sep) + os.sep)


def check_source(source: str, out: Path, first: Step | None = None) -> str | None:
    """Why `source` cannot start the progression into `out`, or None. `first`: the step it starts
    (None: A1; a later one for a progression begun after A1, whose source is copied into `out`
    with the files it reads, so they may lie anywhere)."""
    from ..graph.checks import runnable_diagnostics
    from ..graph.decouple import agent_inputs
    from ..graph.load import load_agent
    from ..resources import library_path
    p = Path(source)
    if not p.exists():
        return f"--from {source}: no such file"
    if p.is_dir() or p.suffix.lower() != ".agent":
        return f"--from {source}: not an agent file (NAME.agent)"
    agent = load_agent(p)
    bad = [d for d in list(agent.diagnostics) + list(runnable_diagnostics(agent, need_behaviour=True)) if d.is_error]
    if bad:
        from ..diagnostics import render_all
        print(render_all(bad, color=use_color(sys.stderr)), file=sys.stderr)
        return f"--from {source}: the agent has errors (above); fix them first"
    later = first is not None and first.name != NAMES[0]
    begin = STEPS.index(first) if later else 0
    made = {s.node for s in STEPS[begin:] if s.decouple_from}            # what the steps decouple
    need = {s.decouple_from or s.node for s in STEPS[begin:] if not s.behaviour}
    for node in sorted(need, key=["WalkFront_S", "WalkBack_S"].index):
        n = agent.nodes.get(node)
        if n is None or n.loaded is None or n.loaded.template is None:
            return f"--from {source}: agent {agent.name} has no skill {node} with a template (the progression optimises it)"
    before = {s.node: NAMES[i - 1] for i, s in enumerate(STEPS) if s.decouple_from}   # the agent before the step that decouples it
    for node in sorted(made, key=["WalkFront_F", "WalkBack_F"].index):
        if node in agent.nodes:
            return (f"--from {source}: agent {agent.name} already has {node}; the progression decouples it "
                    f"itself: start from an agent without it (such as {before[node] if later else 'A0'})")
    if agent.behaviour is None or agent.behaviour.path is None:
        return f"--from {source}: agent {agent.name} has no BEHAVIOUR file (the progression adds roles to it)"
    lib = library_path()
    for f in agent_inputs(agent):
        if out.exists() and _inside(f, out):
            return (f"--out {out} holds {f}, one of the progression's inputs (the agent {source} or a file it "
                    f"reads): refusing to write there; choose another folder")
    for f in agent_inputs(agent)[1:]:
        if not later and not _inside(f, lib):
            return (f"--from {source} reads {f}, which is outside the library: the agents the progression writes "
                    f"in {out} may read only their own folder and the library; start from an agent whose "
                    f"skills, parameter and behaviour files lie in the library")
    return None


def step_outputs(step: Step) -> set[str]:
    """The names of the files a step may write into the progression's folder (beside its run
    folder)."""
    names = {f"{step.name}.agent", f"{step.name}_start.agent", f"{step.name}_skill.agent",
             f"behaviour_{step.name.lower()}.toml", f"behaviour_{step.name.lower()}_start.toml"}
    if not step.behaviour:
        from ..graph.decouple import params_file_name
        own = params_file_name(step.node)
        names |= {own, own.replace(".toml", "_start.toml")}
    return names


def _copy_given(source: str, out: Path, given: str, steps, settings: dict) -> str | None:
    """A progression begun after A1: the --from agent copied into `out` as GIVEN.agent with every
    file it reads (decouple.frozen_copy), so that the folder holds all its agents run with and
    the next step starts from it as from a step's agent. Why it cannot be, or None."""
    from ..files import OutputRefused
    from ..graph.decouple import frozen_copy
    first = NAMES[NAMES.index(given) + 1]
    reserved = set().union(*(step_outputs(s) for s in STEPS[NAMES.index(first):])) | {STATE}
    try:
        frozen_copy(source, out / f"{given}.agent", reserved=reserved,
                    comment=f"Agent {given}: {source}, copied with the files it reads, where the progression "
                            f"(docs/optimize.md, 'The progression') begins at step {first}.\n"
                            f"Copied by skilldsl progression (budget {settings['budget']}, popsize "
                            f"{settings['popsize']}, avg {settings['avg']}, seed {settings['seed']}, cap "
                            f"{settings['cap_s']:g} s).")
    except (OSError, ValueError, OutputRefused) as e:
        return f"--from {source}: cannot copy it into {out} ({e}); nothing was run"
    return None


def reevaluation(run: Path, phase: str = "final", runs: int | None = None) -> dict | None:
    """Time to score (mean_s, stderr_s), goals, caps, falls and stuck trials over a run's
    re-evaluation (`phase` "final": the answer's; "seed": the starting values'), read from its
    evaluations.jsonl; None where the log holds none."""
    log = run / "evaluations.jsonl"
    if not log.exists():
        return None
    recs = []
    with open(log, encoding="utf-8") as fh:
        for line in fh:
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue
            if r.get("phase") == phase:
                recs.append(r)
    if runs:
        recs = recs[-runs:]
    if not recs:
        return None
    info = [r.get("info") or {} for r in recs]
    times = [float(i["time_s"]) if isinstance(i.get("time_s"), (int, float))
             else (-float(r["fitness"]) if r.get("fitness") is not None else math.nan) for r, i in zip(recs, info)]
    n = len(times)
    mean = sum(times) / n
    se = math.sqrt(sum((t - mean) ** 2 for t in times) / (n - 1)) / math.sqrt(n) if n > 1 else None
    return {"runs": n, "mean_s": round(mean, 3), "stderr_s": None if se is None else round(se, 3),
            "goals": sum(1 for i in info if i.get("outcome") == "goal"),
            "caps": sum(1 for i in info if i.get("outcome") != "goal"),
            "falls": int(sum(int(i.get("falls") or 0) for i in info)),
            "stuck": sum(1 for i in info if i.get("outcome") == "stuck"),
            "failed": sum(1 for r in recs if r.get("error"))}


def write_state(out: Path, state: dict) -> None:
    """progression.json, atomically (temp file + os.replace)."""
    from ..optimize.outputs import _clean
    path = out / STATE
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(_clean(state), indent=2, allow_nan=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def read_state(out: Path) -> dict:
    """progression.json's content; ValueError where it is not a progression's."""
    path = out / STATE
    try:
        st = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot read it ({exc}); nothing was changed") from None
    if not isinstance(st, dict) or not isinstance(st.get("settings"), dict) or not isinstance(st.get("steps"), list):
        raise ValueError(f"{path}: not a progression record (settings, steps); nothing was changed")
    return st


def _fmt(t: dict | None) -> str:
    if not t:
        return "-"
    se = "" if t.get("stderr_s") is None else f" ± {t['stderr_s']:.2f}"
    return (f"{t['mean_s']:.2f}{se} s over {t['runs']} trial(s) (goals {t['goals']}, caps {t['caps']}, "
            f"falls {t['falls']})")


def command_line(args, steps) -> str:
    parts = ["skilldsl", "progression", "--from", args.source, "--out", str(args.out),
             "--budget", str(args.budget), "--popsize", str(args.popsize), "--avg", str(args.avg),
             "--seed", str(args.seed), "--cap", f"{args.cap:g}", "--reeval", str(args.reeval)]
    if float(args.sigma0) != 1.0:
        parts += ["--sigma0", f"{args.sigma0:g}"]
    if args.finalists:
        parts += ["--finalists", str(args.finalists)]
    if args.finalist_margin:
        parts += ["--finalist-margin", f"{args.finalist_margin:g}"]
    if args.common_seeds:
        parts += ["--common-seeds"]
    if not args.seed_reference:
        parts += ["--no-seed-reference"]
    if getattr(args, "role_thresholds", False):
        parts += ["--role-thresholds"]
    if len(steps) != len(STEPS):
        parts += ["--steps", ",".join(s.name for s in steps)]
    if args.workers is not None:
        parts += ["--workers", str(args.workers)]
    return shlex.join(parts)


def _comment(step: Step, prev: Path, out: Path, settings: dict, start: bool = False) -> str:
    prev = os.path.relpath(prev, out).replace(os.sep, "/") if _inside(prev, out) else _display(prev)
    what = step.what + (" (its starting point, not yet optimised)" if start else "")
    return (f"Agent {step.name}{' (start)' if start else ''} of the progression (docs/optimize.md, 'The progression'): "
            f"{what}.\nMade from {prev} by skilldsl progression (budget {settings['budget']}, popsize "
            f"{settings['popsize']}, avg {settings['avg']}, seed {settings['seed']}, cap {settings['cap_s']:g} s).")


# ---------------------------------------------------------------------------------------------

def cmd_progression(args) -> int:
    for k, v in (QUICK if args.quick else DEFAULTS).items():
        if getattr(args, k) is None:
            setattr(args, k, v)
    try:
        steps = parse_steps(args.steps)
    except ValueError as e:
        return fail(str(e))
    if args.budget < args.popsize * args.avg:
        return fail(f"--budget {args.budget} is smaller than one generation ({args.popsize} x {args.avg} = "
                    f"{args.popsize * args.avg} trials)")
    explicit = args.source is not None
    args.source = args.source or default_source()
    out = Path(args.out)
    # the step whose agent --from stands for (a progression begun at A2 or later: "given"), or None
    given = None
    if args.resume and (out / STATE).is_file():
        try:
            given = (read_state(out).get("given") or {}).get("step")
        except ValueError:
            given = None                 # read_state's own message comes below
    elif explicit and steps[0].name != "A1":
        given = NAMES[NAMES.index(steps[0].name) - 1]
    if given is not None:
        if given not in NAMES[:-1]:
            return fail(f"{out / STATE}: 'given' names step {given!r}, not one of {', '.join(NAMES[:-1])}; "
                        "nothing was changed")
        after = NAMES[NAMES.index(given) + 1:]
        if args.steps is None:
            steps = [s for s in steps if s.name in after]
        elif any(s.name not in after for s in steps):
            return fail(f"--out {out}: the progression there begins at step {after[0]}, from {args.source} "
                        f"(copied as {given}.agent); its steps are {', '.join(after)}")
    if out.exists() and not out.is_dir():
        return fail(f"--out {out}: exists and is not a folder" + (
            " (it is the agent given as --from)" if Path(args.source).exists() and os.path.samefile(out, args.source) else ""))
    if out.exists() and _inside(Path(args.source), out):
        return fail(f"--out {out} holds {args.source}, the agent given as --from: choose another folder")
    from .sim import mujoco_problem
    why = mujoco_problem()
    if why:
        return fail(why)
    why = check_source(args.source, out, first=None if given is None else STEPS[NAMES.index(given) + 1])
    if why:
        return fail(why)
    if args.finalist_margin and not args.finalists:
        return fail("--finalist-margin needs --finalists K (K >= 1): the finalists it weighs against CMA-ES's answer")
    settings = {"from": args.source, "budget": args.budget, "popsize": args.popsize, "avg": args.avg,
                "seed": args.seed, "cap_s": float(args.cap), "reeval_runs": args.reeval, "sigma0": float(args.sigma0),
                "finalists": args.finalists, "common_seeds": args.common_seeds,
                "finalist_margin": float(args.finalist_margin)}
    command = command_line(args, steps)
    resume_hint = f"{command} --resume"
    found = sorted(f.name for f in out.iterdir()) if out.exists() else []
    if args.resume:
        if not (out / STATE).exists():
            return fail(f"--resume: {out} holds no progression to continue ({STATE} missing); "
                        "run without --resume to start one")
        try:
            state = read_state(out)
        except ValueError as e:
            return fail(str(e))
        diff = [k for k in SETTINGS if state["settings"].get(k, SETTING_DEFAULTS.get(k)) != settings[k]]
        if diff:
            old = state.get("command") or ""
            was = ", ".join(f"{k} {state['settings'].get(k)!r}" for k in diff)
            return fail(f"{out}: the progression there was run with other {', '.join(diff)} "
                        f"({was}); resume it with the "
                        f"same options" + (f":\n  {old} --resume" if old else "") + "\nor choose another --out")
        if state.get("command") != command and command not in state.get("resumed_with", []):
            # the same settings, another command line (--role-thresholds, --workers): recorded
            state.setdefault("resumed_with", []).append(command)
    else:
        if (out / STATE).exists():
            return fail(f"{out} already holds a progression; pass --resume to continue it (finished steps are "
                        "skipped) or choose another --out")
        if found:
            names = ", ".join(found[:5]) + (f" and {len(found) - 5} more" if len(found) > 5 else "")
            return fail(f"{out} is not empty and holds no progression ({names}); choose another --out, or "
                        "empty the folder yourself")
        state = {"command": command, "settings": settings, "steps": []}

    done = {r.get("step") for r in state["steps"] if isinstance(r, dict)}
    chosen = {s.name for s in steps}
    for s in steps:
        k = NAMES.index(s.name)
        if k and NAMES[k - 1] not in chosen | done | {given}:
            return fail(f"step {s.name} starts from the agent step {NAMES[k - 1]} makes ({NAMES[k - 1]}.agent), "
                        f"which {out} does not hold yet: run that step first (--steps "
                        f"{','.join(NAMES[k - 1:NAMES.index(steps[-1].name) + 1])})")

    if not (out / STATE).exists():
        made = not out.exists()
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            return fail(f"{out}: cannot make the folder ({e.strerror or e})")
        if given is not None:
            why = _copy_given(args.source, out, given, steps, settings)
            if why:
                if made:
                    try:
                        out.rmdir()
                    except OSError:
                        pass
                return fail(why)
            state["given"] = {"step": given, "agent": f"{given}.agent", "from": args.source}
        write_state(out, state)

    from ..optimize import make_executor
    try:
        handle = make_executor(args.workers)
    except (RuntimeError, OSError, ValueError) as e:
        return fail(str(e))
    try:
        with handle:
            code = _run_steps(args, steps, out, state, settings, handle, resume_hint)
    except KeyboardInterrupt:
        print(f"interrupted; every finished step and the checkpoint of the running one are kept. Continue with:\n"
              f"  {resume_hint}", file=sys.stderr)
        return 130
    if code:
        return code
    _print_table(state, out)
    return 0


def _run_steps(args, steps, out: Path, state: dict, settings: dict, handle, resume_hint: str) -> int:
    from ..diagnostics import render_all
    from ..files import OutputRefused
    from ..graph.decouple import (
        derive_agent,
        params_file_name,
        with_behaviour,
        with_params,
    )
    from ..optimize import Interrupted, RunError, optimize
    from ..optimize.progress import default_progress
    from ..tasks.score import TimeToScore
    done = {r.get("step"): r for r in state["steps"] if isinstance(r, dict)}
    given = (state.get("given") or {}).get("step")
    for i, step in enumerate(steps, 1):
        agent_out = out / f"{step.name}.agent"
        if step.name in done and agent_out.exists():
            print(f"{step.name}: done ({_display(agent_out)}; {_fmt(done[step.name].get('time_to_score'))})")
            continue
        k = NAMES.index(step.name)
        prev = Path(args.source) if k == 0 else out / f"{NAMES[k - 1]}.agent"
        if not prev.exists() or (k > 0 and NAMES[k - 1] not in done and NAMES[k - 1] != given):
            return fail(f"step {step.name} starts from {_display(prev)}, which step {NAMES[k - 1]} makes: "
                        f"run that step first (--steps {','.join(NAMES[k - 1:])})")
        t0 = time.perf_counter()
        print(f"== step {step.name} ({i} of {len(steps)}): {step.what}, from {_display(prev)}", flush=True)
        role = fast_role(step)
        thresholds = step_thresholds(step, getattr(args, "role_thresholds", False))
        began = _begun_with(out / step.folder)
        if began is not None and thresholds:
            # a half-finished step continues as it began: the thresholds its checkpoint optimises
            thresholds = tuple(t for t in thresholds if t in began)
        start = prev
        written: dict = {}
        if step.decouple_from or role:
            start = out / f"{step.name}_start.agent"
            roles = {role: step.node} if role else None
            if step.role and not role:
                print(f"note: the behaviour has no role {step.role}: {step.node} is decoupled and optimised, but "
                      f"the behaviour never asks for it (its fitness is the agent's, whatever its values)")
            if not start.exists():
                try:
                    starts = start_values(step, thresholds, prev)
                    if starts:
                        print(f"{step.name}: the start switches on " + ", ".join(
                            f"{k} = {v:g}" for k, v in starts.items()) + " (0, off, where it starts from)")
                    written = derive_agent(
                        prev, start, decouple=(step.decouple_from, step.node) if step.decouple_from else None,
                        fast_params=out / params_file_name(step.node).replace(".toml", "_start.toml"),
                        roles=roles, behaviour=out / (f"behaviour_{step.name.lower()}"
                                                      + ("_start" if thresholds else "") + ".toml"),
                        comment=_comment(step, prev, out, settings, start=True), values=starts)
                except (OSError, ValueError, OutputRefused) as e:
                    return fail(f"step {step.name}: {e}")
                print(f"start : {', '.join(_display(p) for p in written.values())}")
        if thresholds:
            print(f"{step.name}: {step.node} with the thresholds {', '.join(thresholds)}", flush=True)
        task, diags = TimeToScore.load(str(start), step.node, cap_s=float(args.cap),
                                       **({"thresholds": thresholds} if thresholds else {}))
        if diags:
            print(render_all(diags, color=use_color(sys.stderr)), file=sys.stderr)
        if task is None:
            return fail(f"step {step.name}: {_display(start)} cannot be scored (above)")
        run = out / step.folder
        label = f"{step.name}: {step.node} in {start.stem}, time to score"
        try:
            res = optimize(task, task.space(), algo="cma", budget=args.budget, popsize=args.popsize, avg=args.avg,
                           seed=args.seed, sigma0=float(args.sigma0), finalists=args.finalists, executor=handle, out=run,
                           common_seeds=args.common_seeds, finalist_margin=float(args.finalist_margin),
                           seed_reference=None if args.seed_reference else False, resume=(run / "checkpoint.json").exists(),
                           reeval_runs=args.reeval, progress=default_progress(label, args.quiet),
                           command=resume_hint.removesuffix(" --resume"),
                           meta={"progression": {"step": step.name, "start_agent": _display(start)}})
        except RunError as e:
            return fail(f"step {step.name}: {e}")
        except Interrupted:
            print(f"interrupted in step {step.name}; nothing finished is lost (its checkpoint is in "
                  f"{_display(run)}/). Continue with:\n  {resume_hint}", file=sys.stderr)
            return 130
        s = res.summary
        # the tool's own advice (optimize's verdict): an answer no better than the seed in the
        # re-evaluation is not kept; the step's agent then runs the starting values
        seed_values = task.space().mapping(task.space().defaults)
        kept = "answer" if s.get("better_than_seed") is not False else "seed"
        why_seed = None if kept == "answer" else "its re-evaluation is no better than the starting values'"
        while True:
            values = s["params"] if kept == "answer" else seed_values
            try:
                if step.behaviour:
                    a, p = with_behaviour(start, values, agent_out, params=out / f"behaviour_{step.name.lower()}.toml",
                                          comment=_comment(step, start, out, settings))
                elif thresholds:
                    a, p, b = _with_node_and_thresholds(start, step, values, thresholds, agent_out, out, settings, kept)
                else:
                    a, p = with_params(start, step.node, values, agent_out, params=out / params_file_name(step.node),
                                       note=f"{step.node}'s values for agent {step.name} (skilldsl progression: "
                                            f"the {'optimised answer' if kept == 'answer' else 'starting values, kept'})",
                                       comment=_comment(step, start, out, settings), freeze=True)
                break
            except ValueError as e:
                if kept == "answer":       # e.g. thresholds the behaviour refuses: keep the starting ones
                    kept, why_seed = "seed", f"the answer cannot be written ({e})"
                    continue
                return fail(f"step {step.name}: the agent could not be written ({e})")
            except (OSError, OutputRefused) as e:
                return fail(f"step {step.name}: the answer could not be written ({e}); the run is finished in "
                            f"{_display(run)}/: rerun with --resume")
        final = reevaluation(run, "final", args.reeval)
        seed_t = reevaluation(run, "seed", args.reeval)
        record = {"step": step.name, "node": step.node, "what": step.what, "from": _display(prev),
                  "start_agent": _display(start), "agent": _display(a), "files": [_display(p)] + (
                      [_display(b)] if thresholds else []) + [
                      _display(f) for f in written.values() if f != start],
                  "role": role, "thresholds": list(thresholds),
                  "run": _display(run), "budget": args.budget, "evaluations": s["evaluations"],
                  "popsize": args.popsize, "avg": args.avg, "seed": args.seed, "cap_s": float(args.cap),
                  "wall_seconds": round(float(s["wall_seconds"]), 2),
                  "step_wall_seconds": round(time.perf_counter() - t0, 2),
                  "kept": kept, "answer": s.get("answer"), "time_to_score": final if kept == "answer" else seed_t,
                  "answer_time_to_score": final, "seed_time_to_score": seed_t,
                  "verdict": s["verdict"], "better_than_seed": s.get("better_than_seed")}
        if "tied_generations" in s:
            record["tied_generations"] = s["tied_generations"]
        d = s.get("answer_minus_seed")
        if d:      # fitness is minus the time: the answer's time minus the starting values'
            record["answer_minus_start_s"] = {"mean_s": round(-float(d["mean"]), 3),
                                              "stderr_s": round(float(d["stderr"]), 3),
                                              "runs": d.get("runs"), "paired": bool(d.get("paired"))}
        state["steps"] = [r for r in state["steps"] if r.get("step") != step.name] + [record]
        state["steps"].sort(key=lambda r: NAMES.index(r["step"]) if r.get("step") in NAMES else 99)
        write_state(out, state)
        done[step.name] = record
        print(f"{step.name}: answer {_fmt(final)}; starting values {_fmt(seed_t)}")
        if d:
            m = record["answer_minus_start_s"]
            print(f"{step.name}: the answer minus the starting values: {m['mean_s']:+.2f} ± {m['stderr_s']:.2f} s"
                  + (f", paired over the same {m['runs']} trials" if m["paired"] else
                     " (one trial each: no spread to measure)" if (m.get("runs") or 0) <= 1 else
                     " (unpaired: a run begun before the two re-evaluations shared their trials)"))
        if s.get("tied_generations"):
            from .optimize import tied_note
            print(f"{step.name}: {tied_note(s)}")
        if s.get("trial_share") is not None:
            from .optimize import trial_share_note
            print(f"{step.name}: {trial_share_note(s)}")
        if kept == "seed":
            print(f"{step.name}: the starting values are kept: {why_seed} (the answer stays in "
                  f"{_display(run)}/best_params.toml)")
        print(f"agent : {_display(a)} (reads {_display(p)}); {s['evaluations']} trials in {s['wall_seconds']:.0f} s",
              flush=True)
    return 0


def _print_table(state: dict, out: Path) -> None:
    rows = state["steps"]
    if not rows:
        return
    print(f"\nprogression in {_display(out)} ({STATE}):")
    print(f"  {'step':<4}  {'time to score (s)':>18}  {'goals':>5}  {'caps':>4}  {'falls':>5}  {'trials':>6}  {'wall s':>7}")
    for r in rows:
        t = r.get("time_to_score") or {}
        se = t.get("stderr_s")
        tt = f"{t.get('mean_s', float('nan')):.2f}" + (f" ± {se:.2f}" if se is not None else "")
        print(f"  {r['step']:<4}  {tt:>18}  {t.get('goals', '-'):>5}  {t.get('caps', '-'):>4}  {t.get('falls', '-'):>5}  "
              f"{r.get('evaluations', '-'):>6}  {r.get('wall_seconds', 0):>7.0f}")
