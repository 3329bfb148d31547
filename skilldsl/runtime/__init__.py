"""Run-time: the keyframe executor (timing, servo limits, fall detection)."""

from .falls import FallDetector, torso_angles
from .player import KeyframePlayer

__all__ = ["Executor", "CycleState", "KeyframePlayer", "FallDetector", "torso_angles"]


def __getattr__(name):  # the Executor needs the simulator (mujoco); import it lazily
    if name in ("Executor", "CycleState"):
        from . import executor
        return getattr(executor, name)
    raise AttributeError(name)
