"""Issue 12, front end: fmt keeps meaning, writers never destroy inputs, located errors instead of
tracebacks, bounded output, and no silent wrong answers. Each test reproduces one defect."""

import json
import os
import stat
from pathlib import Path

import pytest

from skilldsl.cli import main
from skilldsl.diagnostics import error, render_all
from skilldsl.lang import load_file, load_text
from skilldsl.lang.fmt import format_text
from skilldsl.span import Span

ROOT = Path(__file__).resolve().parents[2]
KICK_SKL = ROOT / "tests" / "interop" / "fixtures" / "kick_ut.skl"
KICK_PARAMS = ROOT / "tests" / "interop" / "fixtures" / "kick_ut_params.txt"


def run(*args):
    return main([str(a) for a in args])


def skill(body: str, wait="0.1") -> str:
    return f"SKILL A\nKEYFRAME 1\n{body}\nwait {wait}\n"


def codes(mod):
    return [d.code for d in mod.diagnostics]


# -- Severe 2: fmt keeps the meaning -------------------------------------------------------------

def test_fmt_keeps_parenthesised_range_bound(tmp_path, capsys):
    f = tmp_path / "q.skill"
    f.write_text("PARAM $q = 0 RANGE (-2 * 30) 60\n\nSKILL A\nKEYFRAME 1\nsetTarget he1 $q\nwait 0.1\n")
    assert run("fmt", f) == 0
    mod = load_file(f)
    assert mod.ok, render_all(mod.diagnostics)
    assert mod.params["q"].lo == -60 and mod.params["q"].hi == 60


@pytest.mark.parametrize("line", [
    "PARAM $q = 0 RANGE (-2 * 30) (2 * 30)",
    "PARAM $q = 0 RANGE (-60) (60 / 1)",
    "PARAM $q = -(1 + 2) RANGE -120 -1 SIGMA (1 + 1) UNIT deg",
    "PARAM $q = 1 - -2 RANGE (1 - 2) (3 * -2 + 10)",
])
def test_fmt_param_lines_read_back(line):
    text = f"{line}\n\nSKILL A\nKEYFRAME 1\nsetTarget he1 $q\nwait 0.1\n"
    before = load_text(text)
    assert before.ok, render_all(before.diagnostics)
    after = load_text(format_text(text))
    assert after.ok, format_text(text)
    assert after.params.to_list() == before.params.to_list()


def test_fmt_refuses_to_write_what_it_cannot_read_back(tmp_path, monkeypatch, capsys):
    import skilldsl.commands.lang as lang_cmd
    f = tmp_path / "a.skill"
    text = skill("setTarget he1 (1 + 2)")
    f.write_text(text)
    monkeypatch.setattr(lang_cmd, "format_text", lambda t, file="": t.replace("(1 + 2)", "1 +"))
    assert run("fmt", f) == 1
    assert f.read_text() == text
    assert "not written" in capsys.readouterr().err


def test_fmt_drops_a_bom_and_readers_accept_it(tmp_path):
    f = tmp_path / "b.skill"
    f.write_bytes("\ufeff".encode() + skill("setTarget he1 3").encode())
    assert load_file(f).ok
    assert run("lint", f) == 0
    assert run("fmt", f) == 0
    assert not f.read_bytes().startswith(b"\xef\xbb\xbf")
    p = tmp_path / "p.txt"
    p.write_bytes(b"\xef\xbb\xbfq\t3\n")
    from skilldsl.lang.paramfile import read_params
    values, diags = read_params(p)
    assert values == {"q": 3.0} and not diags


# -- Severe 3: outputs never destroy inputs ----------------------------------------------------

def _skill_file(tmp_path, name="s.skill"):
    f = tmp_path / name
    f.write_text("PARAM $q = 3 RANGE 0 10\n\nSKILL A\n\nKEYFRAME 1\nsetTarget he1 $q\nwait 0.1\n")
    return f


def test_params_write_onto_the_skill_is_refused(tmp_path, capsys):
    f = _skill_file(tmp_path)
    before = f.read_text()
    assert run("params", f, "--write", f) == 2
    assert f.read_text() == before
    assert "input" in capsys.readouterr().err


def test_params_write_onto_a_link_to_the_skill_is_refused(tmp_path):
    f = _skill_file(tmp_path)
    link = tmp_path / "link.txt"
    link.symlink_to(f)
    before = f.read_text()
    assert run("params", f, "--write", link) == 2
    assert f.read_text() == before


def test_params_write_onto_its_parameter_file_is_refused(tmp_path):
    f = _skill_file(tmp_path)
    p = tmp_path / "p.txt"
    p.write_text("q\t4\n")
    assert run("params", f, "--params", p, "--write", p) == 2
    assert p.read_text() == "q\t4\n"


def test_export_onto_its_input_is_refused(tmp_path):
    f = _skill_file(tmp_path)
    before = f.read_text()
    assert run("export", f, "--to", "skl", "-o", f) == 2
    assert run("export", f, "--to", "skl", "-o", tmp_path / "x.skl", "--params-out", f) == 2
    assert f.read_text() == before
    assert not (tmp_path / "x.skl").exists()


def test_import_onto_its_inputs_is_refused(tmp_path):
    skl = tmp_path / "k.skl"
    skl.write_text(KICK_SKL.read_text())
    p = tmp_path / "k.txt"
    p.write_text(KICK_PARAMS.read_text())
    assert run("import", skl, "--params", p, "-o", skl) == 2
    assert run("import", skl, "--params", p, "-o", p) == 2
    assert skl.read_text() == KICK_SKL.read_text() and p.read_text() == KICK_PARAMS.read_text()


def test_export_params_out_folder_writes_nothing(tmp_path):
    f = _skill_file(tmp_path)
    d = tmp_path / "dir"
    d.mkdir()
    assert run("export", f, "--to", "skl", "-o", tmp_path / "x.skl", "--params-out", d) == 2
    assert not (tmp_path / "x.skl").exists()


def test_written_files_honour_the_umask(tmp_path):
    f = _skill_file(tmp_path)
    old = os.umask(0o022)
    try:
        assert run("params", f, "--write", tmp_path / "p.toml") == 0
        assert run("export", f, "--to", "skl", "-o", tmp_path / "x.skl") == 0
    finally:
        os.umask(old)
    for out in ("p.toml", "x.skl", "x_params.txt"):
        assert stat.S_IMODE((tmp_path / out).stat().st_mode) == 0o644, out


# -- Severe 4 (lint part): waits are bounded ----------------------------------------------------

def test_huge_wait_is_an_error():
    mod = load_text(skill("setTarget he1 3", "1e308"))
    assert "E143" in codes(mod) and not mod.ok


def test_long_wait_is_a_warning():
    mod = load_text(skill("setTarget he1 3", "30"))
    assert mod.ok and "W144" in codes(mod)


def test_wait_at_the_defaults_is_bounded():
    mod = load_text("PARAM $w = 1000 RANGE 0.1 2000 UNIT s\n" + skill("setTarget he1 3", "$w"))
    assert "E143" in codes(mod)


def test_overflowing_wait_is_an_error():
    mod = load_text(skill("setTarget he1 3", "1e200 * 1e200"))
    assert not mod.ok


# -- Tracebacks -> located errors --------------------------------------------------------------

DEEP = ["setTarget he1 " + " + ".join(["1"] * 500), "setTarget he1 " + "-" * 5000 + "1",
        "setTarget he1 " + "-(" * 2000 + "1" + ")" * 2000, "setTarget he1 " + "1 * " * 999 + "1"]


def test_deep_parentheses_alone_are_fine(tmp_path, capsys):
    f = tmp_path / "p.skill"
    f.write_text(skill("setTarget he1 " + "(" * 3000 + "1" + ")" * 3000))
    assert run("lint", f) == 0
    capsys.readouterr()
    assert run("compile", f, "--format", "json") == 0
    out = json.loads(capsys.readouterr().out)
    assert 1.0 in out["skills"][0]["keyframes"][0]["targets"].values()


@pytest.mark.parametrize("line", DEEP, ids=["plus", "minus", "negparens", "times"])
def test_deep_expressions_give_a_located_error(tmp_path, line, capsys):
    f = tmp_path / "d.skill"
    f.write_text(skill(line))
    assert run("lint", f) == 1
    out = capsys.readouterr().out
    assert "E005" in out and "d.skill:3:" in out
    for cmd in (["compile", f], ["params", f], ["export", f, "--to", "skl"]):
        assert run(*cmd) == 1, cmd
    assert run("fmt", f) == 0            # lines that do not parse are kept as they are
    capsys.readouterr()


def test_deep_expression_in_a_param_default():
    mod = load_text("PARAM $q = " + " + ".join(["1"] * 500) + "\n" + skill("setTarget he1 $q"))
    assert "E005" in codes(mod)


def test_deep_expressions_in_skl(tmp_path, capsys):
    f = tmp_path / "d.skl"
    f.write_text("STARTSKILL A\nSTARTSTATE\nsettar he1 (" + " + ".join(["1"] * 500) + ") end\nwait 0.1 end\n"
                 "ENDSTATE\nENDSKILL\n")
    assert run("lint", f) == 1
    assert "E005" in capsys.readouterr().out
    assert run("import", f) == 1
    g = tmp_path / "e.skl"
    g.write_text("STARTSKILL A\nSTARTSTATE\nsettar he1 " + "-" * 5000 + "1 end\nwait 0.1 end\nENDSTATE\nENDSKILL\n")
    assert run("lint", g) == 1
    assert run("import", g) == 1


def test_division_by_zero_in_a_param_default(tmp_path, capsys):
    text = "PARAM $p = (1/0) RANGE 0 20\n" + skill("setTarget he1 $p")
    mod = load_text(text)
    assert not mod.ok and "E160" in codes(mod)
    f = tmp_path / "z.skill"
    f.write_text(text)
    for cmd in (["lint", f], ["compile", f], ["params", f], ["export", f, "--to", "skl"]):
        assert run(*cmd) == 1, cmd


@pytest.mark.parametrize("decl", ["PARAM $p = 1 RANGE (1/0) 20", "PARAM $p = 1 RANGE 0 20 SIGMA (2/0)",
                                  "PARAM $p = 1e200 * 1e200 RANGE 0 20"])
def test_bad_constants_in_param_lines(decl):
    mod = load_text(decl + "\n" + skill("setTarget he1 $p"))
    assert not mod.ok


# -- Silent wrong answers ----------------------------------------------------------------------

def test_compile_and_export_warn_of_a_parameter_file_for_another_skill(tmp_path, capsys):
    f = _skill_file(tmp_path)
    p = tmp_path / "other.txt"
    p.write_text("lhip1\t3\n")
    assert run("compile", f, "--params", p) == 0
    assert "P020" in capsys.readouterr().err
    assert run("export", f, "--to", "skl", "--params", p) == 0
    assert "P020" in capsys.readouterr().err


def test_compile_warns_of_a_parameter_file_for_another_skill_of_the_file(tmp_path, capsys):
    f = tmp_path / "two.skill"
    f.write_text("SKILL A\nPARAM $a = 1\nKEYFRAME 1\nsetTarget he1 $a\nwait 0.1\n\n\n"
                 "SKILL B\nPARAM $b = 1\nKEYFRAME 1\nsetTarget he1 $b\nwait 0.1\n")
    p = tmp_path / "b.txt"
    p.write_text("b\t3\n")
    assert run("compile", f, "--skill", "A", "--params", p) == 0
    assert "P020" in capsys.readouterr().err


def test_duplicate_keys_in_ut_parameter_files_warn():
    from skilldsl.lang.paramfile import parse_ut
    values, diags = parse_ut("q\t1\nr\t2\nq\t3\n", "p.txt")
    assert values["q"] == 3.0
    assert [d.code for d in diags] == ["P005"] and diags[0].span.line == 3


def test_a_file_that_is_not_a_parameter_file_is_not_echoed(tmp_path, capsys):
    f = _skill_file(tmp_path)
    p = tmp_path / "passwd"
    p.write_text("".join(f"user{i}:x:{i}:{i}:SECRET-{i}:/home/u{i}:/bin/sh\n" for i in range(20)))
    assert run("lint", f, "--params", p) == 1
    out = capsys.readouterr()
    assert "P006" in out.out and "SECRET" not in out.out + out.err


def test_unreadable_files_exit_2_everywhere(tmp_path, capsys):
    f = tmp_path / "bin.skill"
    f.write_bytes(b"\xff\xfe\x00 not utf-8")
    for cmd in (["lint", f], ["fmt", f], ["params", f], ["compile", f], ["export", f, "--to", "skl"]):
        assert run(*cmd) == 2, cmd
    g = tmp_path / "bin.skl"
    g.write_bytes(b"\xff\xfe\x00")
    assert run("lint", g) == 2
    assert run("import", g) == 2
    ok = _skill_file(tmp_path)
    assert run("compile", ok, "--params", tmp_path / "missing.txt") == 2
    capsys.readouterr()


# -- 6: bounded output -------------------------------------------------------------------------

def test_a_diagnostic_shows_a_window_of_a_long_line():
    line = "x" * 36000 + " BAD " + "y" * 36000
    d = error("E001", "unexpected", Span("f.skill", 1, 36002, 1, 36005), None, line)
    out = d.render()
    assert len(out) < 400 and "BAD" in out
    caret_line = out.splitlines()[-1]
    src_line = out.splitlines()[-2]
    assert src_line[caret_line.index("^"):].startswith("BAD")


def test_diagnostics_are_capped_per_file(tmp_path, capsys):
    f = tmp_path / "many.skill"
    f.write_text("SKILL A\nKEYFRAME 1\n" + "setTarget nope 1\n" * 500 + "wait 0.1\n")
    assert run("lint", f) == 1
    out = capsys.readouterr().out
    assert out.count("E120") <= 60
    assert "more" in out and "500 error(s)" in out
    assert run("lint", "--format", "json", f) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["errors"] == 500 and len(data["diagnostics"]) <= 60 and data["omitted"] > 0


def test_long_line_lint_output_is_linear(tmp_path, capsys):
    f = tmp_path / "long.skill"
    f.write_text("SKILL A\nKEYFRAME 1\nsetTarget " + "he1 1 " * 6000 + "\nwait 0.1\n")
    run("lint", f)
    out = capsys.readouterr().out
    assert len(out) < 20 * f.stat().st_size


def test_a_one_line_fcp_file_gives_bounded_output(tmp_path, capsys):
    moves = "".join(f'<move id="99" angle="{i}"/>' for i in range(10000))
    x = tmp_path / "big.xml"
    x.write_text(f'<behavior description="x"><slot delta="0.1">{moves}</slot></behavior>')
    assert run("import", x) == 1
    out = capsys.readouterr()
    assert len(out.out + out.err) < 50 * 1024
