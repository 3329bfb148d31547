"""Pictures of skills: a keyframe contact sheet, a snapshot, a video (gif / mp4), and MuJoCo's
interactive viewer. Offscreen rendering needs an OpenGL backend: set MUJOCO_GL=egl (package
libegl1 on Debian/Ubuntu) or MUJOCO_GL=osmesa (libosmesa6) where there is no display."""

from __future__ import annotations

import math
import os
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


def _camera(sim, distance: float = 1.1, azimuth: float = 135.0, elevation: float = -15.0):
    import mujoco
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    pos, _ = sim.torso_pose()
    cam.lookat[:] = (pos[0], pos[1], 0.25)
    cam.distance, cam.azimuth, cam.elevation = distance, azimuth, elevation
    return cam


def _frame(r, sim, **cam) -> np.ndarray:
    r.update_scene(sim.data, camera=_camera(sim, **cam))
    return r.render().copy()


def pose_image(sim, pose_deg: dict, width: int = 320, height: int = 320, renderer=None) -> np.ndarray:
    """The robot standing still in a pose (no physics), as an RGB array."""
    import mujoco
    sim.noise, noise = False, sim.noise
    try:
        sim.reset(0, pose=pose_deg)
    finally:
        sim.noise = noise
    mujoco.mj_forward(sim.model, sim.data)
    r = renderer or _renderer(sim, width, height)
    return _frame(r, sim)


def contact_sheet(sim, skill, out: str | Path, width: int = 640, height: int = 480) -> None:
    """One image per keyframe's resulting pose, in a grid, labelled, saved as PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    frames = skill.keyframes
    if not frames:
        raise RenderError(f"skill {skill.name} has no keyframes")
    n = len(frames)
    cols = min(n, 4)
    rows = math.ceil(n / cols)
    cell = 320
    r = _renderer(sim, cell, cell)
    fig, axes = plt.subplots(rows, cols, figsize=(3 * cols, 3.2 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for i, k in enumerate(frames):
        img = pose_image(sim, k.targets, renderer=r)
        ax = axes.flat[i]
        ax.imshow(img)
        ax.set_title(f"KEYFRAME {k.index}  wait {k.wait:g} s{'  LINEAR' if k.interp == 'linear' else ''}", fontsize=8)
    fig.suptitle(f"{skill.name}{'  (LOOP)' if skill.loop else ''}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    r.close()


def _run_frames(sim, skills, plan, seed, fps, width, height, at: float | None = None):
    """Frames of a run (every 1/fps s), driving the executor cycle by cycle."""
    r = _renderer(sim, width, height)
    sim.reset(seed)
    ex = sim.executor()
    frames = []
    every = max(1, int(round(1.0 / (fps * ex.cycle))))
    n = 0
    for name, secs in plan:
        ex.set_skill(skills[name])
        t_end = ex.time + secs
        while ex.time < t_end - 1e-9 or not (skills[name].loop or ex.done):
            ex.step()
            n += 1
            if at is None and n % every == 0:
                frames.append(_frame(r, sim))
    if at is not None:
        frames.append(_frame(r, sim))
    r.close()
    return frames


def snapshot(sim, skills, plan, seed, out, width=640, height=480) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    img = _run_frames(sim, skills, plan, seed, 25, width, height, at=0)[-1]
    plt.imsave(out, img)


def video(sim, skills, plan, seed, out, fps=25, width=640, height=480) -> int:
    out = Path(out)
    frames = _run_frames(sim, skills, plan, seed, fps, width, height)
    if not frames:
        raise RenderError("the run produced no frames")
    if out.suffix.lower() == ".gif":
        from PIL import Image
        ims = [Image.fromarray(f) for f in frames]
        ims[0].save(out, save_all=True, append_images=ims[1:], duration=int(1000 / fps), loop=0)
    else:
        import matplotlib
        matplotlib.use("Agg")
        from matplotlib import animation
        import matplotlib.pyplot as plt
        if not animation.writers.is_available("ffmpeg"):
            raise RenderError("writing .mp4 needs ffmpeg on PATH (Debian/Ubuntu package ffmpeg); .gif works without it")
        fig = plt.figure(figsize=(width / 100, height / 100), dpi=100)
        ax = fig.add_axes([0, 0, 1, 1]); ax.axis("off")
        im = ax.imshow(frames[0])
        w = animation.FFMpegWriter(fps=fps)
        with w.saving(fig, str(out), dpi=100):
            for f in frames:
                im.set_data(f)
                w.grab_frame()
        plt.close(fig)
    return len(frames)


def view(sim, skills, plan, seed) -> None:
    """Run the plan in MuJoCo's interactive viewer at real time (needs a display)."""
    import time
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY") and os.name != "nt":
        raise RenderError("skilldsl view needs a display (DISPLAY is not set); use skilldsl render for files")
    import mujoco.viewer
    sim.reset(seed)
    ex = sim.executor()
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
