"""skilldsl import / export / lint on the command line: files written, exit codes, no tracebacks."""

import json
import subprocess
import sys

import pytest

from skilldsl.cli import main
from skilldsl.lang import load_file


def run(*args):
    return main([str(a) for a in args])


def test_skl_import_export_round_trip(fixtures, tmp_path, capsys, same_ir):
    skill = tmp_path / "kick.skill"
    assert run("import", fixtures / "kick_ut.skl", "--params", fixtures / "kick_ut_params.txt", "-o", skill) == 0
    assert "X101" in capsys.readouterr().err                       # IK: warned, not dropped
    assert run("lint", skill) == 0
    skl = tmp_path / "out" / "kick.skl"
    assert run("export", skill, "--to", "skl", "-o", skl, "--params-out", tmp_path / "p.txt") == 0
    assert (tmp_path / "p.txt").read_text().splitlines()[1:] == ["kick_shift\t8", "kick_back\t-20",
                                                                 "kick_wait\t0.12", "kick_pitch\t5"]
    again = tmp_path / "again.skill"
    assert run("import", skl, "--params", tmp_path / "p.txt", "-o", again) == 0
    a, b = load_file(skill), load_file(again)
    for name in a.skills:
        assert same_ir(a.skills[name].compile(), b.skills[name].compile()) is None


def test_export_default_params_file_and_stdout(fixtures, tmp_path, capsys):
    src = fixtures / "every_statement.skill"
    assert run("export", src, "--to", "skl", "-o", tmp_path / "e.skl") == 0
    assert (tmp_path / "e_params.txt").exists()
    capsys.readouterr()
    assert run("export", src, "--to", "skl") == 0
    out = capsys.readouterr()
    assert out.out.startswith("# Our own fixture") and "--params-out" in out.err


def test_export_uses_parameter_values(fixtures, tmp_path):
    p = tmp_path / "v.txt"
    p.write_text("hip\t50\n")
    assert run("export", fixtures / "every_statement.skill", "--params", p, "--to", "skl", "-o", tmp_path / "e.skl") == 0
    assert "hip\t50" in (tmp_path / "e_params.txt").read_text()


def test_xml_import_export(fixtures, tmp_path, same_ir):
    out = tmp_path / "fcp.skill"
    assert run("import", fixtures / "fcp", "-o", out) == 0
    assert run("export", out, "--to", "fcp-xml", "-o", tmp_path / "xml") == 0
    assert sorted(p.name for p in (tmp_path / "xml").iterdir()) == ["Wave_Right.xml", "squat_2.xml"]
    assert run("import", tmp_path / "xml" / "Wave_Right.xml", "-o", tmp_path / "w.skill") == 0
    a, b = load_file(out), load_file(tmp_path / "w.skill")
    assert same_ir(a.skills["Wave_Right"].compile(), b.skills["Wave_Right"].compile()) is None
    assert run("export", fixtures / "linear_wave.skill", "--to", "fcp-xml", "--skill", "Wave_R",
               "-o", tmp_path / "one") == 0
    assert [p.name for p in (tmp_path / "one").iterdir()] == ["Wave_R.xml"]


def test_errors_write_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.skl"
    bad.write_text("STARTSKILL A\nSTARTSTATE\nsettar EFF_LL3 $x end\nwait 0.1 end\nENDSTATE\nENDSKILL\n")
    out = tmp_path / "a.skill"
    assert run("import", bad, "-o", out) == 1
    assert not out.exists()
    err = capsys.readouterr().err
    assert "bad.skl:3:16: error[X030]: no parameter file defines $x" in err and "nothing written" in err
    badxml = tmp_path / "b.xml"
    badxml.write_text("<behavior><slot delta='1'>")
    assert run("import", badxml, "-o", out) == 1 and not out.exists()
    badskill = tmp_path / "b.skill"
    badskill.write_text("SKILL A\nKEYFRAME 1\nsetTarget llj9 1\n")
    assert run("export", badskill, "--to", "skl", "-o", tmp_path / "b.skl") == 1
    assert not (tmp_path / "b.skl").exists()


def test_usage_errors(fixtures, tmp_path, capsys):
    assert run("import", tmp_path / "none.skl") == 2
    assert run("import", fixtures / "every_statement.skill") == 2
    assert run("import", fixtures / "kick_ut.skl", fixtures / "fcp") == 2
    assert run("export", fixtures / "linear_wave.skill", "--to", "fcp-xml") == 2      # needs -o DIR
    assert run("export", fixtures / "linear_wave.skill", "--to", "fcp-xml", "--skill", "Nope", "-o", tmp_path) == 2
    assert run("export", tmp_path / "none.skill", "--to", "skl") == 2
    empty = tmp_path / "empty"
    empty.mkdir()
    assert run("import", empty) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_lint_reads_skl_with_params(fixtures, capsys):
    assert run("lint", fixtures / "kick_ut.skl", "--params", fixtures / "kick_ut_params.txt") == 0
    assert run("lint", fixtures / "kick_ut.skl") == 1
    capsys.readouterr()
    assert run("lint", "--format", "json", fixtures / "kick_ut.skl") == 1
    out = json.loads(capsys.readouterr().out)
    assert {d["code"] for d in out["diagnostics"]} == {"X030", "X101"}


def test_front_end_imports_no_simulator(fixtures):
    code = ("import sys; from skilldsl.cli import main; rc = main(['lint', sys.argv[1], '--params', sys.argv[2]]); "
            "import skilldsl.interop.fcp, skilldsl.interop.skl_writer, skilldsl.commands.interop; "
            "bad = [m for m in ('mujoco', 'cma', 'matplotlib') if m in sys.modules]; print(bad); "
            "sys.exit(rc if not bad else 3)")
    r = subprocess.run([sys.executable, "-c", code, str(fixtures / "kick_ut.skl"), str(fixtures / "kick_ut_params.txt")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.slow
def test_import_optimise_export(fixtures, tmp_path):
    """UT files in, a (tiny) optimisation here, UT files out with the optimised values."""
    skill = tmp_path / "kick.skill"
    assert run("import", fixtures / "kick_ut.skl", "--params", fixtures / "kick_ut_params.txt", "-o", skill) == 0
    out = tmp_path / "run"
    assert run("optimize", skill, "--skill", "KICK_LEFT_LEG", "--task", "kick", "--budget", 8, "--popsize", 4,
               "--avg", 1, "--workers", 1, "--out", out, "-q") in (0, 1)
    best = out / "best_params.txt"
    assert best.exists()
    assert run("export", skill, "--params", best, "--to", "skl", "-o", tmp_path / "opt.skl") == 0
    from skilldsl.lang.paramfile import read_params
    want, _ = read_params(best)
    got, _ = read_params(tmp_path / "opt_params.txt")
    assert {k: got[k] for k in want} == want and got["kick_pitch"] == 5
