"""The world: a Nao-like humanoid in MuJoCo (generated from the robot profile) on the 2010
field, with a ball; commands in, observations out. It knows nothing of skills, falls or graphs:
the controller that plays skills on it is skilldsl.runtime. Imports mujoco."""

from .model import build_mjcf, build_model
from .simulator import Observations, Simulator, Snapshot

__all__ = ["Simulator", "Observations", "Snapshot", "build_mjcf", "build_model"]
