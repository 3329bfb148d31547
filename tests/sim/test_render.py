"""Pictures: the side-view contact sheet with limb colours and the ball, the video overlay,
two runs side by side, MP4 through imageio-ffmpeg."""

import os
import subprocess
import sys

import numpy as np
import pytest

from skilldsl.resources import library_path
from skilldsl.sim import render as R

WALK = str(library_path("skills", "walk.skill"))
KICK = str(library_path("skills", "kick.skill"))


def test_limbs_and_kick_balls_by_name():
    assert [R._limb(b) for b in ("lthigh", "rfoot", "lelbow", "rupperarm", "torso", "head", "lhip1")] == \
        ["leg_left", "leg_right", "arm_left", "arm_right", None, None, "leg_left"]
    from skilldsl.tasks.skills import Kick          # the one source of the kick's ball position
    x, y = Kick.BALL_X, Kick.FOOT_Y
    assert R.kick_ball("Kick_L") == (x, y) and R.kick_ball("Kick_R") == (x, -y) and y > 0
    assert R.kick_ball("KICK_RIGHT_LEG")[1] < 0 and R.kick_ball("WalkFront_S") is None


def test_overlay_text_says_time_skill_and_speed():
    s = R.overlay_text(R.FrameInfo(3.25, "WalkFront_S", 0.274), "seed")
    assert s.startswith("seed") and "3.25 s" in s and "WalkFront_S" in s and "0.27 m/s" in s
    img = np.full((120, 160, 3), 100, np.uint8)
    out = R.draw_overlay(img, s)
    band = out[:8]
    assert (band == 0).any() and (out[:16] > 200).any()         # dark band, light text
    assert (out[40:] == img[40:]).all()                         # the rest untouched


@pytest.fixture(scope="module")
def sim():
    os.environ.setdefault("MUJOCO_GL", "egl")
    from skilldsl.sim import Simulator
    s = Simulator(noise=False)
    try:
        R._renderer(s, 64, 64).close()
    except R.RenderError as exc:
        pytest.skip(str(exc))
    return s


def _near(img, rgb, tol=60):
    return int((np.abs(img.astype(int) - np.array(rgb)).sum(axis=2) < tol).sum())


def test_side_view_shows_coloured_legs_and_the_ball(sim):
    from skilldsl.sim.load import library_skills
    kick = library_skills(0)["Kick_L"].compile() if hasattr(library_skills(0)["Kick_L"], "compile") \
        else library_skills(0)["Kick_L"]
    r = R._renderer(sim, 200, 200)
    before = sim.model.geom_rgba.copy()
    try:
        with R._Colours(sim):
            pose = kick.keyframes[2].targets                      # leg drawn back
            with_ball = R.pose_image(sim, pose, renderer=r, view="side", ball=R.kick_ball("Kick_L"))
            no_ball = R.pose_image(sim, pose, renderer=r, view="side")
        plain = R.pose_image(sim, pose, renderer=r, view="side")
    finally:
        r.close()
    left, right = R.LIMB_COLOURS["leg_left"][:3], R.LIMB_COLOURS["leg_right"][:3]
    lit = lambda c: [int(255 * v * 0.8) for v in c]             # noqa: E731 - shaded a little
    assert _near(with_ball, lit(left), 120) > 50 and _near(with_ball, lit(right), 120) > 50
    assert _near(plain, lit(left), 60) < _near(with_ball, lit(left), 60)       # the colours are ours
    orange = (200, 90, 10)
    assert _near(with_ball, orange, 120) > _near(no_ball, orange, 120) + 30    # the ball is there
    assert (sim.model.geom_rgba == before).all()                              # model restored


def test_video_frames_know_their_skill_time_and_speed(sim):
    from skilldsl.sim.load import library_skills
    skills = library_skills(0)
    frames, infos = R._run_frames(sim, skills, [("Stand", 0.2), ("WalkFront_S", 0.6)], 0, 25, 96, 72)
    assert len(frames) == len(infos) == 20 and frames[0].shape == (72, 96, 3)
    assert [i.skill for i in infos[:5]] == ["Stand"] * 5 and infos[-1].skill == "WalkFront_S"
    assert infos[-1].time == pytest.approx(0.8) and all(b.time > a.time for a, b in zip(infos, infos[1:]))
    assert infos[2].speed < 0.2 and 0.02 < infos[-1].speed < 1.0     # settling, then walking


def test_side_by_side_pads_the_shorter_run():
    a = [np.zeros((4, 5, 3), np.uint8)] * 3
    b = [np.ones((4, 5, 3), np.uint8)] * 2
    out = R.side_by_side(a, b, gap=2)
    assert len(out) == 3 and out[0].shape == (4, 12, 3) and (out[2][:, 7:] == 1).all()


def _cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "skilldsl", "render", *args], capture_output=True, text=True,
                          env=env, timeout=180)


def test_compare_puts_seed_and_answer_side_by_side(tmp_path, sim):
    answer = tmp_path / "best_params.toml"
    answer.write_text("lhip1 = 46\nlknee1 = -86\n")
    gif = tmp_path / "cmp.gif"
    p = _cli(WALK, "--skill", "WalkFront_S", "-o", str(gif), "--compare", "seed", str(answer),
             "--seconds", "0.2", "--lead-in", "0", "--width", "96", "--height", "72")
    assert p.returncode == 0, p.stderr
    assert "seed | best_params.toml side by side" in p.stdout
    from PIL import Image
    im = Image.open(gif)
    assert im.size == (96 * 2 + 4, 72) and im.n_frames == 5
    top = np.asarray(im.convert("RGB"))[:3]
    assert (top[:, :96].max(axis=2) < 40).mean() > 0.8 and (top[:, 100:].max(axis=2) < 40).mean() > 0.8  # overlays
    p = _cli(WALK, "--skill", "WalkFront_S", "-o", str(gif), "--compare", "seed", str(tmp_path / "nope.toml"))
    assert p.returncode == 2 and "nope.toml" in p.stderr and "Traceback" not in p.stderr


def test_mp4_without_a_system_ffmpeg(tmp_path, sim):
    # only imageio-ffmpeg's own binary: PATH holds just the Python that runs us
    import imageio_ffmpeg
    env = dict(os.environ, PATH=os.path.dirname(sys.executable))
    mp4 = tmp_path / "walk.mp4"
    p = _cli(WALK, "--skill", "WalkFront_S", "-o", str(mp4), "--seconds", "0.4", "--lead-in", "0",
             "--width", "100", "--height", "76", env=env)
    assert p.returncode == 0, p.stderr
    gen = imageio_ffmpeg.read_frames(str(mp4))
    meta = next(gen)
    assert sum(1 for _ in gen) == 10 and meta["size"] == (112, 80)        # padded to 16-pixel blocks


def test_mp4_with_no_ffmpeg_at_all_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setattr(R, "ffmpeg_exe", lambda: None)
    with pytest.raises(R.RenderError, match="imageio-ffmpeg"):
        R.write_mp4([np.zeros((16, 16, 3), np.uint8)], tmp_path / "x.mp4")
