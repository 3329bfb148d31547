"""Compiled skills: the one IR everything downstream reads.

A `SkillTemplate` is a checked skill with its parameters still symbolic; `template.compile(x)`
gives a `CompiledSkill` of plain numbers for a parameter vector (or mapping) without
re-parsing. A `CompiledSkill` holds, per keyframe, the complete commanded pose after the
keyframe (every joint of the robot, degrees), the gain scales in force, the wait and the
interpolation mode; reset, mirror and increaseTarget are resolved.

JSON form (docs/ir.md):
    {"skills": [{"name", "loop", "robot", "robot_type",
                 "keyframes": [{"index", "targets": {joint: deg}, "scales": {joint: factor},
                                "wait": s, "interp": "step"|"linear"}]}]}
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .expr import EvalError, Expr
from .params import ParamSpace
from .robot import RobotProfile


@dataclass(frozen=True)
class Keyframe:
    index: int                     # the number after KEYFRAME
    targets: dict[str, float]      # complete pose after this keyframe, degrees, every joint
    scales: dict[str, float]       # gain multipliers in force (joints absent: 1.0)
    wait: float                    # seconds from this keyframe's start to the next
    interp: str = "step"           # "step": targets at once; "linear": ramp over the wait

    def to_json(self) -> dict:
        return {"index": self.index, "targets": dict(self.targets), "scales": dict(self.scales),
                "wait": self.wait, "interp": self.interp}


@dataclass(frozen=True)
class CompiledSkill:
    name: str
    loop: bool
    keyframes: tuple[Keyframe, ...]
    robot: str = "nao"
    robot_type: int = 0

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(self.keyframes[0].targets) if self.keyframes else ()

    @property
    def duration(self) -> float:
        """Seconds of one pass through the keyframes."""
        return float(sum(k.wait for k in self.keyframes))

    def to_json(self) -> dict:
        return {"name": self.name, "loop": self.loop, "robot": self.robot, "robot_type": self.robot_type,
                "keyframes": [k.to_json() for k in self.keyframes]}

    @classmethod
    def from_json(cls, d: Mapping) -> "CompiledSkill":
        return cls(name=d["name"], loop=bool(d["loop"]), robot=d.get("robot", "nao"),
                   robot_type=int(d.get("robot_type", 0)),
                   keyframes=tuple(Keyframe(index=int(k.get("index", i + 1)),
                                            targets={j: float(v) for j, v in k["targets"].items()},
                                            scales={j: float(v) for j, v in k.get("scales", {}).items()},
                                            wait=float(k["wait"]), interp=k.get("interp", "step"))
                                   for i, k in enumerate(d["keyframes"])))

    def arrays(self, joint_order: Sequence[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(targets_deg [K,J], scales [K,J], waits [K], linear [K] bool) in `joint_order`."""
        t = np.array([[k.targets.get(j, 0.0) for j in joint_order] for k in self.keyframes], dtype=float)
        s = np.array([[k.scales.get(j, 1.0) for j in joint_order] for k in self.keyframes], dtype=float)
        w = np.array([k.wait for k in self.keyframes], dtype=float)
        lin = np.array([k.interp == "linear" for k in self.keyframes], dtype=bool)
        return t, s, w, lin


# ---------------------------------------------------------------------------------------------
# Templates: resolved statements with symbolic values. Built by skilldsl.lang.checker.

@dataclass(frozen=True)
class Op:
    kind: str                  # "set" | "inc" | "scale" | "reset"
    joint: str                 # canonical joint name (for reset: each joint of the group)
    value: Expr | None         # None for reset
    span: object = None        # where the statement was written (for diagnostics)


@dataclass(frozen=True)
class KeyframeTemplate:
    index: int
    ops: tuple[Op, ...]
    wait: Expr | None
    mirror_of: int | None = None     # position (0-based) of the keyframe mirrored
    interp: str = "step"


@dataclass
class SkillTemplate:
    name: str
    loop: bool
    robot: RobotProfile
    keyframes: tuple[KeyframeTemplate, ...]
    params: ParamSpace
    mirror_of: "SkillTemplate | None" = None   # SKILL x MIRROR y: the source template
    ut_mirror: bool = False                    # UT Austin Villa's convention (neck yaw kept)
    source: str = ""
    span: object = None
    extra: dict = field(default_factory=dict)  # e.g. IK statements kept for exporters

    def compile(self, values: Mapping[str, float] | np.ndarray | None = None, *, clamp: bool = True,
                on_clamp=None) -> CompiledSkill:
        """Plain numbers for one parameter vector (array in `self.params` order) or mapping (the
        defaults where None). `on_clamp(op, wanted, got)` is told of every target the joint limits
        clamp (the checker's warnings)."""
        if values is None:
            env = dict(zip(self.params.names, self.params.defaults))
        elif isinstance(values, Mapping):
            env = dict(zip(self.params.names, self.params.defaults))
            env.update({k.lstrip("$"): float(v) for k, v in values.items()})
        else:
            env = self.params.mapping(values)
        return self._compile_env(env, clamp, on_clamp)

    def _compile_env(self, env: Mapping[str, float], clamp: bool, on_clamp=None) -> CompiledSkill:
        """`on_clamp(op, wanted, got)` is told of every target the joint limits clamp."""
        if self.mirror_of is not None:
            src = self.mirror_of._compile_env(env, clamp)
            frames = []
            for k in src.keyframes:
                targets = self.robot.mirror_pose(k.targets, self.ut_mirror)
                scales = {self.robot.joint(j).mirror: s for j, s in k.scales.items()}
                frames.append(Keyframe(k.index, targets, scales, k.wait, k.interp))
            return CompiledSkill(self.name, self.loop, tuple(frames), self.robot.name, self.robot.type)
        robot = self.robot
        defaults = robot.default_pose()
        pose = dict(defaults)
        scales: dict[str, float] = {}
        frames: list[Keyframe] = []
        for kt in self.keyframes:
            wait = None
            if kt.mirror_of is not None:
                m = frames[kt.mirror_of]
                pose = robot.mirror_pose(m.targets, self.ut_mirror)
                wait = m.wait
            for op in kt.ops:
                if op.kind == "reset":
                    pose[op.joint] = defaults[op.joint]
                    continue
                v = op.value.eval(env)
                if op.kind == "scale":
                    scales[op.joint] = v
                    continue
                nv = pose[op.joint] + v if op.kind == "inc" else v
                cv = robot.joints[robot.index(op.joint)].clamp(nv)
                if cv != nv and on_clamp is not None:
                    on_clamp(op, nv, cv)
                pose[op.joint] = cv if clamp else nv
            if kt.wait is not None:
                wait = kt.wait.eval(env)
            frames.append(Keyframe(kt.index, dict(pose), dict(scales), float(wait or 0.0), kt.interp))
        return CompiledSkill(self.name, self.loop, tuple(frames), robot.name, robot.type)


__all__ = ["Keyframe", "CompiledSkill", "SkillTemplate", "KeyframeTemplate", "Op", "EvalError"]
