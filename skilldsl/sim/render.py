"""Pictures of skills: a keyframe contact sheet, a snapshot, a video (gif / mp4), two runs side
by side, and MuJoCo's interactive viewer. Offscreen rendering needs an OpenGL backend: set
MUJOCO_GL=egl (package libegl1 on Debian/Ubuntu) or MUJOCO_GL=osmesa (libosmesa6) where there
is no display. MP4 is encoded with the ffmpeg that the imageio-ffmpeg wheel ships (a system
ffmpeg on PATH works too).

The robot is drawn with its limbs coloured (LIMB_COLOURS: left leg blue, right leg orange,
arms lighter), so that left and right can be told apart from any side; kick skills get the
ball in front of the kicking foot. Videos carry an overlay: time, active skill, speed."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class RenderError(Exception):
    """Rendering is not possible here (no OpenGL backend, no display, no video encoder)."""


def _renderer(sim, width: int, height: int):
    import mujoco
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        return mujoco.Renderer(sim.model, height=height, width=width)
    except Exception as exc:  # noqa: BLE001 - any GL failure is reported, not raised
        raise RenderError(
            f"cannot render offscreen ({exc}); set MUJOCO_GL=egl (Debian/Ubuntu package libegl1) "
            "or MUJOCO_GL=osmesa (libosmesa6)") from None


# Camera views, relative to the robot's heading: the robot faces +x at yaw 0; MuJoCo's azimuth
# 90 looks along +y, i.e. at the robot's right side with its front to the right of the picture.
VIEWS = {
    "side": dict(distance=0.95, azimuth=90.0, elevation=-5.0),
    "front": dict(distance=0.95, azimuth=180.0, elevation=-5.0),
    "three-quarter": dict(distance=1.1, azimuth=135.0, elevation=-15.0),
    "follow": dict(distance=1.4, azimuth=120.0, elevation=-15.0),
}

LIMB_COLOURS = {          # body-name prefix -> RGBA; joint housings get a darker shade
    "leg_left": (0.20, 0.45, 0.95, 1.0),      # blue
    "leg_right": (0.80, 0.20, 0.70, 1.0),     # magenta (the ball is orange, the field green)
    "arm_left": (0.60, 0.78, 1.00, 1.0),
    "arm_right": (0.95, 0.62, 0.90, 1.0),
}
_LEG = ("hip1", "hip2", "thigh", "shank", "ankle", "foot", "toe")
_ARM = ("shoulder", "upperarm", "elbow", "lowerarm")


def _limb(body: str) -> str | None:
    side = {"l": "left", "r": "right"}.get(body[:1])
    if side is None:
        return None
    rest = body[1:]
    if rest.startswith(_LEG):
        return f"leg_{side}"
    if rest.startswith(_ARM):
        return f"arm_{side}"
    return None


class _Colours:
    """Limb colours on the model's geoms while in use; the model is restored afterwards."""

    def __init__(self, sim, arm_alpha: float = 1.0):
        import mujoco
        self.m = sim.model
        self.saved = self.m.geom_rgba.copy()
        self.arms = []
        for g in range(self.m.ngeom):
            body = mujoco.mj_id2name(self.m, mujoco.mjtObj.mjOBJ_BODY, int(self.m.geom_bodyid[g])) or ""
            limb = _limb(body)
            if limb is not None:
                rgba = np.array(LIMB_COLOURS[limb])
                if self.saved[g][:3].mean() < 0.5:       # a joint housing: darker
                    rgba[:3] *= 0.6
                if limb.startswith("arm"):
                    self.arms.append(g)
                    rgba[3] = arm_alpha
                self.m.geom_rgba[g] = rgba

    def arm_alpha(self, alpha: float) -> None:
        """Arms see-through (alpha < 1) where they would hide the hips: the side view."""
        self.m.geom_rgba[self.arms, 3] = alpha

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.m.geom_rgba[:] = self.saved


def kick_ball(skill_name: str) -> tuple[float, float] | None:
    """Where the ball starts for a kick skill: where the kick task puts it (in front of the
    kicking foot, skilldsl.tasks.skills.Kick.ball_for), else None."""
    from ..tasks.skills import Kick
    low = skill_name.lower()
    if "kick" not in low:
        return None
    right = low.endswith(("_r", "right", "right_leg")) or "_r_" in low
    return Kick.ball_for("_R" if right else "_L")


def _camera(sim, distance: float = 1.1, azimuth: float = 135.0, elevation: float = -15.0, height: float = 0.25,
            relative: bool = True):
    import mujoco
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    pos, yaw = sim.torso_pose()
    cam.lookat[:] = (pos[0], pos[1], height)
    cam.distance, cam.elevation = distance, elevation
    cam.azimuth = azimuth + (math.degrees(yaw) if relative else 0.0)
    return cam


def _frame(r, sim, **cam) -> np.ndarray:
    r.update_scene(sim.data, camera=_camera(sim, **cam))
    return r.render().copy()


def pose_image(sim, pose_deg: dict, width: int = 320, height: int = 320, renderer=None, view: str = "side",
               ball: tuple[float, float] | None = None) -> np.ndarray:
    """The robot standing still in a pose (no physics), as an RGB array."""
    import mujoco
    sim.noise, noise = False, sim.noise
    try:
        sim.reset(0)
        ref = _feet(sim)
        sim.reset(0, pose=pose_deg)
    finally:
        sim.noise = noise
    _stand_on_stance_foot(sim, ref)
    if ball is not None:
        sim.place_ball(ball)
    mujoco.mj_forward(sim.model, sim.data)
    r = renderer or _renderer(sim, width, height)
    return _frame(r, sim, **VIEWS[view], relative=False)


def _feet(sim) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Position and rotation matrix of each foot."""
    import mujoco
    mujoco.mj_forward(sim.model, sim.data)
    return {f: (sim.data.xpos[sim.model.body(f).id].copy(), sim.data.xmat[sim.model.body(f).id].reshape(3, 3).copy())
            for f in ("lfoot", "rfoot")}


def _stand_on_stance_foot(sim, ref) -> None:
    """Move the whole robot so that its stance foot (the lower one with the torso upright) lies as
    it does in the reset pose: flat on the ground, where the robot stood. A static pose then shows
    what the keyframe does to a standing robot (a bow tilts the torso, a weight shift moves the
    torso over the foot) instead of swinging the legs under a fixed torso."""
    import mujoco
    now = _feet(sim)
    stance = min(now, key=lambda f: now[f][0][2])
    (p_f, R_f), (p_r, R_r) = now[stance], ref[stance]
    rot = R_r @ R_f.T                                   # takes the foot's frame onto the reference's
    d = sim.data
    p_t = d.qpos[0:3].copy()
    R_t = np.zeros(9)
    mujoco.mju_quat2Mat(R_t, d.qpos[3:7])
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, (rot @ R_t.reshape(3, 3)).ravel())
    d.qpos[3:7] = q
    d.qpos[0:3] = p_r + rot @ (p_t - p_f)
    d.qvel[:] = 0
    mujoco.mj_forward(sim.model, d)


def contact_sheet(sim, skill, out: str | Path, width: int = 640, height: int = 480,
                  ball: tuple[float, float] | None = None, compare=None, labels=("", "")) -> None:
    """One column per keyframe: its resulting pose from the side (large) and from the front,
    limbs coloured, the ball in place for kicks; saved as PNG. `compare`: a second compiled
    skill (the same skill with other parameters) drawn from the side in a row below."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    frames = skill.keyframes
    if not frames:
        raise RenderError(f"skill {skill.name} has no keyframes")
    if ball is None:
        ball = kick_ball(skill.name)
    n = len(frames)
    rows_of = [("side", skill, labels[0]), ("front", skill, labels[0])]
    if compare is not None:
        rows_of = [("side", skill, labels[0]), ("side", compare, labels[1]),
                   ("front", skill, labels[0]), ("front", compare, labels[1])]
    cell = 300
    r = _renderer(sim, cell, cell)
    fig, axes = plt.subplots(len(rows_of), n, figsize=(2.4 * n + 0.4, 2.55 * len(rows_of) + 0.5), squeeze=False)
    try:
        with _Colours(sim) as colours:
            for row, (view, sk, label) in enumerate(rows_of):
                colours.arm_alpha(0.35 if view == "side" else 1.0)
                for i, k in enumerate(sk.keyframes):
                    ax = axes[row][i]
                    ax.imshow(pose_image(sim, k.targets, renderer=r, view=view, ball=ball))
                    ax.set_xticks([]); ax.set_yticks([])
                    if row == 0:
                        ax.set_title(f"KEYFRAME {k.index}\nwait {k.wait:g} s{'  LINEAR' if k.interp == 'linear' else ''}",
                                     fontsize=8)
                    if i == 0:
                        ax.set_ylabel(f"{label}\n{view}" if label else view, fontsize=8)
    finally:
        r.close()
    handles = [Patch(color=LIMB_COLOURS[k][:3], label=k.replace("_", " ")) for k in LIMB_COLOURS]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=7, frameon=False)
    what = f"{skill.name}{'  (LOOP)' if skill.loop else ''}"
    if ball is not None:
        what += f"  ball at ({ball[0]:g}, {ball[1]:g}) m"
    fig.suptitle(what + "   (side view: the robot faces right, arms see-through)", fontsize=9)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(out, dpi=100)
    plt.close(fig)


@dataclass
class FrameInfo:
    """What the overlay of one video frame says."""
    time: float           # s since the run started
    skill: str            # the plan entry running
    speed: float          # m/s: the torso's horizontal speed over the last second


def overlay_text(info: FrameInfo, label: str = "") -> str:
    head = f"{label}   " if label else ""
    return f"{head}t {info.time:5.2f} s   {info.skill}   {info.speed:.2f} m/s"


def _font(size: int):
    from PIL import ImageFont
    try:
        return ImageFont.load_default(size=size)
    except TypeError:          # Pillow < 10.1
        return ImageFont.load_default()


def draw_overlay(img: np.ndarray, text: str) -> np.ndarray:
    """`text` in a dark band across the top of the frame."""
    from PIL import Image, ImageDraw
    im = Image.fromarray(img)
    d = ImageDraw.Draw(im)
    size = max(10, img.shape[0] // 24)
    band = size + 8
    d.rectangle([0, 0, img.shape[1], band], fill=(0, 0, 0))
    d.text((6, 4), text, fill=(255, 255, 255), font=_font(size))
    return np.asarray(im)


def _cycle_runner(sim):
    from ..runtime.executor import CycleRunner
    return CycleRunner(sim)


def _run_frames(sim, skills, plan, seed, fps, width, height, at: float | None = None,
                ball: tuple[float, float] | None = None, view: str = "follow"):
    """Frames of a run (every 1/fps s) and what each shows, driving the executor cycle by cycle."""
    r = _renderer(sim, width, height)
    sim.reset(seed)
    if ball is not None:
        sim.place_ball(ball)
    ex = _cycle_runner(sim)
    frames: list[np.ndarray] = []
    infos: list[FrameInfo] = []
    every = max(1, int(round(1.0 / (fps * ex.cycle))))
    window = max(1, int(round(1.0 / ex.cycle)))
    track: list[np.ndarray] = []
    n = 0
    t0 = ex.time

    def grab(name):
        pos = track[-1]
        back = track[max(0, len(track) - 1 - window)]
        dt = (len(track) - 1 - max(0, len(track) - 1 - window)) * ex.cycle
        speed = float(np.linalg.norm(pos[:2] - back[:2]) / dt) if dt > 0 else 0.0
        frames.append(_frame(r, sim, **VIEWS[view], relative=False))
        infos.append(FrameInfo(ex.time - t0, name, speed))

    try:
        with _Colours(sim):
            track.append(sim.torso_pose()[0])
            for name, secs in plan:
                ex.set_skill(skills[name])
                t_end = ex.time + secs
                while ex.time < t_end - 1e-9 or not (skills[name].loop or ex.done):
                    ex.step()
                    track.append(sim.torso_pose()[0])
                    n += 1
                    if at is None and n % every == 0:
                        grab(name)
            if at is not None:
                grab(plan[-1][0])
    finally:
        r.close()
    return frames, infos


def snapshot(sim, skills, plan, seed, out, width=640, height=480, ball=None) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    frames, infos = _run_frames(sim, skills, plan, seed, 25, width, height, at=0, ball=ball)
    plt.imsave(out, draw_overlay(frames[-1], overlay_text(infos[-1])))


def side_by_side(a: list[np.ndarray], b: list[np.ndarray], gap: int = 4) -> list[np.ndarray]:
    """Two frame sequences in one, left and right; the shorter holds its last frame."""
    n = max(len(a), len(b))
    out = []
    for i in range(n):
        fa, fb = a[min(i, len(a) - 1)], b[min(i, len(b) - 1)]
        sep = np.full((fa.shape[0], gap, 3), 255, dtype=fa.dtype)
        out.append(np.concatenate([fa, sep, fb], axis=1))
    return out


def video(sim, skills, plan, seed, out, fps=25, width=640, height=480, ball=None, compare=None,
          labels=("", ""), overlay: bool = True) -> int:
    """A video of the run (.gif or .mp4) with the overlay; `compare`: a second skills mapping
    (the same skills with other parameters) run with the same seed, side by side."""
    out = Path(out)
    frames, infos = _run_frames(sim, skills, plan, seed, fps, width, height, ball=ball)
    if overlay:
        frames = [draw_overlay(f, overlay_text(i, labels[0])) for f, i in zip(frames, infos)]
    if compare is not None:
        other, oinfos = _run_frames(sim, compare, plan, seed, fps, width, height, ball=ball)
        if overlay:
            other = [draw_overlay(f, overlay_text(i, labels[1])) for f, i in zip(other, oinfos)]
        frames = side_by_side(frames, other)
    if not frames:
        raise RenderError("the run produced no frames")
    if out.suffix.lower() == ".gif":
        from PIL import Image
        ims = [Image.fromarray(f) for f in frames]
        ims[0].save(out, save_all=True, append_images=ims[1:], duration=int(1000 / fps), loop=0)
    else:
        write_mp4(frames, out, fps)
    return len(frames)


def _pad(frame: np.ndarray, block: int = 16) -> np.ndarray:
    h, w = frame.shape[:2]
    H, W = -(-h // block) * block, -(-w // block) * block
    if (H, W) == (h, w):
        return np.ascontiguousarray(frame)
    out = np.zeros((H, W, 3), dtype=np.uint8)
    out[:h, :w] = frame
    return out


def ffmpeg_exe() -> str | None:
    """The ffmpeg that imageio-ffmpeg ships, else one on PATH, else None."""
    try:
        import imageio_ffmpeg
        return imageio_ffmpeg.get_ffmpeg_exe()
    except Exception:  # noqa: BLE001 - not installed, or its binary missing: try PATH
        import shutil
        return shutil.which("ffmpeg")


def write_mp4(frames: list[np.ndarray], out: str | Path, fps: int = 25) -> None:
    """H.264 MP4 through imageio-ffmpeg's ffmpeg (or one on PATH)."""
    exe = ffmpeg_exe()
    if exe is None:
        raise RenderError("writing .mp4 needs ffmpeg: pip install imageio-ffmpeg (a dependency of skilldsl) "
                          "or a system ffmpeg on PATH; .gif works without it")
    import subprocess
    frames = [_pad(f) for f in frames]
    h, w = frames[0].shape[:2]
    cmd = [exe, "-y", "-loglevel", "error", "-f", "rawvideo", "-vcodec", "rawvideo", "-pix_fmt", "rgb24",
           "-s", f"{w}x{h}", "-r", str(fps), "-i", "-", "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
           "-crf", "23", str(out)]
    try:
        p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    except OSError as exc:
        raise RenderError(f"cannot start ffmpeg ({exe}): {exc}") from None
    try:
        for f in frames:
            p.stdin.write(f.tobytes())
        p.stdin.close()
    except BrokenPipeError:
        pass
    err = p.stderr.read().decode(errors="replace")
    if p.wait() != 0:
        raise RenderError(f"ffmpeg could not write {out}: {err.strip()[-300:]}")


def view(sim, skills, plan, seed) -> None:
    """Run the plan in MuJoCo's interactive viewer at real time (needs a display)."""
    import time
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY") and os.name != "nt":
        raise RenderError("skilldsl view needs a display (DISPLAY is not set); use skilldsl render for files")
    import mujoco.viewer
    sim.reset(seed)
    ex = _cycle_runner(sim)
    try:
        with mujoco.viewer.launch_passive(sim.model, sim.data) as v:
            for name, secs in plan:
                ex.set_skill(skills[name])
                t_end = ex.time + secs
                while v.is_running() and (ex.time < t_end - 1e-9 or not (skills[name].loop or ex.done)):
                    t0 = time.perf_counter()
                    ex.step()
                    v.sync()
                    time.sleep(max(0.0, ex.cycle - (time.perf_counter() - t0)))
            while v.is_running():
                time.sleep(0.05)
    except RuntimeError as exc:
        raise RenderError(f"cannot open the viewer: {exc}") from None
