"""The docs run as written: every command block of README.md and docs/*.md.

Each doc's shell commands and Python blocks run in order in a scratch folder that sees the
repository's library/, examples/, tests/ and benchmarks/ (and a copy of docs/), so one block can
use what an earlier one wrote. Front-end commands (lint, compile, fmt, graph, import, export,
...) and Python blocks that simulate nothing run in the default suite, in this process; the
commands that simulate (sim, render, optimize, evaluate, compare-algorithms, seedcheck,
benchmarks) run under `pytest -m slow`, with tiny budgets substituted for long runs (SHRINK).

A block is skipped with a reason by an HTML comment right above it:
`<!-- doc-test: skip REASON -->`. A few commands are never run (NEVER: installing, the test
suite itself, the interactive viewer), and commands that need a missing program (Graphviz's
`dot`) are skipped with that reason.
"""

from __future__ import annotations

import contextlib
import glob
import io
import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
LINKED = ("library", "examples", "tests", "benchmarks", "skilldsl", "grammar", "pyproject.toml")

PROGRAMS = ("skilldsl ", "python ", "python3 ", "MUJOCO_GL=", "pytest ")
NEVER = {  # command prefix -> why it is not run by this test
    "python3 -m pip install": "installs the package (CI does that)",
    "python -m pip install": "installs the package (CI does that)",
    "pip install": "installs the package (CI does that)",
    "python3 -m pytest": "the test suite itself",
    "python -m pytest": "the test suite itself",
    "pytest": "the test suite itself",
    "skilldsl view": "opens an interactive window (needs a display)",
}
SLOW = ("skilldsl sim", "skilldsl render", "skilldsl optimize", "skilldsl evaluate", "skilldsl compare-algorithms",
        "seedcheck", "benchmarks/", "examples/optimize_kick.py", "runs/")
# long runs shrunk to a few simulations (the slow tests check that they run, not their figures)
SHRINK = [(r"--budget \d+", "--budget 8"), (r"--popsize \d+", "--popsize 4"), (r"--avg \d+", "--avg 1"),
          (r"--reps \d+", "--reps 1"), (r"--runs \d+", "--runs 2"), (r"--repeats \d+", "--repeats 1"),
          (r"--configs(?= |$)", "--configs 4x1,2x2")]
PY_SHRINK = [(r"budget=\d+", "budget=8"), (r"popsize=\d+", "popsize=4"), (r"avg=\d+", "avg=1"),
             (r"range\(250\)", "range(25)"), (r"seeds=range\(10\)", "seeds=range(2)"),
             (r'\("WalkFront_S", 15\.0\)', '("WalkFront_S", 1.0)')]
SIM_PY = ("Simulator", "optimize(", "make_task", "sim.", "make_executor")


@dataclass
class Step:
    doc: Path
    line: int            # of the command or the block's first line
    kind: str            # "sh" or "py"
    text: str
    speed: str           # "cheap", "slow" or "skip"
    why: str = ""
    expect: list[str] | None = None    # a `$ ` transcript's output lines, to be found in the output


def _blocks(path: Path):
    """(first line number, info string, lines, skip reason) of each fenced or indented block."""
    lines = path.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        ln = lines[i]
        marker = ""
        j = i - 1
        while j >= 0 and not lines[j].strip():
            j -= 1
        if j >= 0:
            m = re.match(r"\s*<!--\s*doc-test:\s*skip\s*(.*?)\s*-->", lines[j])
            marker = (m.group(1) or "marked skip") if m else ""
        if ln.startswith("```"):
            info = ln[3:].strip()
            body, k = [], i + 1
            while k < len(lines) and not lines[k].startswith("```"):
                body.append(lines[k])
                k += 1
            yield i + 2, info, body, marker
            i = k + 1
            continue
        if ln.startswith("    ") and (i == 0 or not lines[i - 1].strip()):
            body, k = [], i
            while k < len(lines) and (lines[k].startswith("    ") or not lines[k].strip()):
                body.append(lines[k][4:])
                k += 1
            while body and not body[-1].strip():
                body.pop()
            yield i + 1, "", body, marker
            i = k
            continue
        i += 1


def _commands(first: int, body: list[str]):
    """(line, command, expected output or None) for each shell command of a block; in a `$ `
    transcript the lines after a command are its output."""
    transcript = any(b.startswith("$ ") for b in body)
    out, k = [], 0
    while k < len(body):
        raw, line = body[k], first + k
        k += 1
        if transcript and not raw.startswith("$ "):
            if out and raw.strip() not in ("...", "…", ""):
                out[-1][2].append(raw.rstrip())
            continue
        text = raw[2:] if transcript else raw
        if not text.strip() or text.lstrip().startswith("#"):
            continue
        while text.rstrip().endswith("\\") and k < len(body):
            text = text.rstrip()[:-1] + " " + body[k].strip()
            k += 1
        out.append((line, text.strip(), [] if transcript else None))
    return out


def _is_command_block(info: str, body: list[str]) -> bool:
    if info not in ("", "sh", "bash", "shell", "console"):
        return False
    first = next((b for b in body if b.strip() and not b.lstrip().startswith("#")), "")
    first = first[2:] if first.startswith("$ ") else first
    return first.startswith(PROGRAMS)


def _classify_sh(cmd: str) -> tuple[str, str]:
    parts = [p.strip() for p in cmd.split("&&")]
    kept = [p for p in parts if not any(p.startswith(n) for n in NEVER)]
    if not kept:
        return "skip", next(w for n, w in NEVER.items() if parts[0].startswith(n))
    cmd = " && ".join(kept)
    return ("slow" if any(s in cmd for s in SLOW) else "cheap"), cmd


def steps(doc: Path) -> list[Step]:
    out: list[Step] = []
    for first, info, body, marker in _blocks(doc):
        if info.startswith("python") or (info == "" and body and body[0].startswith(("from skilldsl", "import skilldsl"))):
            text = "\n".join(body)
            speed = "skip" if marker else ("slow" if any(s in text for s in SIM_PY) else "cheap")
            out.append(Step(doc, first, "py", text, speed, marker))
            continue
        if not _is_command_block(info, body):
            continue
        for line, cmd, expect in _commands(first, body):
            if marker:
                out.append(Step(doc, line, "sh", cmd, "skip", marker))
                continue
            speed, cmd = _classify_sh(cmd)
            out.append(Step(doc, line, "sh", cmd, speed, "" if speed != "skip" else cmd, expect))
    return out


def _shrink(text: str, rules) -> str:
    for pat, rep in rules:
        text = re.sub(pat, rep, text)
    return text


def _missing_modules(code: str) -> list[str]:
    """Top-level modules a Python block imports that are not installed (an optional extra)."""
    import ast
    import importlib.util
    names = set()
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module.split(".")[0])
    return sorted(n for n in names if importlib.util.find_spec(n) is None)


def _needs(cmd: str) -> str | None:
    svg = "graph render" in cmd and ("--format svg" in cmd or re.search(r"-o \S+\.svg", cmd))
    if svg and shutil.which("dot") is None:
        return "needs Graphviz's dot, not installed here"
    return None


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    for name in LINKED:
        (tmp_path / name).symlink_to(ROOT / name)
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MUJOCO_GL", os.environ.get("MUJOCO_GL", "egl"))
    return tmp_path


def _run_cheap_sh(cmd: str) -> tuple[int, str]:
    """A front-end command in this process (fast): `skilldsl ARGS` through cli.main."""
    from skilldsl.cli import main
    rc, log = 0, io.StringIO()
    for part in cmd.split("&&"):
        argv = shlex.split(part, comments=True)
        assert argv and argv[0] == "skilldsl", f"not a skilldsl command: {part}"
        args = []
        for a in argv[1:]:
            args.extend(sorted(glob.glob(a)) or [a] if any(c in a for c in "*?[") else [a])
        with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
            try:
                rc = main(args)
            except SystemExit as exc:   # argparse
                rc = exc.code if isinstance(exc.code, int) else 2
        if rc:
            break
    return rc, log.getvalue()


def _run_slow_sh(cmd: str) -> tuple[int, str]:
    cmd = _shrink(cmd, SHRINK)
    if cmd.startswith(("python ", "python3 ")):
        cmd = sys.executable + cmd[cmd.index(" "):]
    if "skilldsl render" in cmd and "--width" not in cmd:
        cmd = re.sub(r"--seconds [\d.]+", "--seconds 0.4", cmd) + " --width 160 --height 120"
    if "bench_optimize.py throughput" in cmd:
        cmd = re.sub(r"--evals \d+", "--evals 4", cmd)
        cmd += "" if "--evals" in cmd else " --evals 4"
        cmd = re.sub(r"--repeats \d+", "--repeats 1", cmd) if "--repeats" in cmd else cmd + " --repeats 1"
    if "bench_optimize.py overhead" in cmd:
        cmd = re.sub(r"--evals \d+", "--evals 3", cmd) if "--evals" in cmd else cmd + " --evals 3"
    if "skilldsl optimize" in cmd or "skilldsl compare-algorithms" in cmd or "bench_optimize.py paper" in cmd:
        for opt, v in (("--budget", "8"), ("--popsize", "4"), ("--avg", "1")):
            if opt not in cmd:
                cmd += f" {opt} {v}"
    if "benchmarks/bench_sim.py" in cmd and "--repeats" not in cmd:
        cmd = cmd.split("#")[0].rstrip() + " --repeats 1"
    p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=900,
                       env=dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"]))
    return p.returncode, p.stdout + p.stderr


def _run(doc: Path, include_slow: bool):
    ns: dict = {"__name__": "__main__"}       # so that a block's `if __name__ == "__main__":` body runs too
    ran = 0
    for st in steps(doc):
        if st.speed == "skip" or (st.speed == "slow" and not include_slow):
            continue
        where = f"{doc.relative_to(ROOT)}:{st.line}"
        if st.kind == "py":
            code = _shrink(st.text, PY_SHRINK) if include_slow else st.text
            if _missing_modules(code):     # e.g. dask_jobqueue for a cluster: not a dependency
                continue
            with contextlib.redirect_stdout(io.StringIO()):
                try:
                    exec(compile(code, where, "exec"), ns)   # noqa: S102 - our own docs
                except Exception as exc:  # noqa: BLE001 - report where
                    pytest.fail(f"{where}: the Python block fails: {type(exc).__name__}: {exc}")
            ran += 1
            continue
        if _needs(st.text):
            continue
        rc, log = (_run_slow_sh if st.speed == "slow" else _run_cheap_sh)(st.text)
        want = 1 if st.expect and any("error[" in e for e in st.expect) else 0   # a transcript of errors
        said = re.search(r"#.*\bexits (\d+)\b", st.text)      # the doc says the exit status: `# ... exits 1 ...`
        if said:
            want = int(said.group(1))
        assert rc == want, f"{where}: `{st.text}` exited {rc}:\n{log[-3000:]}"
        got = [ln.rstrip() for ln in log.splitlines()]
        for e in st.expect or ():
            assert e in got, f"{where}: `{st.text}` did not print the line the doc shows:\n{e}\n--- it printed:\n{log[-3000:]}"
        ran += 1
    return ran


DOC_IDS = [str(d.relative_to(ROOT)) for d in DOCS]


@pytest.mark.parametrize("doc", DOCS, ids=DOC_IDS)
def test_cheap_commands_run_as_written(doc, scratch):
    _run(doc, include_slow=False)


@pytest.mark.slow
@pytest.mark.parametrize("doc", DOCS, ids=DOC_IDS)
def test_every_command_runs_as_written(doc, scratch):
    _run(doc, include_slow=True)


def test_every_block_is_accounted_for():
    """Each doc's command blocks are found, and each skip says why."""
    all_steps = [s for d in DOCS for s in steps(d)]
    assert all(s.why for s in all_steps if s.speed == "skip")
    by_doc = {d.name: [s for s in all_steps if s.doc == d] for d in DOCS}
    assert {"README.md", "interop.md", "agents.md", "cli.md", "optimize.md", "simulator.md"} <= \
        {n for n, ss in by_doc.items() if ss}
    readme = [s.text for s in by_doc["README.md"]]
    assert any("examples/interop/kick.skl" in t for t in readme)
    cheap = sum(s.speed == "cheap" for s in all_steps)
    slow = sum(s.speed == "slow" for s in all_steps)
    assert cheap >= 20 and slow >= 15, (cheap, slow)


def test_files_named_in_the_docs_exist():
    """Paths of shipped files that the docs' commands read (not what they write)."""
    missing = []
    for d in DOCS:
        for s in steps(d):
            # a path that starts there (not docs/results/.../library/...: a folder of that name elsewhere)
            for tok in re.findall(r"(?:^|(?<=[\s\"'`(=:]))(?:\./)?((?:library|examples|tests|benchmarks)/[\w./*-]+)",
                                  s.text, re.M):
                tok = tok.rstrip(".,)")
                if not glob.glob(str(ROOT / tok)):
                    missing.append(f"{d.name}:{s.line}: {tok}")
    assert not missing, missing


def test_the_skip_marker_and_transcripts(tmp_path):
    doc = tmp_path / "x.md"
    doc.write_text("<!-- doc-test: skip a 15,000-simulation run -->\n```\nskilldsl optimize a.skill\n```\n\n"
                   "    $ skilldsl lint a.skill\n    a.skill: fine\n\n```\npython3 -m pip install -e . && "
                   "skilldsl lint b.skill  # comment\n```\n")
    ss = steps(doc)
    assert ss[1].expect == ["a.skill: fine"]
    assert [(s.speed, s.text) for s in ss] == [
        ("skip", "skilldsl optimize a.skill"), ("cheap", "skilldsl lint a.skill"),
        ("cheap", "skilldsl lint b.skill  # comment")]
    assert ss[0].why == "a 15,000-simulation run"


# Measured figures in the docs: each carries, in its section, the commit it was measured on
# (next to the script or command that regenerates it), and every cited commit exists.
FIGURES = [
    ("docs/optimize.md", "seed 3.482 ± 0.347 m"),
    ("docs/optimize.md", "| seed | 4.181 ± 0.036 m"),
    ("docs/optimize.md", "| ours (walk_front evaluations through the harness)"),
    ("docs/skills.md", "| WalkFront_S | no fall in 9/10"),
    ("docs/skills.md", "| `Simulator.run` (20 ms Python control loop)"),
    ("docs/simulator.md", "| implicitfast | walk 0.284 m/s"),
]


@pytest.mark.parametrize("doc,figure", FIGURES, ids=[f"{d}:{f[:20]}" for d, f in FIGURES])
def test_figures_carry_their_commit(doc, figure):
    lines = (ROOT / doc).read_text(encoding="utf-8").splitlines()
    at = next((i for i, ln in enumerate(lines) if figure in ln), None)
    assert at is not None, f"{doc}: the figure '{figure}' is gone: update FIGURES in this test"
    start = max((i for i in range(at) if lines[i].startswith("#")), default=0)    # its section
    above = "\n".join(lines[start:at + 1])
    assert re.search(r"commit\s+[0-9a-f]{7}", above), f"{doc}:{at + 1}: a measured figure without its commit"


def test_cited_commits_exist():
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    cited = {c for d in DOCS for c in re.findall(r"\bcommit\s+([0-9a-f]{7,40})\b", d.read_text(encoding="utf-8"))}
    assert cited
    for c in sorted(cited):
        p = subprocess.run(["git", "-C", str(ROOT), "cat-file", "-e", f"{c}^{{commit}}"], capture_output=True)
        if p.returncode != 0 and subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--is-shallow-repository"],
                                                capture_output=True, text=True).stdout.strip() == "true":
            pytest.skip("a shallow clone: old commits are not here")
        assert p.returncode == 0, f"the docs cite commit {c}, which this repository does not have"
