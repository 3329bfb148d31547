"""skilldsl/files.py: the one place outputs are written (issue 12, Severe 3), and the call sites
in the simulation and optimisation commands that use it."""

import os
import stat
from pathlib import Path

import pytest

from skilldsl.cli import main
from skilldsl.files import OutputRefused, atomic_write, check_outputs, read_source, write_all

ROOT = Path(__file__).resolve().parents[1]


def test_refuses_an_input_by_any_name(tmp_path):
    f = tmp_path / "a.skill"
    f.write_text("x")
    (tmp_path / "link").symlink_to(f)
    os.link(f, tmp_path / "hard")
    for out in (f, tmp_path / "link", tmp_path / "hard", tmp_path / "sub" / ".." / "a.skill"):
        with pytest.raises(OutputRefused):
            atomic_write(out, "y", inputs=[f])
    assert f.read_text() == "x"
    with pytest.raises(OutputRefused):
        check_outputs([tmp_path], [])            # a folder
    with pytest.raises(OutputRefused):
        check_outputs([tmp_path / "o", tmp_path / "o"], [])


def test_write_all_writes_both_or_neither(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(OutputRefused):
        write_all([(tmp_path / "a.txt", "a"), (tmp_path / "d", "b")])
    assert not (tmp_path / "a.txt").exists()
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):
            pytest.skip("running as a user who can write anywhere")
        with pytest.raises(OSError):
            write_all([(tmp_path / "b.txt", "a"), (ro / "c.txt", "b")])
        assert not (tmp_path / "b.txt").exists()
    finally:
        ro.chmod(0o700)
    assert not [p for p in tmp_path.rglob(".*.tmp")]


def test_modes_umask_for_new_files_kept_for_old_ones_links_written_through(tmp_path):
    old = os.umask(0o027)
    try:
        atomic_write(tmp_path / "new.txt", "n")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.txt").stat().st_mode) == 0o640
    ex = tmp_path / "old.txt"
    ex.write_text("o")
    ex.chmod(0o604)
    atomic_write(ex, "p")
    assert stat.S_IMODE(ex.stat().st_mode) == 0o604 and ex.read_text() == "p"
    (tmp_path / "l.txt").symlink_to(ex)
    atomic_write(tmp_path / "l.txt", "q")
    assert (tmp_path / "l.txt").is_symlink() and ex.read_text() == "q"


def test_read_source_drops_a_bom(tmp_path):
    f = tmp_path / "b.txt"
    f.write_bytes(b"\xef\xbb\xbfSKILL A\n")
    assert read_source(f) == "SKILL A\n"


def test_optimize_refuses_a_run_folder_that_holds_its_inputs(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    p = out / "best_params.toml"
    p.write_text("[params]\n")
    rc = main(["optimize", str(ROOT / "library" / "skills" / "walk.skill"), "--skill", "WalkFront_S",
               "--task", "walk_front", "--params", str(p), "--out", str(out), "--budget", "1"])
    assert rc == 2
    assert p.read_text() == "[params]\n"
    assert "refusing to overwrite" in capsys.readouterr().err


def test_render_refuses_an_output_that_is_an_input(tmp_path, capsys):
    skill = tmp_path / "s.png"       # a skill file with an odd name
    skill.write_text((ROOT / "library" / "skills" / "stand.skill").read_text())
    before = skill.read_text()
    rc = main(["render", str(skill), "--skill", "Stand", "-o", str(skill)])
    assert rc == 2 and skill.read_text() == before
    assert "one of the inputs" in capsys.readouterr().err
