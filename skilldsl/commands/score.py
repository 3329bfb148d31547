"""score: the paper's time-to-score measure (its Table 3) of an agent over N seeded trials.

    skilldsl score AGENT.agent [--runs N] [--seed S] [--cap SECONDS] [--truth] [--out DIR]
                   [--resume] [--video] [--workers W | --dask ADDR | --dask-local N] [--format text|json]

Trial i runs skilldsl.tasks.score.score_trial(AGENT, S + i): results do not depend on the
executor, and are put in seed order. The run folder (--out; default runs/score-AGENT-sS):

- run.json     what the run is (agent, its files' digest, seed, cap, truth): --resume checks it;
- trials.jsonl one ScoreTrial.to_json per line, appended as each trial finishes (see RunFolder);
- summary.json summarise(trials) + the agent, the options, skilldsl's version and git commit;
- stats.json   transitions and skills for `skilldsl graph render AGENT --stats stats.json`;
- paths.png, times.png, and with --video video.mp4 (video.gif where there is no ffmpeg).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shlex
import sys
import time
from pathlib import Path

from .. import interrupts
from ..provenance import git_commit
from .argtypes import SEED, positive, whole
from .report import fail, use_color

RECORDED = 5                 # the first trials of a run record their robot and ball paths
RUN_FILE, TRIALS_FILE = "run.json", "trials.jsonl"
OUTPUTS = (RUN_FILE, TRIALS_FILE, "summary.json", "stats.json", "paths.png", "times.png", "video.mp4", "video.gif")
CHECKED = ("agent", "seed", "cap_s", "truth", "agent_digest")     # what --resume must find unchanged
OUTCOMES = ("goal", "cap", "own_goal", "stuck")


def register(sub):
    p = sub.add_parser("score", help="time to score on an empty field over N seeded trials (the paper's Table 3)",
                       description="Runs the agent's behaviour from the paper's start (ball on the centre spot, "
                                   "the robot 1 m behind it) until it scores, N times with seeds S..S+N-1; "
                                   "prints the mean time to score with its standard error and writes a run folder. "
                                   "Docs: docs/score.md")
    p.add_argument("agent", help="the .agent file (its INITIAL skill, skills, get-ups and behaviour)")
    p.add_argument("--runs", type=whole(1), default=100, help="trials (default 100; the paper: 500)")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the first trial; trial i uses SEED+i (default 0)")
    p.add_argument("--cap", type=positive(), default=300.0, metavar="SECONDS",
                   help="a trial that has not scored by then scores this (default 300, the paper's)")
    p.add_argument("--truth", action="store_true",
                   help="the behaviour sees the world's true state instead of its noisy vision")
    p.add_argument("--out", help="run folder (default runs/score-AGENT-sSEED, or -2, -3, ... where that exists)")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out: the trials in its trials.jsonl are kept, the missing seeds run")
    p.add_argument("--video", action="store_true",
                   help=f"also write video.mp4: one recorded trial seen from above (the first goal among the "
                        f"first {RECORDED}; .gif where there is no ffmpeg)")
    p.add_argument("--format", choices=["text", "json"], default="text", help="text (default) or json (one object)")
    p.add_argument("--workers", type=whole(1), default=None, help="worker processes (default: all cores; 1: serial)")
    p.add_argument("--dask", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786 (pip install skilldsl[dask])")
    p.add_argument("--dask-local", type=whole(1), metavar="N", help="start a Dask LocalCluster of N workers")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_score)


# ---------------------------------------------------------------------------------------------
# pre-flight

def _kick_nodes(agent, roles: dict | None = None) -> list[str]:
    """The agent's kick skills: the behaviour's kick roles where it names them, else the skills
    whose name or template says kick (as skilldsl.sim.render does)."""
    named = [v for k, v in (roles or {}).items() if k.startswith("kick") and v in agent.nodes]
    if named:
        return list(dict.fromkeys(named))
    return [n for n, node in agent.nodes.items() if "kick" in n.lower() or "kick" in str(node.template).lower()]


def kick_diagnostics(agent, roles: dict | None = None) -> list:
    """A located G160 error where no kick skill can be reached from INITIAL: such an agent can
    walk the ball at best, never kick it (the paper's behaviour kicks from behind the ball)."""
    from ..diagnostics import error
    from ..graph.routing import find_route
    if agent.initial is None or agent.initial not in agent.nodes:
        return []                                  # the loader has said so (G104 / G101)
    span = agent.initial_span
    line = agent.file.source_line(span) if span is not None else None
    kicks = _kick_nodes(agent, roles)
    if not kicks:
        return [error("G160", f"agent {agent.name} has no kick skill: time to score needs one reachable from "
                              f"INITIAL {agent.initial}", span,
                      "USE a kick (e.g. Kick_L, Kick_R from the library) and give it a transition from a skill "
                      "the agent reaches", line)]
    diags = []
    for k in kicks:
        path, d = find_route(agent, agent.initial, k)
        if path is not None:
            return []
        diags += d
    first = diags[0] if diags else None
    hint = (f"{first.hint}; " if first is not None and first.hint else "") + \
        f"the agent's kick skills: {', '.join(kicks)}"
    return [error("G160", f"no route from INITIAL {agent.initial} to any kick skill ({', '.join(kicks)}) in agent "
                          f"{agent.name}: it cannot score", span, hint, line)]


def _behaviour_diagnostics(agent) -> tuple[dict, list]:
    """(the behaviour's roles, its file's diagnostics) where the agent names a behaviour and
    skilldsl.behaviours can read it; ({}, []) otherwise (runnable_diagnostics says what is missing)."""
    ref = getattr(agent, "behaviour", None)
    if ref is None:
        return {}, []
    try:
        from ..behaviours import load_behaviour
    except ImportError:
        return {}, []
    spec, diags = load_behaviour(getattr(ref, "path", None), list(agent.nodes))
    return (dict(getattr(spec, "roles", {}) or {}) if spec is not None else {}), list(diags)


def preflight(agent_path: str):
    """(agent or None, diagnostics): the agent loaded and its run-time checks (the machine's
    skilldsl.graph.checks.runnable_diagnostics where it exists, else the loader's errors), its
    behaviour file, and a kick reachable from INITIAL. Nothing simulates."""
    from ..diagnostics import Severity
    from ..graph import checks, load_agent
    agent = load_agent(agent_path)
    diags = list(agent.diagnostics)
    loaded = not any(d.severity is Severity.ERROR for d in diags)
    more = []
    runnable = getattr(checks, "runnable_diagnostics", None)
    if runnable is not None:
        more += runnable(agent, need_behaviour=True)
    roles = {}
    if loaded:
        roles, bdiags = _behaviour_diagnostics(agent)
        more += bdiags
        more += kick_diagnostics(agent, roles)
    seen = {(d.code, d.message, str(d.span)) for d in diags}
    for d in more:
        if (d.code, d.message, str(d.span)) not in seen:
            seen.add((d.code, d.message, str(d.span)))
            diags.append(d)
    ok = not any(d.severity is Severity.ERROR for d in diags)
    return (agent if ok else None), diags


def agent_files(agent) -> list[str]:
    """The files a run of the agent reads: the agent, its skill, parameter and behaviour files."""
    files = [agent.path]
    for node in agent.nodes.values():
        if node.loaded is not None and node.loaded.file:
            files.append(str(node.loaded.file))
        if node.params_file is not None:
            files.append(str(node.params_file))
    ref = getattr(agent, "behaviour", None)          # its behaviour file (BEHAVIOUR ... WITH)
    if ref is not None and getattr(ref, "path", None):
        files.append(str(ref.path))
    return list(dict.fromkeys(files))


def agent_digest(agent) -> str:
    """sha256 over the text of the agent's files (their names relative to the agent's folder):
    --resume refuses to mix trials of an agent whose files changed."""
    h = hashlib.sha256()
    base = Path(agent.path).resolve().parent
    for f in sorted(agent_files(agent)):
        p = Path(f).resolve()
        try:
            data = p.read_bytes()
        except OSError:
            data = b""
        h.update(os.path.relpath(p, base).encode() + b"\0" + data + b"\0")
    return h.hexdigest()[:16]


# ---------------------------------------------------------------------------------------------
# the run folder

class RunFolderError(Exception):
    """The folder cannot be used for this run (another run, a corrupt trials.jsonl)."""


def _check_trial_row(d) -> str | None:
    """Why a trials.jsonl row is not a trial, or None."""
    if not isinstance(d, dict):
        return "not a JSON object"
    if isinstance(d.get("seed"), bool) or not isinstance(d.get("seed"), int) or d["seed"] < 0:
        return "no whole-number seed"
    t = d.get("time_s")
    if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or t < 0:
        return "no time_s"
    if d.get("outcome") not in OUTCOMES:
        return f"outcome {d.get('outcome')!r} is not one of {', '.join(OUTCOMES)}"
    return None


def read_trials(path: Path) -> tuple[list, bool]:
    """(trials in file order, whether a broken last line was dropped) from a trials.jsonl.
    A last line without its newline or not parsing (a run stopped while writing it) is dropped:
    its trial runs again. Any other bad line is RunFolderError naming it. Of two lines with one
    seed the first is kept."""
    from ..tasks.score import ScoreTrial
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return [], False
    except (OSError, UnicodeDecodeError) as e:
        raise RunFolderError(f"cannot read {path}: {getattr(e, 'strerror', None) or e}") from None
    lines = text.split("\n")
    complete = text.endswith("\n")
    if complete:
        lines = lines[:-1]
    trials, seen, dropped = [], set(), False
    for i, ln in enumerate(lines, 1):
        last = i == len(lines)
        if not ln.strip():
            continue
        try:
            d = json.loads(ln)
            why = _check_trial_row(d)
            tr = ScoreTrial.from_json(d) if why is None else None
        except (ValueError, TypeError, KeyError) as e:
            why, tr = f"not a trial ({type(e).__name__}: {e})", None
        if why is None and last and not complete:
            why = "no newline at its end"
        if why is not None:
            if last:
                dropped = True            # written when the run stopped: run that seed again
                break
            raise RunFolderError(f"{path}:{i}: {why}; the file is damaged (remove that line to go on, or start "
                                 f"a new run with another --out)")
        if tr.seed in seen:
            continue
        seen.add(tr.seed)
        trials.append(tr)
    return trials, dropped


class RunFolder:
    """A score run's folder. trials.jsonl is append-only, not written through skilldsl.files:
    each finished trial is one line appended, flushed and fsync'd at once, so Ctrl-C, a killed
    process or a crash loses at most the trial being written (its half line is dropped on
    --resume and rerun) and never the ones before it, whereas rewriting the whole file
    atomically for every trial would cost O(N^2) and still lose the trial in flight. When the run
    is complete the file is rewritten once, atomically, in seed order. Every other file goes
    through skilldsl.files (atomic writes)."""

    def __init__(self, out: str | Path, inputs=()):
        self.out = Path(out)
        self.inputs = list(inputs)
        self.trials_path = self.out / TRIALS_FILE
        self._fh = None

    def check_outputs(self):
        from ..files import check_outputs
        check_outputs([self.out / n for n in OUTPUTS], self.inputs)

    def has_run(self) -> bool:
        return (self.out / RUN_FILE).exists() or self.trials_path.exists()

    def read_meta(self) -> dict | None:
        p = self.out / RUN_FILE
        if not p.exists():
            return None
        try:
            meta = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError) as e:
            raise RunFolderError(f"cannot read {p}: {e}") from None
        if not isinstance(meta, dict):
            raise RunFolderError(f"{p} is not a score run's description")
        return meta

    def check_same_run(self, meta: dict) -> None:
        """RunFolderError naming the first field of run.json that differs from `meta`."""
        old = self.read_meta()
        if old is None:
            if self.trials_path.exists():
                raise RunFolderError(f"{self.out} has {TRIALS_FILE} but no {RUN_FILE}: not a score run folder "
                                     f"(or a damaged one); choose another --out")
            return
        what = {"agent": "agent", "seed": "--seed", "cap_s": "--cap", "truth": "--truth",
                "agent_digest": "agent files (the agent, its skill or parameter files changed since)"}
        for k in CHECKED:
            if old.get(k) != meta.get(k):
                raise RunFolderError(
                    f"{self.out} holds a run with {k} = {json.dumps(old.get(k))}, not {json.dumps(meta.get(k))} "
                    f"({what[k]}): its trials cannot be mixed with these; use the run's own options to resume it, "
                    f"or another --out")

    def write_meta(self, meta: dict) -> None:
        from ..files import atomic_write
        atomic_write(self.out / RUN_FILE, json.dumps(meta, indent=2) + "\n", self.inputs)

    def open(self, dropped: bool, kept: list) -> None:
        """Ready to append; where a broken last line was dropped the file is first rewritten
        (atomically) with the trials kept."""
        self.out.mkdir(parents=True, exist_ok=True)
        if dropped:
            self.rewrite(kept)
        self._fh = open(self.trials_path, "a", encoding="utf-8")

    def append(self, trial) -> None:
        self._fh.write(json.dumps(_clean(trial.to_json(paths=trial.path is not None)), allow_nan=False) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def rewrite(self, trials) -> None:
        from ..files import atomic_write
        text = "".join(json.dumps(_clean(t.to_json(paths=t.path is not None)), allow_nan=False) + "\n"
                       for t in sorted(trials, key=lambda t: t.seed))
        atomic_write(self.trials_path, text, self.inputs)


def _clean(o):
    """Strict JSON: a non-finite float is null, numpy scalars become Python numbers."""
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {str(k): _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if hasattr(o, "item") and not isinstance(o, (str, bytes)):     # numpy scalar
        return _clean(o.item())
    return o


# ---------------------------------------------------------------------------------------------
# progress

class _Progress:
    """Trials done of N, goals so far, the running mean; a rich bar on a terminal, a line every
    tenth of the run otherwise."""

    def __init__(self, label: str, total: int, done: list, quiet: bool):
        self.total, self.quiet = total, quiet
        self.times = [t.time_s for t in done]
        self.goals = sum(t.scored for t in done)
        self.bar = None
        self.t0 = time.perf_counter()
        self.start = len(done)
        if quiet:
            return
        from rich.console import Console
        self.console = Console(stderr=True)
        self.console.print(label, markup=False, highlight=False)
        if self.console.is_terminal:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeRemainingColumn,
            )
            self.bar = Progress(TextColumn("trials"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("{task.fields[extra]}"), TimeRemainingColumn(),
                                console=self.console, transient=False, refresh_per_second=4)
            self.bar.start()
            self.task = self.bar.add_task("trials", total=total, completed=len(done), extra=self._extra())

    def _extra(self) -> str:
        if not self.times:
            return "goals 0  mean -"
        return f"goals {self.goals}  mean {sum(self.times) / len(self.times):.1f} s"

    def add(self, trial) -> None:
        self.times.append(trial.time_s)
        self.goals += trial.scored
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.update(self.task, advance=1, extra=self._extra())
            return
        n = len(self.times)
        every = max(1, self.total // 10)
        if n % every == 0 or n == self.total:
            self.console.print(f"trials {n}/{self.total}  {self._extra()}  "
                               f"({time.perf_counter() - self.t0:.0f} s)", markup=False, highlight=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


# ---------------------------------------------------------------------------------------------
# the command

def _version() -> str | None:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("skilldsl")
    except PackageNotFoundError:
        return None


def command_line(args) -> str:
    parts = ["skilldsl", "score", args.agent, "--runs", str(args.runs), "--seed", str(args.seed)]
    if args.cap != 300.0:
        parts += ["--cap", f"{args.cap:g}"]
    if args.truth:
        parts.append("--truth")
    parts += ["--out", str(args.out)]
    if args.video:
        parts.append("--video")
    for opt, v in (("--workers", args.workers), ("--dask", args.dask), ("--dask-local", args.dask_local)):
        if v is not None:
            parts += [opt, str(v)]
    return shlex.join(parts)


def _default_out(base: str) -> Path:
    out, n = Path(base), 2
    while out.exists() and (not out.is_dir() or any(out.iterdir())):
        out = Path(f"{base}-{n}")
        n += 1
    return out


def _print_diags(diags, fmt: str) -> None:
    from ..diagnostics import render_all
    if fmt == "json":
        print(render_all(diags, fmt="json"))
    else:
        print(render_all(diags, color=use_color(sys.stderr)), file=sys.stderr)


def cmd_score(args) -> int:
    from ..files import OutputRefused
    if args.resume and not args.out:
        return fail("--resume needs --out (the run folder to continue)")
    if not Path(args.agent).is_file():
        return fail(f"{args.agent}: no such file")
    agent, diags = preflight(args.agent)
    if agent is None:
        _print_diags(diags, args.format)
        return 2
    if diags:                          # warnings: on stderr, whatever the format
        _print_diags(diags, "text")
    from .sim import mujoco_problem
    why = mujoco_problem()             # every trial would fail: say why once, before any runs
    if why:
        return fail(why)
    args.out = str(Path(args.out) if args.out else _default_out(f"runs/score-{agent.name}-s{args.seed}"))
    folder = RunFolder(args.out, inputs=agent_files(agent))
    meta = {"agent": agent.name, "agent_file": str(args.agent), "agent_digest": agent_digest(agent),
            "seed": args.seed, "cap_s": float(args.cap), "truth": bool(args.truth), "runs": args.runs,
            "skilldsl": _version(), "command": command_line(args)}
    try:
        folder.check_outputs()
        if folder.has_run() and not args.resume:
            return fail(f"{args.out} already holds a score run ({TRIALS_FILE}): add --resume to continue it, "
                        f"or choose another --out")
        folder.check_same_run(meta)
        kept, dropped = read_trials(folder.trials_path) if args.resume else ([], False)
    except (RunFolderError, OutputRefused) as e:
        return fail(str(e))
    seeds = list(range(args.seed, args.seed + args.runs))
    wanted = set(seeds)
    done = {t.seed: t for t in kept if t.seed in wanted}
    if dropped and args.format == "text":
        print(f"skilldsl: {folder.trials_path}: its last line was cut off (the run stopped while writing it); "
              f"that trial runs again", file=sys.stderr)
    try:
        old = folder.read_meta() or {}
        folder.write_meta({**meta, "runs": max(args.runs, int(old.get("runs") or 0)),
                           "started": old.get("started") or time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})
        folder.open(dropped, kept)
    except (OSError, OutputRefused, RunFolderError) as e:
        return fail(str(e))
    todo = [s for s in seeds if s not in done]
    code = 0
    if todo:
        code = _run_trials(args, agent, folder, todo, done)
    folder.close()
    if code:
        return code
    trials = [done[s] for s in seeds]
    return _finish(args, agent, folder, trials, kept, meta)


def _run_trials(args, agent, folder: RunFolder, todo: list[int], done: dict) -> int:
    """Run the missing seeds; each finished trial goes to trials.jsonl at once. 0, or the exit
    code after Ctrl-C (130) or a failed trial (1)."""
    from concurrent.futures import FIRST_COMPLETED, wait

    from ..optimize import make_executor
    from ..tasks.score import score_trial
    try:
        handle = make_executor(args.workers, dask=args.dask, dask_local=args.dask_local)
    except (RuntimeError, OSError, ValueError) as e:
        return fail(str(e))
    agent_path = str(Path(args.agent).resolve())
    resuming = f" (resuming: {len(done)} of {args.runs} done)" if done else ""
    progress = _Progress(f"time to score: {agent.name}, {args.runs} trials from seed {args.seed}, cap {args.cap:g} s, "
                         f"on {handle.description}{resuming}", args.runs, [done[s] for s in sorted(done)],
                         args.quiet)
    futures: dict = {}
    failure = None

    collected: set = set()

    def collect(f) -> None:
        nonlocal failure
        if f in collected:
            return
        collected.add(f)
        seed = futures[f]
        try:
            tr = f.result()
        except Exception as e:  # noqa: BLE001 - reported once, the run stops with what finished kept
            if failure is None:
                failure = (seed, e)
            return
        done[seed] = tr
        folder.append(tr)
        progress.add(tr)

    interrupted = False
    try:
        with handle:
            try:
                for s in todo:
                    if failure is not None:
                        break
                    f = handle.executor.submit(score_trial, agent_path, s, truth=args.truth,
                                               record_paths=s < args.seed + RECORDED, cap_s=float(args.cap))
                    futures[f] = s
                    if f.done():               # the serial executor: it ran at submit time
                        collect(f)
                    interrupts.check()
                for f in [f for f in futures if f.done()]:
                    collect(f)
                pending = {f for f in futures if f not in collected}
                while pending and failure is None:
                    finished, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                    for f in sorted(finished, key=lambda f: futures[f]):
                        collect(f)
                    interrupts.check()     # a Ctrl-C / SIGTERM whose KeyboardInterrupt Python dropped
                if failure is not None:
                    for f in pending:
                        f.cancel()
            except KeyboardInterrupt:
                interrupted = True
                _stop(futures, collect, progress)
                raise
    except KeyboardInterrupt:
        interrupted = True
    except OSError as e:               # trials.jsonl cannot take the line (disk full, folder gone)
        progress.close()
        return fail(f"cannot append to {folder.trials_path}: {e}; {len(done)} trials were kept")
    finally:
        progress.close()
    if interrupted:
        print(f"interrupted: {len(done)} of {args.runs} trials are kept in {folder.trials_path}. Continue with:\n"
              f"  {command_line(args)} --resume", file=sys.stderr)
        return 130
    if failure is not None:
        seed, e = failure
        print(f"skilldsl: trial seed {seed} failed: {type(e).__name__}: {e}\n"
              f"{len(done)} of {args.runs} trials are kept in {folder.trials_path}; once fixed, continue with:\n"
              f"  {command_line(args)} --resume", file=sys.stderr)
        return 1
    return 0


def _stop(futures: dict, collect, progress) -> None:
    """After Ctrl-C: cancel the trials not started, keep those that finished, and wait for the
    ones running (they finish in seconds; a second Ctrl-C drops them)."""
    from concurrent.futures import wait
    running = []
    for f in futures:
        if not f.done() and not f.cancel():
            running.append(f)
    for f in futures:
        if f.done() and not f.cancelled() and f.exception() is None:
            collect(f)
    if not running:
        return
    progress.close()
    print(f"stopping: waiting for the {len(running)} running trial(s) to finish (Ctrl-C again drops them)",
          file=sys.stderr)
    try:
        wait(running)
    except KeyboardInterrupt:
        return
    for f in running:
        if not f.cancelled() and f.exception() is None:
            collect(f)


def summary_of(trials, agent, meta: dict, args) -> dict:
    from ..tasks.score import summarise
    return {"agent": agent.name, "agent_file": str(args.agent), **summarise(trials),
            "options": {"runs": args.runs, "seed": args.seed, "cap_s": float(args.cap), "truth": bool(args.truth),
                        "workers": args.workers, "dask": args.dask, "dask_local": args.dask_local},
            "agent_digest": meta["agent_digest"], "skilldsl": _version(), "git_commit": git_commit(),
            "command": command_line(args), "out": str(args.out)}


def _finish(args, agent, folder: RunFolder, trials: list, kept: list, meta: dict) -> int:
    from ..files import OutputRefused, write_all
    from ..tasks import score_outputs as so
    s = summary_of(trials, agent, meta, args)
    out = Path(args.out)
    extra = [t for t in kept if t.seed not in {tr.seed for tr in trials}]   # other seeds of an earlier run: kept
    files = ["trials.jsonl", "summary.json", "stats.json", "paths.png", "times.png"]
    try:
        folder.rewrite(trials + extra)
        write_all([(out / "summary.json", json.dumps(_clean(s), indent=2, allow_nan=False) + "\n"),
                   (out / "stats.json", json.dumps(_clean(so.run_stats(trials, agent.name)), indent=2) + "\n")],
                  folder.inputs)
        recorded = [t for t in trials if t.path is not None]
        so.plot_paths(recorded, out / "paths.png", f"{agent.name}: robot (solid) and ball (dashed) paths, "
                                                   f"{len(recorded)} recorded trial(s)", folder.inputs)
        so.plot_times(trials, out / "times.png", float(args.cap),
                      f"{agent.name}: time to score, {s['mean_s']:.1f} s mean over {len(trials)} trial(s)",
                      folder.inputs)
        if args.video:
            pick = next((t for t in recorded if t.scored), recorded[0] if recorded else None)
            if pick is None:
                print("skilldsl: warning: no trial recorded its path: no video", file=sys.stderr)
            else:
                v = so.animate(pick, out / "video.mp4", label=agent.name, inputs=folder.inputs)
                files.append(v.name)
    except (OSError, OutputRefused, ValueError) as e:
        return fail(f"cannot write the run folder {out}: {e}")
    except Exception as e:  # noqa: BLE001 - a picture failing must not lose the figures: they are in summary.json
        return fail(f"cannot draw the run's pictures in {out}: {type(e).__name__}: {e}")
    s["files"] = files
    if args.format == "json":
        print(json.dumps(_clean(s), indent=2, allow_nan=False))
    else:
        print_summary(s, out, files)
    return 0


def _num(v, fmt: str) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def print_summary(s: dict, out, files, top: int = 8) -> None:
    print(f"{s['agent']}: time to score {_num(s['mean_s'], '.2f')} ± {_num(s['stderr_s'], '.2f')} s over {s['runs']} "
          f"trial(s) (median {_num(s['median_s'], '.2f')} s, {_num(s['min_s'], '.1f')} to {_num(s['max_s'], '.1f')} s)")
    rest = [f"{s['own_goals']} own goal(s)"] if s.get("own_goals") else []
    if s.get("stuck"):
        rest.append(f"{s['stuck']} stuck")
    print(f"goals {s['goals']}, not scored {s['caps']} (counted as the cap {s['options']['cap_s']:g} s"
          + (f"; {', '.join(rest)}" if rest else "") + ")")
    print(f"falls {_num(s['falls_per_trial'], '.2f')} per trial ({s['falls']} in all)")
    share = list(s["share"].items())
    if share:
        shown = ", ".join(f"{k} {100 * v:.0f}%" for k, v in share[:top])
        print(f"time share: {shown}" + (f", {len(share) - top} more" if len(share) > top else ""))
    if s["transitions"]:
        print("transitions (count, falls in the skill entered):")
        for row in s["transitions"][:top]:
            falls = row["falls"]
            print(f"  {row['from']} -> {row['to']}: {row['count']}"
                  + (f" ({falls} fall{'s' if falls != 1 else ''})" if falls else ""))
        if len(s["transitions"]) > top:
            print(f"  ... {len(s['transitions']) - top} more in stats.json")
    if s.get("sim_seconds") and s.get("wall_seconds"):
        print(f"simulated {s['sim_seconds']:.0f} s in {s['wall_seconds']:.0f} s of trial wall time "
              f"({s['sim_seconds'] / s['wall_seconds']:.1f}x real time)")
    print(f"results in {out}/ ({', '.join(files)})")
