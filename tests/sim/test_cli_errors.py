"""sim / render / view (issue 12): bad outputs, numbers and GL back-ends are located errors with
exit 2 (never a traceback), and a parameter file for another skill is warned about."""

import os
import sys

import pytest

from skilldsl.cli import main
from skilldsl.resources import library_path

KICK = str(library_path("skills", "kick.skill"))
RENDER = ["render", KICK, "--skill", "Kick_L"]


def _err(capsys):
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


def test_render_into_a_missing_folder(tmp_path, capsys):
    assert main(RENDER + ["-o", str(tmp_path / "nodir" / "x.png")]) == 2
    assert "nodir does not exist" in _err(capsys)


def test_render_under_a_file(tmp_path, capsys):
    (tmp_path / "f").write_text("")
    assert main(RENDER + ["-o", str(tmp_path / "f" / "x.png")]) == 2
    assert "is not a folder" in _err(capsys)


def test_render_onto_a_folder(tmp_path, capsys):
    (tmp_path / "x.png").mkdir()
    assert main(RENDER + ["-o", str(tmp_path / "x.png")]) == 2
    assert "is a folder" in _err(capsys)


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root writes into read-only folders")
def test_render_into_a_read_only_folder(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        assert main(RENDER + ["-o", str(ro / "x.png")]) == 2
        assert "not writable" in _err(capsys)
    finally:
        ro.chmod(0o700)


def test_a_write_that_fails_is_a_message(tmp_path, capsys, monkeypatch):
    """Whatever the pre-checks miss (a full disk, a folder made read-only meanwhile)."""
    from skilldsl.sim import render as R

    def fail(*a, **kw):
        raise PermissionError(13, "Permission denied")
    monkeypatch.setattr(R, "contact_sheet", fail)
    assert main(RENDER + ["-o", str(tmp_path / "x.png")]) == 2
    assert "cannot write it (Permission denied)" in _err(capsys)


@pytest.mark.parametrize("opt", [["--fps", "0"], ["--fps", "-1"], ["--width", "0"], ["--height", "-5"],
                                 ["--seconds", "nan"], ["--at", "-1"], ["--lead-in", "inf"]])
def test_render_bad_numbers(tmp_path, capsys, opt):
    assert main(RENDER + ["-o", str(tmp_path / "x.gif"), *opt]) == 2
    assert opt[0] in _err(capsys)
    assert not (tmp_path / "x.gif").exists()


def test_a_gl_backend_without_its_library(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    monkeypatch.setitem(sys.modules, "mujoco", None)           # import mujoco fails, as it does without libOSMesa
    assert main(RENDER + ["-o", str(tmp_path / "x.png")]) == 2
    err = _err(capsys)
    assert "MUJOCO_GL=osmesa" in err and "libosmesa6" in err
    assert main(["sim", KICK, "--skill", "Kick_L", "--seconds", "0.1"]) == 2
    assert "MUJOCO_GL=osmesa" in _err(capsys)


@pytest.mark.parametrize("argv", [
    ["sim", KICK, "--skill", "Kick_L", "--seed", "-1"],
    RENDER + ["-o", "x.gif", "--seed", "-1"],
    ["sim", KICK, "--skill", "Kick_L", "--ball", "nan", "nan"],
    ["sim", KICK, "--skill", "Kick_L", "--ball", "1", "inf"],
])
def test_sim_bad_seed_and_ball(capsys, argv):
    assert main(argv) == 2
    err = _err(capsys)
    assert ("--seed" in err) or ("--ball" in err)


def test_sim_warns_about_a_params_file_for_another_skill(tmp_path, capsys):
    other = tmp_path / "walk.toml"
    other.write_text("[params]\nw_step = 3\n")
    assert main(["sim", KICK, "--skill", "Kick_L", "--seconds", "0.1", "--no-noise", "--params", str(other)]) == 0
    err = _err(capsys)
    assert "P020" in err and "w_step" in err


def test_sim_json_is_strict_json(capsys, monkeypatch):
    import json

    from skilldsl.runtime import episode

    class Res:
        unstable = True

        def to_json(self):
            return {"forward_m": float("nan"), "falls": [float("inf")], "unstable": True}
    monkeypatch.setattr(episode, "run_plan", lambda *a, **kw: Res())
    assert main(["sim", KICK, "--skill", "Kick_L", "--seconds", "0.1", "--format", "json"]) == 0
    d = json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(f"{c} in JSON output"))
    assert d["forward_m"] is None and d["falls"] == [None] and d["unstable"] is True


def test_optimize_and_evaluate_say_when_mujoco_cannot_load(capsys, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    monkeypatch.setitem(sys.modules, "mujoco", None)
    assert main(["evaluate", KICK, "--skill", "Kick_L", "--task", "kick", "--runs", "1", "--workers", "1"]) == 2
    assert "MUJOCO_GL=osmesa" in _err(capsys)
