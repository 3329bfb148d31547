"""The simulator: a Nao-like humanoid in MuJoCo (generated from the robot profile), the 2010
field, and runs of compiled skills. Imports mujoco."""

from .model import build_mjcf, build_model
from .result import RunResult
from .simulator import PlanError, Simulator

__all__ = ["Simulator", "RunResult", "PlanError", "build_mjcf", "build_model"]
