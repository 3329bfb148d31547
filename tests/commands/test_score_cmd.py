"""skilldsl score: summary figures, the run folder (trials.jsonl, resume, stats.json, pictures),
pre-flight errors; one end-to-end run of the real trial at a short cap.

The trials here are ScoreTrial values built by hand (data), not a simulator stand-in: every
part but score_trial itself is exercised on them."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from skilldsl.cli import main
from skilldsl.commands import score as cmd
from skilldsl.resources import library_path
from skilldsl.tasks import score as score_mod
from skilldsl.tasks import score_outputs as so
from skilldsl.tasks.score import ScoreTrial, summarise

A0 = Path(library_path("agents", "A0.agent"))
BEHAVIOUR = Path(library_path("behaviours", "drive_ball_to_goal.toml"))
PNG = b"\x89PNG\r\n\x1a\n"


def trial(seed: int, time_s: float = 40.0, outcome: str = "goal", *, falls: int = 0, record: bool = False):
    tr = ScoreTrial(seed, time_s, outcome, falls=falls, kicks=2, kick_ins=seed % 2, sim_seconds=time_s,
                    wall_seconds=time_s / 50,
                    time_in={"Stand": 5.0, "WalkFront_S": time_s - 8.0, "GetUp_Front": 3.0},
                    transitions={("Stand", "WalkFront_S"): 3, ("WalkFront_S", "Stand"): 2,
                                 ("WalkFront_S", "GetUp_Front"): 1, ("GetUp_Front", "Stand"): 1},
                    edge_falls={("Stand", "WalkFront_S"): falls},
                    log=[(0.5, "Stand", "WalkFront_S", "behaviour"), (10.0, "WalkFront_S", "GetUp_Front", "fall"),
                         (13.0, "GetUp_Front", "Stand", "finished")],
                    fall_log=[(9.9, "WalkFront_S", "front", ("Stand", "WalkFront_S"))] * falls)
    if record:
        n = int(time_s / score_mod.PATH_PERIOD) + 1
        u = np.linspace(0.0, 1.0, n)
        tr.path = np.c_[-1 + 9.5 * u, 0.6 * np.sin(4 * u + seed), 30 * np.sin(3 * u)]
        tr.ball_path = np.c_[9.3 * u, 0.4 * np.sin(4 * u + seed)]
    return tr


@pytest.fixture
def fixed_digest(monkeypatch):
    """The library's files are not this test's: a digest that does not change while they do."""
    monkeypatch.setattr(cmd, "agent_digest", lambda agent: f"digest-of-{agent.name}")


@pytest.fixture
def no_simulation(monkeypatch):
    """Any call of the real trial fails the test: these commands must not simulate."""
    def forbidden(*a, **k):
        raise AssertionError("score_trial was called")
    monkeypatch.setattr(score_mod, "score_trial", forbidden)


def _agent_text() -> str:
    """A0's text with its behaviour file named by absolute path (so it loads from tmp_path)."""
    text = A0.read_text()
    return text.replace('"../behaviours/drive_ball_to_goal.toml"', json.dumps(str(BEHAVIOUR)))


# -- summarise, JSON ---------------------------------------------------------------------------

def test_summarise_figures():
    trials = [trial(0, 30.0, falls=1), trial(1, 50.0), trial(2, 300.0, "cap", falls=2), trial(3, 300.0, "stuck")]
    s = summarise(trials)
    times = np.array([30.0, 50.0, 300.0, 300.0])
    assert s["runs"] == 4 and s["goals"] == 2 and s["caps"] == 2 and s["stuck"] == 1 and s["own_goals"] == 0
    assert s["falls"] == 3 and s["falls_per_trial"] == pytest.approx(0.75)
    assert s["mean_s"] == pytest.approx(times.mean())
    assert s["stderr_s"] == pytest.approx(times.std(ddof=1) / 2)
    assert s["median_s"] == pytest.approx(175.0) and s["min_s"] == 30.0 and s["max_s"] == 300.0
    assert list(s["share"])[0] == "WalkFront_S" and sum(s["share"].values()) == pytest.approx(1.0)
    top = s["transitions"][0]
    assert (top["from"], top["to"], top["count"], top["falls"]) == ("Stand", "WalkFront_S", 12, 3)
    one = summarise([trial(0)])
    assert one["runs"] == 1 and math.isnan(one["stderr_s"])


def test_jsonl_round_trip_keeps_every_field_and_the_paths():
    for tr in (trial(3, 41.234, falls=2, record=True), trial(4, 300.0, "own_goal")):
        line = json.dumps(cmd._clean(tr.to_json(paths=True)), allow_nan=False)
        back = ScoreTrial.from_json(json.loads(line))
        assert (back.seed, back.time_s, back.outcome, back.falls, back.kicks, back.kick_ins) == \
            (tr.seed, round(tr.time_s, 3), tr.outcome, tr.falls, tr.kicks, tr.kick_ins)
        assert back.transitions == tr.transitions and back.time_in == pytest.approx(tr.time_in)
        assert {k: v for k, v in back.edge_falls.items() if v} == {k: v for k, v in tr.edge_falls.items() if v}
        assert back.log == tr.log and back.fall_log == tr.fall_log
        if tr.path is None:
            assert back.path is None
        else:
            assert back.path.shape == tr.path.shape and np.allclose(back.path, tr.path, atol=1e-3)
            assert np.allclose(back.ball_path, tr.ball_path, atol=1e-3)


# -- the run folder --------------------------------------------------------------------------

def _write_run(out: Path, trials, *, agent=A0, seed=0, cap=300.0, broken_tail: str | None = None):
    """A run folder as `skilldsl score` leaves it after an interruption."""
    a, _ = cmd.preflight(str(agent))
    out.mkdir(parents=True, exist_ok=True)
    meta = {"agent": a.name, "agent_file": str(agent), "agent_digest": cmd.agent_digest(a), "seed": seed,
            "cap_s": cap, "truth": False, "runs": 10}
    (out / "run.json").write_text(json.dumps(meta))
    text = "".join(json.dumps(cmd._clean(t.to_json(paths=t.path is not None))) + "\n" for t in trials)
    (out / "trials.jsonl").write_text(text + (broken_tail or ""))


def test_read_trials_drops_a_broken_last_line_and_refuses_a_damaged_middle(tmp_path):
    p = tmp_path / "trials.jsonl"
    good = [json.dumps(trial(i).to_json()) for i in range(3)]
    p.write_text("\n".join(good) + "\n" + good[0][: len(good[0]) // 2])        # cut off mid-write
    kept, dropped = cmd.read_trials(p)
    assert [t.seed for t in kept] == [0, 1, 2] and dropped
    p.write_text("\n".join(good[:2]) + "\n" + good[2])                           # whole but no newline
    kept, dropped = cmd.read_trials(p)
    assert [t.seed for t in kept] == [0, 1] and dropped
    p.write_text("\n".join(good + [good[1]]) + "\n")                             # a seed twice: the first kept
    kept, dropped = cmd.read_trials(p)
    assert [t.seed for t in kept] == [0, 1, 2] and not dropped
    p.write_text(good[0] + "\n{not json\n" + good[1] + "\n")
    with pytest.raises(cmd.RunFolderError, match=r"trials.jsonl:2: .*damaged"):
        cmd.read_trials(p)
    p.write_text(good[0] + "\n" + json.dumps({"seed": 5, "time_s": 3.0, "outcome": "won"}) + "\n" + good[1] + "\n")
    with pytest.raises(cmd.RunFolderError, match="outcome 'won'"):
        cmd.read_trials(p)
    assert cmd.read_trials(tmp_path / "none.jsonl") == ([], False)


def test_resume_keeps_finished_seeds_and_writes_the_folder(tmp_path, capsys, no_simulation, fixed_digest):
    out = tmp_path / "run"
    trials = [trial(2, 300.0, "cap", falls=1), trial(0, 30.0, record=True), trial(1, 52.5, falls=2, record=True)]
    _write_run(out, trials)
    before = (out / "trials.jsonl").read_text()
    assert main(["score", str(A0), "--runs", "3", "--out", str(out), "--workers", "1", "--quiet", "--video"]) == 2
    assert "already holds a score run" in capsys.readouterr().err
    assert (out / "trials.jsonl").read_text() == before                         # refused: untouched
    assert main(["score", str(A0), "--runs", "3", "--out", str(out), "--workers", "1", "--quiet",
                 "--resume", "--video"]) == 0
    text = capsys.readouterr().out
    assert "A0: time to score" in text and "goals 2, not scored 1" in text and "falls 1.00 per trial" in text
    rows = [json.loads(ln) for ln in (out / "trials.jsonl").read_text().splitlines()]
    assert [r["seed"] for r in rows] == [0, 1, 2]                               # rewritten in seed order
    s = json.loads((out / "summary.json").read_text())
    assert s["agent"] == "A0" and s["runs"] == 3 and s["goals"] == 2 and s["caps"] == 1
    assert s["mean_s"] == pytest.approx((30.0 + 52.5 + 300.0) / 3)
    assert s["options"]["seed"] == 0 and s["options"]["cap_s"] == 300.0 and "skilldsl" in s and "git_commit" in s
    for name in ("paths.png", "times.png"):
        data = (out / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 5000, name
    video = out / "video.mp4" if (out / "video.mp4").exists() else out / "video.gif"
    assert video.stat().st_size > 1000
    assert main(["score", str(A0), "--runs", "2", "--out", str(out), "--workers", "1", "--quiet", "--resume",
                 "--format", "json"]) == 0                                      # fewer runs: the first two
    j = json.loads(capsys.readouterr().out)
    assert j["runs"] == 2 and j["goals"] == 2 and j["agent"] == "A0" and j["command"].startswith("skilldsl score ")
    for k in ("caps", "falls", "mean_s", "stderr_s", "median_s"):
        assert k in j
    assert len((out / "trials.jsonl").read_text().splitlines()) == 3            # seed 2 is kept in the file


def test_resume_refuses_a_folder_of_another_agent_seed_or_cap(tmp_path, capsys, no_simulation, fixed_digest):
    out = tmp_path / "run"
    _write_run(out, [trial(0)])
    base = ["score", "--runs", "1", "--out", str(out), "--workers", "1", "--quiet", "--resume"]
    other = tmp_path / "B7.agent"
    other.write_text(_agent_text().replace("AGENT A0", "AGENT B7"))
    assert main(base[:1] + [str(other)] + base[1:]) == 2
    err = capsys.readouterr().err
    assert "agent = \"A0\", not \"B7\"" in err
    assert main(base[:1] + [str(A0)] + base[1:] + ["--seed", "5"]) == 2
    assert "seed = 0, not 5 (--seed)" in capsys.readouterr().err
    assert main(base[:1] + [str(A0)] + base[1:] + ["--cap", "60"]) == 2
    assert "cap_s = 300.0, not 60.0" in capsys.readouterr().err
    (out / "run.json").unlink()
    assert main(base[:1] + [str(A0)] + base[1:]) == 2
    assert "no run.json" in capsys.readouterr().err
    assert main(["score", str(A0), "--resume"]) == 2
    assert "--resume needs --out" in capsys.readouterr().err


def test_the_digest_follows_the_agents_files(tmp_path):
    """--resume refuses a run of an agent whose files changed: its behaviour file, say."""
    beh = tmp_path / "drive.toml"
    beh.write_text(BEHAVIOUR.read_text())
    agent = tmp_path / "A0.agent"
    agent.write_text(A0.read_text().replace('"../behaviours/drive_ball_to_goal.toml"', '"drive.toml"'))
    a, diags = cmd.preflight(str(agent))
    assert a is not None, diags
    assert any(Path(f).name == "drive.toml" for f in cmd.agent_files(a))
    before = cmd.agent_digest(a)
    assert cmd.agent_digest(a) == before
    beh.write_text(beh.read_text() + "\n# changed\n")
    assert cmd.agent_digest(a) != before


def test_stats_json_loads_for_graph_render(tmp_path):
    from skilldsl.graph import load_agent
    from skilldsl.graph.render import load_stats
    st = so.run_stats([trial(0, falls=1), trial(1, 300.0, "cap")], "A0")
    assert st["agent"] == "A0" and st["runs"] == 2
    rows = {(r["from"], r["to"]): r for r in st["transitions"]}
    assert rows[("Stand", "WalkFront_S")] == {"from": "Stand", "to": "WalkFront_S", "count": 6, "falls": 1}
    assert rows[("WalkFront_S", "GetUp_Front")]["reason"] == "fall"
    skills = {s["name"]: s for s in st["skills"]}
    assert set(skills["WalkFront_S"]) == {"name", "time_s", "share", "entered", "falls"}
    assert skills["WalkFront_S"]["entered"] == 6 and skills["WalkFront_S"]["falls"] == 1
    assert sum(s["share"] for s in st["skills"]) == pytest.approx(1.0, abs=1e-3)
    p = tmp_path / "stats.json"
    p.write_text(json.dumps(st))
    stats, diags = load_stats(p, load_agent(A0))
    assert not [d for d in diags if d.is_error]
    assert stats[("Stand", "WalkFront_S")]["count"] == 6


def test_pictures_are_written(tmp_path):
    trials = [trial(i, 30.0 + 20 * i, "goal" if i < 3 else "cap", record=i < 3) for i in range(5)]
    a = so.plot_paths(trials, tmp_path / "paths.png")
    b = so.plot_times(trials, tmp_path / "times.png", 300.0)
    for p in (a, b):
        data = p.read_bytes()
        assert data.startswith(PNG) and len(data) > 5000
    so.plot_paths([], tmp_path / "empty.png")                                  # nothing recorded: still a field
    assert (tmp_path / "empty.png").read_bytes().startswith(PNG)
    seen = []
    n = so.replay(trials[0], lambda t, r, b: seen.append((t, r[0], None if b is None else b[0])), every=50)
    assert n == len(seen) and seen[0][0] == 0.0 and seen[-1][0] == pytest.approx(30.0)
    with pytest.raises(ValueError, match="no recorded path"):
        so.replay(trials[4], lambda *a: None)
    gif = so.animate(trials[0], tmp_path / "v.gif", max_frames=20)
    assert gif.read_bytes().startswith(b"GIF8")
    assert not list(tmp_path.glob(".*"))                                        # no temporary file left


# -- pre-flight -------------------------------------------------------------------------------

def test_an_agent_that_cannot_reach_a_kick_is_refused_before_simulating(tmp_path, capsys, no_simulation):
    text = _agent_text().replace("Stand -> Kick_L, Kick_R\n", "")
    assert "Stand -> Kick_L" not in text
    bad = tmp_path / "nokick.agent"
    bad.write_text(text)
    assert main(["score", str(bad), "--runs", "1", "--out", str(tmp_path / "run"), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "error[G160]" in err and "kick" in err and f"{bad}:" in err          # located
    assert not (tmp_path / "run").exists()


def test_an_agent_with_an_unknown_skill_is_refused(tmp_path, capsys, no_simulation):
    text = _agent_text().replace("Stand -> Kick_L, Kick_R\n", "Stand -> Kikc_L, Kick_R\n")
    bad = tmp_path / "unknown.agent"
    bad.write_text(text)
    line = text.splitlines().index("Stand -> Kikc_L, Kick_R") + 1
    assert main(["score", str(bad), "--out", str(tmp_path / "run"), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:{line}:10: error[G101]: unknown skill 'Kikc_L'" in err
    assert main(["score", str(bad), "--out", str(tmp_path / "run"), "--workers", "1", "--format", "json"]) == 2
    out = json.loads(capsys.readouterr().out)
    assert out["errors"] >= 1
    assert any(d["code"] == "G101" and d["line"] == line and "Kikc_L" in d["message"] for d in out["diagnostics"])
    assert not (tmp_path / "run").exists()
    assert main(["score", str(tmp_path / "none.agent")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_usage_errors_name_the_option(capsys):
    assert main(["score", str(A0), "--runs", "0"]) == 2
    assert "--runs" in capsys.readouterr().err
    assert main(["score", str(A0), "--cap", "-3"]) == 2
    assert "--cap" in capsys.readouterr().err


# -- end to end ------------------------------------------------------------------------------

def test_score_end_to_end_two_short_trials(tmp_path, capsys):
    """The real trial (the skill machine on the simulated field), 2 trials at a 20 s cap."""
    pytest.importorskip("mujoco")
    out = tmp_path / "run"
    argv = ["score", str(A0), "--runs", "2", "--cap", "20", "--out", str(out), "--workers", "1", "--quiet",
            "--format", "json"]
    assert main(argv) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["runs"] == 2 and j["goals"] + j["caps"] == 2 and 0 < j["mean_s"] <= 20.0
    rows = [json.loads(ln) for ln in (out / "trials.jsonl").read_text().splitlines()]
    assert [r["seed"] for r in rows] == [0, 1] and all(r.get("path") for r in rows)    # the first 5 record
    assert (out / "paths.png").read_bytes().startswith(PNG)
    st = json.loads((out / "stats.json").read_text())
    assert st["agent"] == "A0" and st["transitions"] and st["skills"]
    again = json.loads((out / "summary.json").read_text())
    assert main(argv + ["--resume"]) == 0                                       # finished: nothing runs again
    j2 = json.loads(capsys.readouterr().out)
    assert j2["mean_s"] == j["mean_s"] == again["mean_s"]


def test_sigterm_to_the_process_group_stops_like_ctrl_c(tmp_path):
    """SIGTERM to the command's whole process group (a batch scheduler's preemption, `kill -TERM
    -PGID`) with two worker processes: exit 130, no traceback, the finished trials kept and the
    resume command printed, as for Ctrl-C (the workers leave the signal to the main process)."""
    pytest.importorskip("mujoco")
    import os
    import signal
    import subprocess
    import sys
    import time
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "skilldsl", "score", str(A0), "--runs", "400", "--cap", "20", "--out", str(out),
            "--workers", "2"]
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                         env=dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2])))
    t0 = time.time()
    while time.time() - t0 < 120:
        time.sleep(0.2)
        if (out / "trials.jsonl").exists() and (out / "trials.jsonl").read_text().count("\n") >= 2:
            break
    os.killpg(p.pid, signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err and "interrupted:" in err and "--resume" in err, err
    kept, _ = cmd.read_trials(out / "trials.jsonl")
    assert 2 <= len(kept) < 400, (len(kept), err)
    for _ in range(150):              # the workers and multiprocessing's resource tracker exit with it
                                      # (within 30 s: seconds on a loaded 2-core machine)
        left = subprocess.run(["ps", "-o", "pid=,stat=", "-g", str(p.pid)], capture_output=True, text=True).stdout
        left = [ln for ln in left.splitlines() if ln.split() and not ln.split()[1].startswith("Z")]
        if not left:
            break
        time.sleep(0.2)
    assert not left, f"processes of the group still running: {left}"


def test_ctrl_c_keeps_finished_trials_and_says_how_to_resume(tmp_path):
    """SIGINT in the middle of a run: exit 130, no traceback, the finished trials in
    trials.jsonl, and the printed command (with --resume) finishes the run."""
    pytest.importorskip("mujoco")
    import os
    import signal
    import subprocess
    import sys
    import time
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "skilldsl", "score", str(A0), "--runs", "40", "--cap", "20", "--out", str(out),
            "--workers", "1"]
    # Ctrl-C's default for the command even where this test runs with SIGINT ignored (a job started
    # in the background by a non-interactive shell inherits SIG_IGN, and Python then keeps it)
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2])),
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    t0 = time.time()
    while time.time() - t0 < 120:
        time.sleep(0.2)
        if (out / "trials.jsonl").exists() and (out / "trials.jsonl").read_text().count("\n") >= 2:
            break
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err and "interrupted:" in err and "--resume" in err, err
    kept, _ = cmd.read_trials(out / "trials.jsonl")
    assert 2 <= len(kept) < 40 and [t.seed for t in kept] == list(range(len(kept))), (len(kept), err)
    resume = err.strip().splitlines()[-1].strip()
    assert resume.startswith("skilldsl score ") and resume.endswith("--resume"), err
    assert main(resume.split()[1:3] + ["--runs", str(len(kept) + 1), "--cap", "20", "--out", str(out),
                                     "--workers", "1", "--quiet", "--resume"]) == 0
    assert [t.seed for t in cmd.read_trials(out / "trials.jsonl")[0]] == list(range(len(kept) + 1))


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")   # the dropped Ctrl-C
def test_a_ctrl_c_that_python_dropped_still_stops_the_run(tmp_path, capsys, monkeypatch, fixed_digest):
    """Ctrl-C while Python runs a weakref callback loses its KeyboardInterrupt ("Exception
    ignored"); the remembered stop still ends the run after that trial: exit 130, the trials
    that finished kept, the resume command printed."""
    import signal
    import weakref

    from skilldsl import interrupts
    from skilldsl.cli import _stop
    calls = []

    def fake(agent_path, seed, **kw):
        calls.append(seed)
        if len(calls) == 2:
            class Obj:
                pass
            o = Obj()
            ref = weakref.ref(o, lambda _: _stop(signal.SIGINT, None))
            del o                                                  # the callback's exception is lost
            assert ref() is None and interrupts.requested()
        return trial(seed)
    monkeypatch.setattr(score_mod, "score_trial", fake)
    out = tmp_path / "s"
    rc = main(["score", str(A0), "--runs", "6", "--workers", "1", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 130 and "interrupted: 2 of 6 trials are kept" in err and "--resume" in err, err
    assert calls == [0, 1]
    assert [json.loads(line)["seed"] for line in (out / "trials.jsonl").read_text().splitlines()] == [0, 1]
    assert not interrupts.requested()                  # cleared when the command ends
