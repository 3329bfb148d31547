"""sim, render, view: skills on the simulated robot."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ..diagnostics import Severity, render_all
from ..sim.model import TIMESTEP
from .argtypes import SEED, finite, positive, whole
from .report import fail, use_color


def _load(args):
    """(skills, None) or (None, exit code) after printing what went wrong."""
    from ..robot import ProfileError
    from ..sim.load import skills_for_run
    path = Path(args.file)
    if not path.is_file():
        return None, fail(f"{path}: no such file")
    try:
        skills, diags = skills_for_run(path, args.params or (), args.robot_type)
    except ProfileError as exc:
        return None, fail(str(exc))
    errors = [d for d in diags if d.severity is Severity.ERROR]
    if errors:
        print(render_all(diags), file=sys.stderr)
        return None, 1
    pwarn = [d for d in diags if d.code.startswith("P")]     # parameter files: say what was not used
    if pwarn:
        print(render_all(pwarn, color=use_color(sys.stderr)), file=sys.stderr)
    if args.skill is None:
        from ..runtime.episode import SUPPORT_SKILLS
        own = [n for n in skills if n not in SUPPORT_SKILLS] or list(skills)
        if len(own) != 1:
            return None, fail(f"{path} holds several skills; name one with --skill ({', '.join(sorted(skills))})")
        args.skill = own[0]
    if args.skill not in skills:
        from ..diagnostics import did_you_mean
        hint = did_you_mean(args.skill, list(skills))
        return None, fail(f"{path}: no skill '{args.skill}'{(' ' + hint) if hint else ''} (skills: {', '.join(sorted(skills))})")
    return skills, None


def _plan(skills, name: str, seconds: float | None, lead_in: float):
    sk = skills[name]
    if seconds is None:
        seconds = 15.0 if sk.loop else sk.duration + 1.0
    plan = []
    if name != "Stand" and "Stand" in skills and lead_in > 0:
        plan.append(("Stand", lead_in))
    plan.append((name, seconds))
    return plan


class _BadOption(Exception):
    pass


def mujoco_problem() -> str | None:
    """Why MuJoCo cannot be loaded here (a MUJOCO_GL backend whose library is missing), or None."""
    import os
    try:
        import mujoco  # noqa: F401
    except Exception as exc:  # noqa: BLE001 - mujoco's GL set-up fails with ImportError, AttributeError, ...
        gl = os.environ.get("MUJOCO_GL")
        lib = {"osmesa": "libosmesa6", "egl": "libegl1", "glfw": "libglfw3"}.get(gl or "", "")
        why = f"{type(exc).__name__}: {exc}"
        if gl:
            return (f"cannot load MuJoCo with MUJOCO_GL={gl} ({why}); install its library"
                    + (f" (Debian/Ubuntu package {lib})" if lib else "")
                    + ", or choose another backend (MUJOCO_GL=egl or osmesa), or unset MUJOCO_GL for sim")
        return f"cannot load MuJoCo ({why})"
    return None


def _finite(o):
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    return o


def _output_problem(out: Path) -> str | None:
    import os
    parent = out.parent
    if out.is_dir():
        return f"{out} is a folder; give a file name"
    if not parent.is_dir():
        what = "is not a folder" if parent.exists() else "does not exist"
        return f"{out}: cannot write it: {parent} {what}"
    if not os.access(parent, os.W_OK):
        return f"{out}: cannot write it: the folder {parent} is not writable"
    return None


def _simulator(args):
    from ..sim import Simulator
    try:
        return Simulator(robot_type=args.robot_type, noise=not args.no_noise, timestep=args.timestep)
    except ValueError as exc:
        raise _BadOption(f"--timestep: {exc}") from None


def cmd_sim(args) -> int:
    skills, code = _load(args)
    if skills is None:
        return code
    why = mujoco_problem()
    if why:
        return fail(why)
    if args.seconds is not None and not (args.seconds > 0 and math.isfinite(args.seconds)):
        return fail(f"--seconds must be a positive number, not {args.seconds}")
    plan = _plan(skills, args.skill, args.seconds, args.lead_in)
    try:
        sim = _simulator(args)
    except _BadOption as exc:
        return fail(str(exc))
    ball = None
    if args.ball is not None:
        ball = tuple(args.ball)
    start = {"front": "front", "back": "back"}.get(args.start)
    try:
        from ..runtime.episode import run_plan
        res = run_plan(sim, skills, plan, args.seed, recover=not args.no_recover, ball=ball, start=start)
    except KeyboardInterrupt:
        return fail("interrupted", 130)
    if args.format == "json":
        out = {"skill": args.skill, "seed": args.seed, "robot_type": args.robot_type, "noise": not args.no_noise}
        out.update(res.to_json())
        out["plan"] = [list(p) for p in plan]
        print(json.dumps(_finite(out), indent=2, allow_nan=False))     # strict JSON: NaN becomes null
    else:
        speed = res.speed
        ratio = res.sim_seconds / res.wall_seconds if res.wall_seconds > 0 else float("inf")
        print(f"{args.skill} on nao type {args.robot_type}, seed {args.seed}, noise {'off' if args.no_noise else 'on'}; "
              f"plan {', '.join(f'{n} {s:g}s' for n, s in plan)}")
        print(f"  displacement  forward {res.forward_m:+.3f} m   lateral {res.lateral_m:+.3f} m   "
              f"over {res.measured_seconds:.2f} s")
        print(f"  speed         {speed:+.3f} m/s forward   turn {res.turn_deg:+.1f} deg "
              f"({res.turn_deg / res.measured_seconds if res.measured_seconds else 0:+.1f} deg/s)")
        falls = ", ".join(f"{t:.2f} s" for t in res.falls) or "none"
        print(f"  falls         {falls}" + (f" (recovered {res.recovered})" if res.falls else ""))
        if start:
            print(f"  get-up        started lying on the {start}: {'up' if res.recovered else 'did not get up'}")
        print(f"  torso pitch   mean {res.pitch_mean_deg:+.1f}, peak {res.pitch_peak_deg:.1f} deg;  "
              f"roll mean {res.roll_mean_deg:+.1f}, peak {res.roll_peak_deg:.1f} deg")
        print(f"  flight        {100 * res.flight_fraction:.1f}% of cycles   lateral drift {res.lateral_drift_m:.3f} m   "
              f"torque saturation {res.saturation_s:.2f} s")
        if res.ball_displacement is not None:
            print(f"  ball          moved ({res.ball_displacement[0]:+.2f}, {res.ball_displacement[1]:+.2f}) m")
        print(f"  time          {res.sim_seconds:.2f} s simulated in {res.wall_seconds:.2f} s wall ({ratio:.0f}x real time)")
        if res.unstable:
            print("  warning: the physics diverged (NaN); the run stopped there", file=sys.stderr)
    return 0


def _compare_skills(args, which: str):
    """Skills compiled with the parameter file `which` ('seed': the file's own defaults) on top of
    --params; (skills, None) or (None, exit code)."""
    from ..robot import ProfileError
    from ..sim.load import skills_for_run
    extra = [] if which.lower() in ("seed", "defaults") else [which]
    if extra and not Path(which).is_file():
        return None, fail(f"--compare: {which}: no such parameter file (or write 'seed' for the skill's defaults)")
    try:
        skills, diags = skills_for_run(Path(args.file), list(args.params or ()) + extra, args.robot_type)
    except ProfileError as exc:
        return None, fail(str(exc))
    if any(d.severity is Severity.ERROR for d in diags):
        print(render_all(diags), file=sys.stderr)
        return None, 1
    return skills, None


def _compare_label(which: str) -> str:
    return "seed" if which.lower() in ("seed", "defaults") else Path(which).name


def cmd_render(args) -> int:
    import os
    os.environ.setdefault("MUJOCO_GL", "egl")     # before mujoco is imported: offscreen by default
    skills, code = _load(args)
    if skills is None:
        return code
    out = Path(args.output)
    suffix = out.suffix.lower()
    if suffix not in (".png", ".gif", ".mp4"):
        return fail(f"{out}: the output must end in .png (keyframe contact sheet or --at snapshot), .gif or .mp4")
    from ..files import output_conflict
    why = output_conflict(out, [args.file, *(args.params or ())]) or _output_problem(out) or mujoco_problem()
    if why:
        return fail(why)
    labels = ("", "")
    pair = None
    if args.compare is not None:
        if suffix == ".png" and args.at is not None:
            return fail("--compare draws a contact sheet (.png) or a video (.gif, .mp4), not an --at snapshot")
        a, code = _compare_skills(args, args.compare[0])
        if a is None:
            return code
        b, code = _compare_skills(args, args.compare[1])
        if b is None:
            return code
        skills, pair = a, b
        labels = (_compare_label(args.compare[0]), _compare_label(args.compare[1]))
    from ..sim import render as R
    ball = tuple(args.ball) if args.ball is not None else R.kick_ball(args.skill)
    try:
        sim = _simulator(args)
        if suffix == ".png" and args.at is None:
            R.contact_sheet(sim, skills[args.skill], out, width=args.width, height=args.height, ball=ball,
                            compare=pair[args.skill] if pair else None, labels=labels)
            print(f"wrote {out} (each keyframe of {args.skill} from the side and the front"
                  f"{', ' + ' vs '.join(labels) if pair else ''})")
        elif suffix == ".png":
            plan = _plan(skills, args.skill, args.at, args.lead_in)
            R.snapshot(sim, skills, plan, args.seed, out, width=args.width, height=args.height, ball=ball)
            print(f"wrote {out} ({args.skill} at {args.at:g} s)")
        else:
            plan = _plan(skills, args.skill, args.seconds, args.lead_in)
            n = R.video(sim, skills, plan, args.seed, out, fps=args.fps, width=args.width, height=args.height,
                        ball=ball, compare=pair, labels=labels)
            print(f"wrote {out} ({n} frames{', ' + ' | '.join(labels) + ' side by side' if pair else ''})")
    except (R.RenderError, _BadOption) as exc:
        return fail(str(exc))
    except OSError as exc:
        return fail(f"{out}: cannot write it ({exc.strerror or exc})")
    except KeyboardInterrupt:
        return fail("interrupted", 130)
    return 0


def cmd_view(args) -> int:
    skills, code = _load(args)
    if skills is None:
        return code
    why = mujoco_problem()
    if why:
        return fail(why)
    from ..sim import render as R
    plan = _plan(skills, args.skill, args.seconds, args.lead_in)
    try:
        R.view(_simulator(args), skills, plan, args.seed)
    except (R.RenderError, _BadOption) as exc:
        return fail(str(exc))
    except KeyboardInterrupt:
        return 130
    return 0


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="SKILLFILE", help="the .skill file holding the skill")
    p.add_argument("--skill", metavar="NAME", help="the skill to run (needed when the file has several)")
    p.add_argument("--params", action="append", metavar="P", help="parameter file (TOML or UT tab form); repeatable")
    p.add_argument("--robot-type", type=int, default=0, choices=range(5), metavar="T", help="robot type 0-4 (default 0)")
    p.add_argument("--seed", type=SEED, default=0, help="noise seed, a whole number >= 0 (default 0)")
    p.add_argument("--no-noise", action="store_true", help="no actuation noise, no initial-pose perturbation")
    p.add_argument("--timestep", type=positive(), default=TIMESTEP, help=f"physics timestep in s (default {TIMESTEP})")
    p.add_argument("--lead-in", type=positive(allow_zero=True), default=0.5, metavar="S", help="seconds of Stand before the skill (default 0.5)")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sim", help="run a skill on the simulated robot and print what it did")
    _common(p)
    p.add_argument("--seconds", type=positive(), metavar="S", help="how long (default: 15 s for LOOP skills, one pass + 1 s otherwise)")
    p.add_argument("--no-recover", action="store_true", help="stop at a fall instead of getting up")
    p.add_argument("--ball", type=finite, nargs=2, metavar=("X", "Y"), help="place the ball at (X, Y) m")
    p.add_argument("--start", choices=("stand", "front", "back"), default="stand", help="start standing or lying down")
    p.add_argument("--format", choices=("text", "json"), default="text", help="text (default) or json")
    p.set_defaults(func=cmd_sim)

    p = sub.add_parser("render", help="draw a skill: keyframe contact sheet (.png) or a video of a run (.gif, .mp4)")
    _common(p)
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="the file to write: .png (keyframe contact sheet, or --at snapshot), .gif or .mp4")
    p.add_argument("--seconds", type=positive(), metavar="S", help="video length (default as for sim)")
    p.add_argument("--at", type=positive(allow_zero=True), metavar="S",
                   help="for .png: a snapshot of the run at S seconds instead of the contact sheet")
    p.add_argument("--fps", type=whole(1, 240), default=25, help="video frames per second, 1-240 (default 25)")
    p.add_argument("--width", type=whole(16, 4096), default=640, help="image width in pixels (default 640)")
    p.add_argument("--height", type=whole(16, 4096), default=480, help="image height in pixels (default 480)")
    p.add_argument("--ball", type=finite, nargs=2, metavar=("X", "Y"),
                   help="place the ball at (X, Y) m (default for kick skills: in front of the kicking foot)")
    p.add_argument("--compare", nargs=2, metavar=("A", "B"),
                   help="two parameter files side by side, e.g. 'seed runs/.../best_params.toml' "
                        "('seed': the skill's own defaults); same noise seed for both")
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("view", help="run a skill in MuJoCo's interactive viewer (needs a display)")
    _common(p)
    p.add_argument("--seconds", type=positive(), metavar="S", help="how long (default as for sim)")
    p.set_defaults(func=cmd_view)
