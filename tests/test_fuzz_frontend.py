"""Issue 12: a fuzz test over the front-end commands' file inputs (lint, fmt, params, compile,
export, import, graph check / render). Whatever the files hold, every command returns 0, 1 or 2
without a traceback, prints a bounded amount, and changes none of its input files."""

import contextlib
import hashlib
import io
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skilldsl.cli import main

ROOT = Path(__file__).resolve().parents[1]
FX = ROOT / "tests"
SEEDS = {
    "skill": [(ROOT / "library" / "skills" / "walk.skill").read_text(), (FX / "graph" / "fixtures" / "skills.skill").read_text(),
              (FX / "interop" / "fixtures" / "every_statement.skill").read_text()],
    "agent": [(FX / "graph" / "fixtures" / "base.agent").read_text(), (ROOT / "library" / "agents" / "A2.agent").read_text()],
    "skl": [(FX / "interop" / "fixtures" / "kick_ut.skl").read_text()],
    "params": [(FX / "interop" / "fixtures" / "kick_ut_params.txt").read_text(), "hip = 3\n[params]\ncrouch = 2\n"],
    "xml": [(FX / "interop" / "fixtures" / "fcp" / "Wave_Right.xml").read_text()],
    "stats": ['{"agent": "Base", "transitions": [{"from": "Stand", "to": "Walk", "count": 3, "falls": 1}]}'],
}
TOKENS = ["(", ")", "-", "+", "*", "/", "$hip", "$crouch", "1e308", "0", "-0", "end", "KEYFRAME 1", "SKILL Stand",
          "LOOP", "MIRROR", "#", "\t", "\ufeff", "é", "[", "]", "{", "}", '"', "=", "->", "<->", "USE", "WITH",
          '"../x.skill"', '"/etc/passwd"', '"**/*.skill"', "INITIAL", "Stand", "Walk", "RANGE", "SIGMA",
          "STARTSTATE", "ENDSTATE", "settar", "wait", "<slot>", "</behavior>", "<!DOCTYPE x>", "&amp;", "\x00"]

line_ops = st.one_of(
    st.tuples(st.just("del"), st.integers(0, 200)),
    st.tuples(st.just("dup"), st.integers(0, 200)),
    st.tuples(st.just("tok"), st.integers(0, 200), st.lists(st.sampled_from(TOKENS), min_size=1, max_size=6)),
    st.tuples(st.just("deep"), st.integers(0, 200), st.sampled_from(["-" * 3000 + "1", "1 + " * 400 + "1",
                                                                     "(" * 2000 + "1" + ")" * 2000, "[" * 5000])),
    st.tuples(st.just("long"), st.integers(0, 200), st.sampled_from(["he1 1 ", "X, ", "nope ", "$x "])),
)


@st.composite
def contents(draw, kind: str) -> bytes:
    if draw(st.integers(0, 9)) == 0:
        return draw(st.binary(max_size=300))
    lines = draw(st.sampled_from(SEEDS[kind])).splitlines()
    for op in draw(st.lists(line_ops, max_size=5)):
        i = op[1] % (len(lines) + 1)
        if op[0] == "del" and lines:
            del lines[i % len(lines)]
        elif op[0] == "dup" and lines:
            lines.insert(i, lines[i % len(lines)])
        elif op[0] == "tok":
            at = lines[i % len(lines)] if lines else ""
            lines.insert(i, " ".join([at] + op[2]) if draw(st.booleans()) else " ".join(op[2]))
        elif op[0] == "deep":
            lines.insert(i, "setTarget he1 " + op[2])
        elif op[0] == "long":
            lines.insert(i, "setTarget " + op[2] * 2000)
    return ("\n".join(lines) + "\n").encode("utf-8", "surrogatepass")


def _digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _run(args) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in args])
        except SystemExit as exc:     # argparse: usage errors only
            rc = exc.code
    return rc, out.getvalue() + err.getvalue()


def commands(d: Path, o: Path):
    s, a, k, p, x, j = d / "f.skill", d / "a.agent", d / "k.skl", d / "p.txt", d / "xml", d / "stats.json"
    return [
        ["lint", s, "--params", p], ["lint", a], ["lint", k, "--params", p], ["lint", d],
        ["fmt", "--check", s],
        ["params", s, "--params", p, "--write", o / "p.toml"],
        ["compile", s, "--params", p, "--format", "json"],
        ["export", s, "--to", "skl", "-o", o / "x.skl"],
        ["export", s, "--to", "fcp-xml", "-o", o / "fcp"],
        ["import", k, "--params", p, "-o", o / "k.skill"],
        ["import", x, "-o", o / "fcp.skill"],
        ["graph", "check", a], ["graph", "render", a, "--stats", j, "-o", o / "a.dot"],
        ["graph", "render", a, "--format", "json"], ["graph", "route", a, "Stand", "Walk"],
        ["decouple", a, "Walk", "--fast", "Walk_FF", "-o", o / "new.agent", "--params", o / "new.toml", "--force"],
        ["fmt", o / "fmt.skill"],
    ]


def _fuzz(tmp_path_factory, files):
    d = tmp_path_factory.mktemp("in")
    o = tmp_path_factory.mktemp("out")
    for name in ("skills.skill", "walk_f.toml"):
        shutil.copy(FX / "graph" / "fixtures" / name, d / name)
    (d / "xml").mkdir()
    for (name, data) in files.items():
        (d / name).write_bytes(data)
    before = _digest(d)
    size = sum(len(v) for v in files.values())
    (o / "fmt.skill").write_bytes(files["f.skill"])
    for args in commands(d, o):
        rc, text = _run(args)
        assert rc in (0, 1, 2), (args, rc, text[-2000:])
        assert "Traceback" not in text, (args, text[-3000:])
        assert len(text) < 200_000 + 30 * size, (args, len(text))
    assert _digest(d) == before, "an input file changed"
    formatted = (o / "fmt.skill").read_bytes()
    if formatted != files["f.skill"]:       # fmt wrote it: it reads back to the same meaning
        from skilldsl.commands.lang import fmt_changes_meaning
        original = files["f.skill"].decode("utf-8").removeprefix("\ufeff")
        assert fmt_changes_meaning(original, formatted.decode("utf-8")) is None


files = st.fixed_dictionaries({
    "f.skill": contents("skill"), "a.agent": contents("agent"), "k.skl": contents("skl"),
    "p.txt": contents("params"), "xml/w.xml": contents("xml"), "stats.json": contents("stats"),
})


@settings(max_examples=4, deadline=None, suppress_health_check=list(HealthCheck))
@given(files)
def test_front_end_commands_on_fuzzed_files(tmp_path_factory, files):
    _fuzz(tmp_path_factory, files)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(files)
def test_front_end_commands_on_many_fuzzed_files(tmp_path_factory, files):
    _fuzz(tmp_path_factory, files)
