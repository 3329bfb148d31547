"""optimize / evaluate / compare-algorithms: bad numbers are located usage errors (exit 2, no
traceback), parameter files for another skill are warned about, JSON output is strict JSON,
every option has help, and compare-algorithms adds to OUT instead of clobbering it."""

import json

import pytest

from skilldsl.cli import build_parser, main
from skilldsl.resources import library_path

KICK = str(library_path("skills", "kick.skill"))
WALK = str(library_path("skills", "walk.skill"))
BASE = ["--skill", "Kick_L", "--task", "kick", "--workers", "1", "--quiet"]


@pytest.mark.parametrize("cmd, extra, option", [
    ("optimize", ["--seed", "-1"], "--seed"),
    ("evaluate", ["--seed", "-1"], "--seed"),
    ("compare-algorithms", ["--seed", "-1"], "--seed"),
    ("optimize", ["--sigma0", "0"], "--sigma0"),
    ("optimize", ["--sigma0", "nan"], "--sigma0"),
    ("optimize", ["--sigma0", "inf"], "--sigma0"),
    ("optimize", ["--sigma0", "-1"], "--sigma0"),
    ("optimize", ["--popsize", "0"], "--popsize"),
    ("optimize", ["--finalists", "-1"], "--finalists"),
    ("optimize", ["--finalists", "two"], "--finalists"),
    ("optimize", ["--eval-timeout", "-2"], "--eval-timeout"),
    ("evaluate", ["--runs", "0"], "--runs"),
    ("compare-algorithms", ["--reps", "0"], "--reps"),
    ("optimize", ["--workers", "0"], "--workers"),
])
def test_bad_numbers_are_usage_errors(tmp_path, capsys, cmd, extra, option):
    assert main([cmd, KICK, *BASE, "--out" if cmd != "evaluate" else "--format", str(tmp_path / "o")
                 if cmd != "evaluate" else "text", *extra]) == 2
    err = capsys.readouterr().err
    assert option in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_cma_with_a_population_of_one_is_refused(tmp_path, capsys):
    assert main(["optimize", KICK, *BASE, "--popsize", "1", "--budget", "4", "--avg", "1",
                 "--out", str(tmp_path / "o")]) == 2
    assert "population of at least 2" in capsys.readouterr().err


@pytest.mark.parametrize("configs, message", [("0x0", "at least 2"), ("1x1", "at least 2"),
                                              ("30x10", "no configuration fits")])
def test_compare_configs_that_cannot_run_are_refused(tmp_path, capsys, configs, message):
    assert main(["compare-algorithms", KICK, *BASE, "--budget", "8", "--configs", configs,
                 "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_a_params_file_for_another_skill_is_warned_about(tmp_path, capsys):
    other = tmp_path / "walk.toml"
    other.write_text("[params]\nw_step = 3\nw_lift = 2\n")
    assert main(["evaluate", KICK, *BASE, "--runs", "1", "--params", str(other)]) == 0
    err = capsys.readouterr().err
    assert "P021" in err and "another skill" in err and "w_step" in err
    assert main(["optimize", KICK, *BASE, "--budget", "2", "--popsize", "2", "--avg", "1",
                 "--params", str(other), "--out", str(tmp_path / "o")]) == 0
    assert "P021" in capsys.readouterr().err


def test_evaluate_json_is_strict_json(capsys, monkeypatch):
    import skilldsl.optimize as opt

    def fake(task, values, **kw):
        return {"mean": float("nan"), "stderr": 0.0, "runs": 1, "failed": 0, "pitch_mean_deg": float("inf"),
                "per_run": [float("nan")]}
    monkeypatch.setattr(opt, "evaluate", fake)
    assert main(["evaluate", KICK, *BASE, "--runs", "1", "--format", "json"]) == 0
    out = capsys.readouterr().out
    d = json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in JSON output"))
    assert d["mean"] is None and d["per_run"] == [None] and d["verdict"]


def _actions(parser):
    import argparse
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            yield from ((name, sp) for name, sp in a.choices.items())


@pytest.mark.parametrize("cmd", ["optimize", "evaluate", "compare-algorithms", "sim", "render", "view"])
def test_every_option_has_help(cmd):
    sub = dict(_actions(build_parser()))[cmd]
    missing = [a.dest for a in sub._actions if a.help is None]
    assert not missing, f"{cmd}: options without help: {missing}"
    task = next((a for a in sub._actions if a.dest == "task"), None)
    if task is not None:
        assert "walk_front (default" in task.help


def test_optimize_prints_each_re_evaluation_run(tmp_path, capsys):
    assert main(["optimize", KICK, *BASE, "--budget", "2", "--popsize", "2", "--avg", "1",
                 "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "re-evaluation runs" in out and "heading" in out and "sideways" in out
    assert sum(1 for line in out.splitlines() if line.strip()[:2].strip().isdigit()) >= 10
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert len(s["final"]["per_run_gait"]) == 10 and "turn_deg" in s["final"]["per_run_gait"][0]


def test_eval_timeout_default_matches_the_harness():
    from skilldsl.commands.optimize import EVAL_TIMEOUT as cli
    from skilldsl.optimize.harness import EVAL_TIMEOUT as harness
    assert cli == harness


def test_compare_says_which_configurations_it_skips(tmp_path, capsys, monkeypatch):
    import skilldsl.optimize.compare as cmp

    def fake(task, space, **kw):
        return {"algorithms": [], "configs": [], "figures": []}
    monkeypatch.setattr(cmp, "compare_algorithms", fake)
    assert main(["compare-algorithms", KICK, *BASE, "--budget", "40", "--algos", "cma", "--configs",
                 "--out", str(tmp_path / "c")]) == 0
    err = capsys.readouterr().err
    assert "--configs 30x2 skipped" in err and "--configs 15x10 skipped" in err and "30x1 skipped" not in err


def test_the_runs_table_shows_only_what_the_task_measures(capsys):
    from skilldsl.commands.optimize import _print_runs
    _print_runs({"per_run_gait": [{"fitness": 0.9, "fell": False, "lateral_m": None, "turn_deg": None},
                                  {"fitness": 0.0, "fell": True}]}, "", "the answer's re-evaluation")
    out = capsys.readouterr().out
    assert "fell" in out and "sideways" not in out and "heading" not in out and " m" not in out
    _print_runs({"heading_limit_deg": 45, "per_run_gait": [
        {"fitness": 10.9, "fell": False, "lateral_m": 0.31, "lateral_drift_m": 0.2, "turn_deg": -50.0}]}, "m", "x")
    out = capsys.readouterr().out
    assert "sideways" in out and "+0.31 m" in out and "-50.0°  veers" in out
