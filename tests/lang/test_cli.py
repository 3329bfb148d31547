"""The command line: exit codes, JSON output, fmt --check."""

import json
import subprocess
import sys
from pathlib import Path

from skilldsl.cli import main

ROOT = Path(__file__).resolve().parents[2]


def run(*args):
    return main(list(args))


def test_lint_library_is_clean(capsys):
    assert run("lint", str(ROOT / "library" / "skills"), str(ROOT / "examples")) == 0
    assert "0 error(s)" in capsys.readouterr().out


def test_lint_exit_codes(tmp_path, capsys):
    bad = tmp_path / "bad.skill"
    bad.write_text("SKILL A\nKEYFRAME 1\nsetTarget llj9 3\nwait 1\n")
    assert run("lint", str(bad)) == 1
    warn = tmp_path / "warn.skill"
    warn.write_text("SKILL A\nKEYFRAME 1\nsetTarget llj3 3\n")
    assert run("lint", str(warn)) == 0
    assert run("lint", "--werror", str(warn)) == 1
    assert run("lint", str(tmp_path / "missing.skill")) == 2
    capsys.readouterr()
    assert run("lint", "--format", "json", str(bad)) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["errors"] == 1 and out["diagnostics"][0]["line"] == 3


def test_params_and_compile_json(capsys, tmp_path):
    walk = str(ROOT / "library" / "skills" / "walk.skill")
    assert run("params", walk, "--skill", "WalkFront_S", "--format", "json") == 0
    params = json.loads(capsys.readouterr().out)["params"]
    assert len(params) == 12 and set(params[0]) == {"name", "default", "lo", "hi", "sigma", "unit"}
    out = tmp_path / "p.toml"
    assert run("params", walk, "--skill", "WalkFront_S", "--write", str(out)) == 0
    capsys.readouterr()
    assert run("compile", walk, "--skill", "WalkFront_S", "--params", str(out), "--format", "json") == 0
    ir = json.loads(capsys.readouterr().out)
    (skill,) = ir["skills"]
    assert skill["name"] == "WalkFront_S" and skill["loop"] is True and len(skill["keyframes"]) == 4
    assert set(skill["keyframes"][0]) >= {"targets", "scales", "wait"}
    assert "llj3" in skill["keyframes"][0]["targets"]
    assert run("compile", walk, "--skill", "Nope") == 2


def test_fmt_check(tmp_path):
    f = tmp_path / "a.skill"
    f.write_text("skill A\nkeyframe 1\nwait 1\n")
    assert run("fmt", "--check", str(f)) == 1
    assert run("fmt", str(f)) == 0
    assert run("fmt", "--check", str(f)) == 0


def test_lint_in_a_fresh_process_imports_no_simulator():
    code = ("import sys; from skilldsl.cli import main; rc = main(['lint', sys.argv[1]]); "
            "bad = [m for m in ('mujoco', 'cma', 'matplotlib') if m in sys.modules]; "
            "print(bad); sys.exit(rc if not bad else 3)")
    r = subprocess.run([sys.executable, "-c", code, str(ROOT / "library" / "skills")], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
