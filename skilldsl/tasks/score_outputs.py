"""What `skilldsl score` draws and counts from time-to-score trials (skilldsl.tasks.score):

- `run_stats(trials, agent)`: the transition and skill figures that `skilldsl graph render
  AGENT --stats stats.json` draws on the agent's edges;
- `plot_paths(trials, out)`: robot and ball paths of the recorded trials on the field, to scale;
- `plot_times(trials, out, cap_s)`: the histogram of times to score, the cap marked;
- `replay(trial, on_frame)` and `animate(trial, out)`: a recorded trial frame by frame, and a
  top-down video of it (MP4 through imageio-ffmpeg's ffmpeg, or a GIF where there is none).

Everything here works on recorded data (ScoreTrial.path / ball_path, one sample every
PATH_PERIOD s); nothing simulates. matplotlib (Agg) is imported on first use. Each picture is
written to a temporary file next to its target and moved into place (the output checked by
skilldsl.files.check_outputs first), so a reader never sees half a PNG.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

from ..sim.model import FIELD_LENGTH, FIELD_WIDTH, GOAL_DEPTH, GOAL_WIDTH
from .score import PATH_PERIOD, ScoreTrial

CENTRE_RADIUS = 1.8          # the 2010 field's centre circle (skilldsl.sim.model._field_lines)
BOX_DEPTH, BOX_WIDTH = 1.8, 3.9
TRIAL_COLOURS = ["#1f77b4", "#d62728", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2", "#bcbd22"]
FIELD_GREEN, LINE_WHITE = "#3f8f3f", "#f4f4f4"


# ---------------------------------------------------------------------------------------------
# stats.json

def run_stats(trials: Iterable[ScoreTrial], agent: str) -> dict:
    """{"agent", "runs", "transitions": [{"from", "to", "count", "falls"[, "reason": "fall"]}],
    "skills": [{"name", "time_s", "share", "entered", "falls"}]} over all trials: the skill
    machine's stats JSON (skilldsl.runtime.machine.stats_json) from the trials' records."""
    from ..runtime.machine import stats_json
    trials = list(trials)
    st = stats_json([t.record() for t in trials], agent)
    return {"agent": agent, "runs": len(trials), "transitions": st["transitions"], "skills": st["skills"]}


# ---------------------------------------------------------------------------------------------
# writing pictures

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _temp_next_to(path: Path) -> str:
    """An empty temporary file in `path`'s folder with the mode a new file gets there (umask)."""
    from ..files import _mode_for
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix or ".png")
    try:
        os.fchmod(fd, _mode_for(os.path.realpath(path)))
    finally:
        os.close(fd)
    return tmp


def save_figure(fig, path: str | Path, inputs: Iterable[str | Path] = (), dpi: int = 110) -> Path:
    """Save a matplotlib figure atomically (a temporary file next to the target, then moved)."""
    from ..files import check_outputs
    path = Path(path)
    check_outputs([path], inputs)
    tmp = _temp_next_to(path)
    try:
        fig.savefig(tmp, dpi=dpi)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        _plt().close(fig)
    return path


# ---------------------------------------------------------------------------------------------
# the field

def draw_field(ax, margin: float = 0.8) -> None:
    """The 2010 field to scale on `ax` (metres): grass, touchlines and goal lines, halfway line,
    centre circle and spot, goal boxes, and the goals (mouths GOAL_WIDTH wide, GOAL_DEPTH deep)
    at x = -9 (own, grey) and x = +9 (the opponent's, where the ball must go, yellow)."""
    from matplotlib.patches import Circle, Rectangle
    L, W = FIELD_LENGTH / 2, FIELD_WIDTH / 2
    ax.set_facecolor(FIELD_GREEN)
    kw = dict(color=LINE_WHITE, lw=1.4, zorder=1)
    ax.add_patch(Rectangle((-L, -W), 2 * L, 2 * W, fill=False, ec=LINE_WHITE, lw=1.6, zorder=1))
    ax.plot([0, 0], [-W, W], **kw)
    ax.add_patch(Circle((0, 0), CENTRE_RADIUS, fill=False, ec=LINE_WHITE, lw=1.4, zorder=1))
    ax.plot([0], [0], "o", color=LINE_WHITE, ms=3, zorder=1)
    for s in (-1, 1):
        x0 = s * L
        x1 = s * (L - BOX_DEPTH)
        ax.plot([x0, x1, x1, x0], [BOX_WIDTH / 2, BOX_WIDTH / 2, -BOX_WIDTH / 2, -BOX_WIDTH / 2], **kw)
        ax.add_patch(Rectangle((x0 if s > 0 else x0 - GOAL_DEPTH, -GOAL_WIDTH / 2), GOAL_DEPTH, GOAL_WIDTH,
                               fc="#f2d000" if s > 0 else "#b0b0b0", ec="black", lw=1.0, alpha=0.9, zorder=2))
    ax.text(L - 0.15, GOAL_WIDTH / 2 + 0.15, "goal", ha="right", va="bottom", fontsize=7, color="white")
    ax.set_xlim(-L - margin, L + margin)
    ax.set_ylim(-W - margin, W + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m): towards the opponent goal")
    ax.set_ylabel("y (m)")


def _recorded(trials: Iterable[ScoreTrial]) -> list[ScoreTrial]:
    return [t for t in trials if t.path is not None and len(t.path)]


def paths_figure(trials: Iterable[ScoreTrial], title: str = ""):
    """Robot paths (solid, one colour per trial) and ball paths (dashed, the same colour) of the
    trials that recorded them; start marked o, end marked x (a star for the ball of a goal)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 6.6))
    draw_field(ax)
    rec = _recorded(trials)
    for i, t in enumerate(rec):
        c = TRIAL_COLOURS[i % len(TRIAL_COLOURS)]
        p = np.asarray(t.path, dtype=float)
        ax.plot(p[:, 0], p[:, 1], "-", color=c, lw=1.5, zorder=3,
                label=f"seed {t.seed}: {t.outcome} {t.time_s:.1f} s" + (f", {t.falls} fall(s)" if t.falls else ""))
        ax.plot(p[0, 0], p[0, 1], "o", color=c, ms=6, mec="black", zorder=4)
        ax.plot(p[-1, 0], p[-1, 1], "x", color=c, ms=8, mew=2, zorder=4)
        b = np.asarray(t.ball_path, dtype=float) if t.ball_path is not None else np.zeros((0, 2))
        if len(b):
            ax.plot(b[:, 0], b[:, 1], "--", color=c, lw=1.2, zorder=3)
            ax.plot(b[-1, 0], b[-1, 1], "*" if t.scored else "s", color=c, ms=10 if t.scored else 5,
                    mec="black", zorder=4)
    if rec:
        ax.plot([], [], "k-", label="robot")
        ax.plot([], [], "k--", label="ball")
        ax.legend(loc="lower left", fontsize=7, framealpha=0.85)
    else:
        ax.text(0, 0.5, "no recorded paths", ha="center", color="white")
    ax.set_title(title or "robot and ball paths (start o, end x; a goal's ball *)")
    fig.tight_layout()
    return fig


def plot_paths(trials: Iterable[ScoreTrial], out: str | Path, title: str = "", inputs=()) -> Path:
    return save_figure(paths_figure(trials, title), out, inputs)


def times_figure(trials: Iterable[ScoreTrial], cap_s: float, title: str = ""):
    """A histogram of the times to score, goals and the rest (cap, own goal, stuck: scored the
    cap) stacked; the cap, the mean and the median marked."""
    plt = _plt()
    trials = list(trials)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    goals = [t.time_s for t in trials if t.scored]
    rest = [t.time_s for t in trials if not t.scored]
    bins = np.linspace(0.0, max(cap_s, max((t.time_s for t in trials), default=cap_s)) * 1.02, 31)
    ax.hist([goals, rest], bins=bins, stacked=True, color=["#2a7ab9", "#c44e52"],
            label=[f"goals ({len(goals)})", f"not scored, counted as the cap ({len(rest)})"])
    ax.axvline(cap_s, color="black", ls=":", lw=1.5, label=f"cap {cap_s:g} s")
    if trials:
        times = np.array([t.time_s for t in trials])
        ax.axvline(times.mean(), color="#333333", lw=1.5, label=f"mean {times.mean():.1f} s")
        ax.axvline(float(np.median(times)), color="#333333", ls="--", lw=1.2,
                   label=f"median {float(np.median(times)):.1f} s")
    from matplotlib.ticker import MaxNLocator
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("time to score (s)")
    ax.set_ylabel("trials")
    ax.set_title(title or f"time to score over {len(trials)} trial(s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_times(trials: Iterable[ScoreTrial], out: str | Path, cap_s: float, title: str = "", inputs=()) -> Path:
    return save_figure(times_figure(trials, cap_s, title), out, inputs)


# ---------------------------------------------------------------------------------------------
# replay and video

def replay(trial: ScoreTrial, on_frame: Callable[[float, np.ndarray, np.ndarray | None], None],
           every: int = 1) -> int:
    """Call on_frame(t, robot (x, y, yaw_deg), ball (x, y) or None) for every `every`-th recorded
    sample of the trial (PATH_PERIOD s apart), and for the last; the number of frames. The trial
    must have recorded its paths (score_trial(..., record_paths=True))."""
    if trial.path is None or not len(trial.path):
        raise ValueError(f"trial seed {trial.seed} has no recorded path (only the first trials record one)")
    path = np.asarray(trial.path, dtype=float)
    ball = np.asarray(trial.ball_path, dtype=float) if trial.ball_path is not None else np.zeros((0, 2))
    idx = list(range(0, len(path), max(1, every)))
    if idx[-1] != len(path) - 1:
        idx.append(len(path) - 1)
    for i in idx:
        on_frame(i * PATH_PERIOD, path[i], ball[i] if i < len(ball) else None)
    return len(idx)


def animation_frames(trial: ScoreTrial, *, max_frames: int = 400, width: int = 640, trail_s: float = 8.0,
                     label: str = "") -> tuple[list[np.ndarray], float]:
    """Top-down frames (RGB arrays) of a recorded trial: the field, the robot (a disc with its
    heading), the ball, the last `trail_s` seconds of both paths; (frames, simulated seconds
    per frame). Long trials are sampled down to `max_frames`."""
    plt = _plt()
    from matplotlib.patches import Circle
    n = len(trial.path)
    every = max(1, math.ceil(n / max_frames))
    dpi = 100
    width = 16 * max(10, round(width / 16))
    height = 16 * round(width * 0.72 / 16)            # whole macroblocks: no padding stripe in the MP4
    fig, ax = plt.subplots(figsize=(width / dpi, height / dpi), dpi=dpi)
    draw_field(ax, margin=0.5)
    ax.set_xlabel("")
    ax.set_ylabel("")
    fig.subplots_adjust(left=0.04, right=0.99, top=0.93, bottom=0.05)
    robot_trail, = ax.plot([], [], "-", color="#1f3fbf", lw=1.5, alpha=0.7, zorder=3, animated=True)
    ball_trail, = ax.plot([], [], "--", color="white", lw=1.0, alpha=0.8, zorder=3, animated=True)
    robot = Circle((0, 0), 0.2, fc="#1f3fbf", ec="black", zorder=5, animated=True)
    ax.add_patch(robot)
    heading, = ax.plot([], [], "-", color="#ffcc00", lw=2.5, zorder=6, animated=True)
    ball = Circle((0, 0), 0.11, fc="white", ec="black", zorder=6, animated=True)
    ax.add_patch(ball)
    title = fig.text(0.5, 0.965, "", ha="center", va="center", fontsize=11, animated=True)
    moving = (robot_trail, ball_trail, robot, heading, ball, title)
    path = np.asarray(trial.path, dtype=float)
    bpath = np.asarray(trial.ball_path, dtype=float) if trial.ball_path is not None else np.zeros((0, 2))
    keep = max(1, int(round(trail_s / PATH_PERIOD)))
    frames: list[np.ndarray] = []
    fig.canvas.draw()                                 # the field once; each frame draws only what moves
    background = fig.canvas.copy_from_bbox(fig.bbox)

    def frame(t, r, b):
        i = int(round(t / PATH_PERIOD))
        lo = max(0, i - keep)
        robot_trail.set_data(path[lo:i + 1, 0], path[lo:i + 1, 1])
        robot.center = (r[0], r[1])
        yaw = math.radians(r[2])
        heading.set_data([r[0], r[0] + 0.45 * math.cos(yaw)], [r[1], r[1] + 0.45 * math.sin(yaw)])
        if b is not None:
            ball.center = (b[0], b[1])
            ball_trail.set_data(bpath[lo:i + 1, 0], bpath[lo:i + 1, 1])
        title.set_text(f"{label + '  ' if label else ''}seed {trial.seed}   t = {t:6.1f} s"
                       + (f"   ({trial.outcome} at {trial.time_s:.1f} s)" if i >= n - 1 else ""))
        fig.canvas.restore_region(background)
        for a in moving:
            fig.draw_artist(a)
        frames.append(np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy())

    try:
        replay(trial, frame, every)
    finally:
        plt.close(fig)
    return frames, every * PATH_PERIOD


def animate(trial: ScoreTrial, out: str | Path, *, fps: int = 20, max_frames: int = 400, label: str = "",
            inputs=()) -> Path:
    """A top-down video of a recorded trial. `out` ending in .mp4 is encoded with the ffmpeg of
    imageio-ffmpeg (or one on PATH); where there is none the video is written as a GIF next to
    it (the same name, .gif). The path written."""
    from ..files import check_outputs
    from ..sim.render import ffmpeg_exe, write_mp4
    out = Path(out)
    if out.suffix.lower() != ".gif" and ffmpeg_exe() is None:
        out = out.with_suffix(".gif")
    check_outputs([out], inputs)
    frames, _ = animation_frames(trial, max_frames=max_frames, label=label)
    tmp = _temp_next_to(out)
    try:
        if out.suffix.lower() == ".gif":
            from PIL import Image
            ims = [Image.fromarray(f) for f in frames]
            ims[0].save(tmp, format="GIF", save_all=True, append_images=ims[1:], duration=int(1000 / fps), loop=0)
        else:
            write_mp4(frames, tmp, fps)
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return out


__all__ = [
    "animate",
    "animation_frames",
    "draw_field",
    "paths_figure",
    "plot_paths",
    "plot_times",
    "replay",
    "run_stats",
    "save_figure",
    "times_figure",
]
