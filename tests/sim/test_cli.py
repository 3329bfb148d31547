import json

from skilldsl.cli import main
from skilldsl.resources import library_path

WALK = str(library_path("skills", "walk.skill"))


def test_sim_json(capsys):
    assert main(["sim", WALK, "--skill", "WalkFront_S", "--seconds", "2", "--format", "json", "--no-noise"]) == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("forward_m", "lateral_m", "turn_deg", "falls", "fell", "sim_seconds", "wall_seconds"):
        assert k in out
    assert out["forward_m"] > 0.3 and out["fell"] is False and out["sim_seconds"] > 2.0


def test_sim_text(capsys):
    assert main(["sim", WALK, "--skill", "WalkFront_S", "--seconds", "1", "--seed", "3"]) == 0
    out = capsys.readouterr().out
    assert "forward" in out and "falls" in out and "real time" in out


def test_sim_unknown_skill_suggests(capsys):
    assert main(["sim", WALK, "--skill", "WalkFrnt"]) == 2
    assert "did you mean 'WalkFront_S'" in capsys.readouterr().err


def test_sim_missing_file_and_bad_skill_file(tmp_path, capsys):
    assert main(["sim", str(tmp_path / "nope.skill")]) == 2
    bad = tmp_path / "bad.skill"
    bad.write_text("SKILL X\nKEYFRAME 1\nsetTarget nojoint 3\nwait 0.1\n")
    assert main(["sim", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "bad.skill:3" in err


def test_render_contact_sheet_and_gif(tmp_path):
    # a fresh process: MUJOCO_GL is read when mujoco is first imported
    import os, subprocess, sys
    import pytest
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    out = tmp_path / "sheet.png"
    p = subprocess.run([sys.executable, "-m", "skilldsl", "render", WALK, "--skill", "WalkFront_S", "-o", str(out)],
                       capture_output=True, text=True, env=env, timeout=120)
    if p.returncode == 2 and "cannot render" in p.stderr:
        pytest.skip("no OpenGL backend here: " + p.stderr)
    assert p.returncode == 0, p.stderr
    assert out.stat().st_size > 10_000
    gif = tmp_path / "walk.gif"
    p = subprocess.run([sys.executable, "-m", "skilldsl", "render", WALK, "--skill", "WalkFront_S", "-o", str(gif),
                        "--seconds", "0.4", "--lead-in", "0", "--width", "160", "--height", "120"],
                       capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    from PIL import Image
    assert Image.open(gif).n_frames == 10


def test_render_bad_suffix(capsys):
    assert main(["render", WALK, "--skill", "WalkFront_S", "-o", "x.jpg"]) == 2


def test_sim_bad_numbers_are_usage_errors(capsys):
    assert main(["sim", WALK, "--skill", "WalkFront_S", "--timestep", "-1"]) == 2
    assert "--timestep" in capsys.readouterr().err
    assert main(["sim", WALK, "--skill", "WalkFront_S", "--seconds", "nan"]) == 2
