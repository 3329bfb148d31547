"""A skill task on a robot profile of the user's own (`--robot FILE.toml`): the task carries the
profile's text to its workers, the run folder records which profile, and a bad profile is a
located error."""

import pickle

import pytest

from skilldsl.cli import main
from skilldsl.resources import library_path
from skilldsl.robot import ProfileError, load_robot, robot_from_text
from skilldsl.tasks import make_task

KICK = str(library_path("skills", "kick.skill"))
NAO = library_path("robots", "nao.toml").read_text(encoding="utf-8")


def _profile(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return str(p)


def _faster(tmp_path, scale=2.0):
    line = next(ln for ln in NAO.splitlines() if ln.startswith("max_speed ="))
    value = float(line.split("=")[1].split("#")[0])
    return _profile(tmp_path, "fast.toml", NAO.replace(line, f"max_speed = {value * scale!r}"))


def test_a_profile_from_text_is_the_profile_from_its_file():
    for t in range(5):
        a, b = load_robot("nao", t), robot_from_text(NAO, t, "nao.toml")
        assert a.joints == b.joints and a.control == b.control and a.body == b.body


def test_the_kick_on_a_servo_twice_as_fast_goes_farther_and_the_task_says_which_robot(tmp_path):
    plain, d = make_task("kick", KICK, "Kick_L")
    fast, d2 = make_task("kick", KICK, "Kick_L", robot_file=_faster(tmp_path))
    assert plain is not None and fast is not None, (d, d2)
    fast = pickle.loads(pickle.dumps(fast))            # what a worker receives
    assert fast.profile().control.max_speed == pytest.approx(2 * load_robot("nao", 0).control.max_speed)
    x = plain.space().defaults
    a = plain.evaluate(x, seed=0).fitness
    b = fast.evaluate(x, seed=0).fitness
    assert b > a + 0.3                                  # measured: 2.44 m against 3.37 m
    assert "robot" not in plain.describe()               # run folders made without --robot are unchanged
    assert fast.describe()["robot"]["file"].endswith("fast.toml") and len(fast.describe()["robot"]["sha1"]) == 40
    assert fast._key != plain._key                      # a worker does not reuse the other robot's world


@pytest.mark.parametrize("text, says", [
    ("x = [", "not valid TOML"),
    (NAO.replace("kp = 40.0", "kp = -5.0"), "[control] kp = -5 is outside"),
    (NAO.replace("max_torque = 10.0", "max_torque = nan"), "max_torque"),
    ("name = 'nao'\n", "malformed robot profile"),
    (NAO.replace("range = [-130, 1]", "", 1), "malformed robot profile: KeyError('range')"),
])
def test_a_bad_profile_is_an_error_that_names_the_file(tmp_path, capsys, text, says):
    path = _profile(tmp_path, "bad.toml", text)
    with pytest.raises(ProfileError, match="bad.toml"):
        robot_from_text(text, 0, path)
    code = main(["evaluate", KICK, "--skill", "Kick_L", "--task", "kick", "--runs", "1", "--workers", "1",
                 "--robot", path])
    err = capsys.readouterr().err
    assert code == 1 and "T005" in err and "bad.toml" in err and says in err and "Traceback" not in err


def test_a_profile_without_the_skills_joints_is_refused(tmp_path, capsys):
    # drop the head joints (a profile of another robot): the skills drive them
    blocks = NAO.split("[[joints]]")
    kept = [b for b in blocks if '"HeadYaw"' not in b and '"HeadPitch"' not in b]
    path = _profile(tmp_path, "headless.toml", "[[joints]]".join(kept))
    code = main(["evaluate", KICK, "--skill", "Kick_L", "--task", "kick", "--runs", "1", "--robot", path])
    err = capsys.readouterr().err
    assert code == 1 and "T005" in err and "hj1" in err and "hj2" in err


def test_robot_is_refused_for_an_agent_and_a_missing_file_is_named(tmp_path, capsys):
    agent = str(library_path("agents", "A0.agent"))
    assert main(["optimize", agent, "--skill", "WalkFront_S", "--robot", _faster(tmp_path)]) != 0
    assert "--robot applies to a skill's own task" in capsys.readouterr().err
    assert main(["evaluate", KICK, "--skill", "Kick_L", "--task", "kick", "--robot", str(tmp_path / "no.toml")]) == 1
    assert "cannot read the robot profile" in capsys.readouterr().err


def test_a_run_on_a_profile_records_it_and_resumes_only_on_the_same_profile(tmp_path, capsys):
    prof = _faster(tmp_path)
    out = tmp_path / "run"
    args = ["optimize", KICK, "--skill", "Kick_L", "--task", "kick", "--budget", "4", "--popsize", "2", "--avg", "1",
            "--reeval", "1", "--workers", "1", "--quiet", "--out", str(out), "--robot", prof]
    assert main(args) == 0
    assert "--robot" in (out / "command.txt").read_text()
    capsys.readouterr()
    assert main(args + ["--resume"]) == 0                # the same profile: the finished run is reported
    capsys.readouterr()
    _faster(tmp_path, scale=1.5)                         # the same path, other text
    assert main(args + ["--resume"]) == 2
    assert "different task" in capsys.readouterr().err
