"""Compiled skills built from Python (tests, tuning scripts): each frame sets some joints on top
of the previous pose, starting from the robot's reset pose, as the language's setTarget does."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..robot import RobotProfile
from ..skill import CompiledSkill, Keyframe


def skill_from_frames(robot: RobotProfile, name: str, frames: Sequence[Mapping], loop: bool = False) -> CompiledSkill:
    """frames: dicts with "set" {joint: deg}, "wait" s, optional "interp", "scale" {joint: f},
    "mirror": position (0-based) of an earlier frame whose resulting pose is mirrored L/R."""
    pose = robot.default_pose()
    scales: dict[str, float] = {}
    out: list[Keyframe] = []
    for i, f in enumerate(frames):
        wait = f.get("wait")
        if f.get("mirror") is not None:
            src = out[f["mirror"]]
            pose = robot.mirror_pose(src.targets)
            wait = src.wait if wait is None else wait
        for j, v in f.get("set", {}).items():
            c = robot.resolve(j)
            pose[c] = robot.joint(c).clamp(float(v))
        for j, v in f.get("scale", {}).items():
            scales[robot.resolve(j)] = float(v)
        out.append(Keyframe(i + 1, dict(pose), dict(scales), float(wait or 0.0), f.get("interp", "step")))
    return CompiledSkill(name, loop, tuple(out), robot.name, robot.type)


def mirror_skill(robot: RobotProfile, skill: CompiledSkill, name: str) -> CompiledSkill:
    frames = tuple(Keyframe(k.index, robot.mirror_pose(k.targets), {robot.joint(j).mirror: s for j, s in k.scales.items()},
                            k.wait, k.interp) for k in skill.keyframes)
    return CompiledSkill(name, skill.loop, frames, skill.robot, skill.robot_type)
