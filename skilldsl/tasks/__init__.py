"""Tasks: (parameter values, seed) -> fitness, by running skills on the simulated robot.
Importing this package does not import mujoco; the simulator is built on first evaluation."""

from .base import Evaluation, Task
from .quadratic import NoisyQuadratic
from .skills import TASKS, Kick, SkillTask, Turn, WalkBack, WalkFront, WalkSide, make_task

__all__ = ["Evaluation", "Task", "NoisyQuadratic", "TASKS", "SkillTask", "WalkFront", "WalkBack", "WalkSide",
           "Turn", "Kick", "make_task"]
