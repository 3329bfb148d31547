"""Run-time: the controller. Keyframe player, servo model, fall detector, and the trial that
plays compiled skills on a world (skilldsl.sim) through open-loop segments rolled out in C."""

from .falls import FallDetector, torso_angles
from .player import KeyframePlayer
from .result import RunResult
from .servo import CommandNoise, Servo
from .episode import PlanError, Trial, run_many, run_plan

__all__ = ["CycleRunner", "CycleState", "KeyframePlayer", "FallDetector", "torso_angles", "RunResult", "Servo",
           "CommandNoise", "PlanError", "Trial", "run_plan", "run_many"]


def __getattr__(name):
    if name in ("CycleRunner", "CycleState"):
        from . import executor
        return getattr(executor, name)
    raise AttributeError(name)
