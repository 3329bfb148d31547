"""skilldsl optimize / evaluate / compare-algorithms: exit codes, messages, run folders."""

import json

from skilldsl.cli import main
from skilldsl.resources import library_path

KICK = str(library_path("skills", "kick.skill"))


def test_optimize_writes_a_run_folder_and_resume_of_a_finished_run_is_a_no_op(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["optimize", KICK, "--skill", "Kick_L", "--task", "kick", "--budget", "4", "--popsize", "2",
            "--avg", "1", "--workers", "1", "--quiet", "--out", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "answer:" in text and "verdict:" in text and str(out) in text
    s = json.loads((out / "summary.json").read_text())
    assert s["task"] == "kick" and s["evaluations"] == 4 and s["final"]["runs"] == 10
    assert "falls" in s["final"]
    from skilldsl.provenance import git_commit
    assert s["git_commit"] == git_commit()                  # the code that made it (None outside a checkout)
    assert (out / "command.txt").read_text().startswith("skilldsl optimize ")
    assert main(argv) == 2                                   # the folder holds a run: refused
    assert "already holds a run" in capsys.readouterr().err
    lines = (out / "evaluations.jsonl").read_text().count("\n")
    assert main(argv + ["--resume"]) == 0                    # finished: nothing left to do
    assert (out / "evaluations.jsonl").read_text().count("\n") == lines == 24
    assert json.loads((out / "summary.json").read_text())["final"] == s["final"]


def test_optimize_usage_errors(tmp_path, capsys):
    base = ["optimize", KICK, "--task", "kick", "--workers", "1", "--quiet"]
    assert main(base + ["--skill", "Kick_X", "--out", str(tmp_path / "a")]) == 1
    assert "Kick_L" in capsys.readouterr().err
    assert main(base + ["--skill", "Kick_L", "--budget", "1", "--out", str(tmp_path / "b")]) == 2
    assert "smaller than one generation" in capsys.readouterr().err
    assert main(base + ["--skill", "Kick_L", "--resume"]) == 2
    assert "--resume needs --out" in capsys.readouterr().err
    assert main(["optimize", str(tmp_path / "none.skill"), "--skill", "X", "--quiet"]) == 2
    assert main(base + ["--skill", "Kick_L", "--task", "kik", "--out", str(tmp_path / "c")]) == 1
    assert "kick" in capsys.readouterr().err


def test_evaluate_json_and_params_file(tmp_path, capsys):
    p = tmp_path / "p.toml"
    p.write_text("k_swing = 70\n")
    assert main(["evaluate", KICK, "--skill", "Kick_L", "--task", "kick", "--runs", "3", "--workers", "1",
                 "--params", str(p), "--format", "json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["runs"] == 3 and d["params"]["k_swing"] == 70.0 and len(d["per_run"]) == 3
    bad = tmp_path / "bad.txt"
    bad.write_text("k_swing\tabc\n")
    assert main(["evaluate", KICK, "--skill", "Kick_L", "--task", "kick", "--params", str(bad)]) == 1
    assert "not a number" in capsys.readouterr().err


def test_compare_algorithms_draws_figures(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["compare-algorithms", KICK, "--skill", "Kick_L", "--task", "kick", "--budget", "8", "--reps", "1",
            "--popsize", "4", "--avg", "1", "--algos", "cma,rwg", "--configs", "2x1", "--workers", "1",
            "--quiet", "--out", str(out)]
    assert main(argv) == 0
    for f in ("fig3a.png", "fig3b.png", "fig3c.png", "results.json"):
        assert (out / f).exists()
    r = json.loads((out / "results.json").read_text())
    assert [a["algo"] for a in r["algorithms"]] == ["cma", "rwg"]
    assert r["configs"][0]["label"] == "4x2x1"
    mtime = (out / "cma" / "rep0" / "summary.json").stat().st_mtime
    assert main(argv) == 0                                      # finished runs are reused
    assert (out / "cma" / "rep0" / "summary.json").stat().st_mtime == mtime


def test_compare_algorithms_stopped_by_sigterm_keeps_its_runs_and_resumes(tmp_path):
    """SIGTERM (as Ctrl-C) in the middle of a comparison: exit 130 with a message, no traceback
    (the harness turns the interrupt into Interrupted, which the command must catch), the
    interrupted run's checkpoint kept; the same command again finishes from it."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path
    out = tmp_path / "cmp"
    argv = [sys.executable, "-m", "skilldsl", "compare-algorithms", KICK, "--skill", "Kick_L", "--task", "kick",
            "--budget", "160", "--reps", "1", "--popsize", "4", "--avg", "1", "--algos", "cma", "--workers", "1",
            "--out", str(out)]
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                         env=env)
    ck = out / "cma" / "rep0" / "checkpoint.json"
    t0 = time.time()
    while time.time() - t0 < 120 and not ck.exists():
        time.sleep(0.2)
    time.sleep(1.0)
    os.killpg(p.pid, signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err and "interrupted; finished runs are kept" in err, err
    assert ck.exists() and not (out / "results.json").exists()
    done = subprocess.run(argv + ["--quiet"], capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    r = json.loads((out / "results.json").read_text())
    assert r["algorithms"][0]["algo"] == "cma" and r["algorithms"][0]["reps"] == 1
