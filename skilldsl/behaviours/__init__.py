"""Behaviours: the decision rule that names the skill the robot should play (the paper's
DriveBallToGoal), its thresholds as a ParamSpace, and the robot's senses (docs/behaviours.md).

    spec, diags = load_behaviour(None, agent_skill_names)   # library/behaviours/drive_ball_to_goal.toml
    beh = spec.build(Senses(world, seed))
    beh.reset(seed)
    skill = beh.decide(view)            # view: .time .skill .skill_time .done .lying
"""

from .drive import DriveBallToGoal, SPACE, MEANING, ROLES, REQUIRED_ROLES, OPTIONAL_ROLES, STATES, GOAL, AIM
from .params import BehaviourSpec, load_behaviour, parse_behaviour, default_path
from .senses import Percept, Senses, POSE_SIGMA_DEG, POSE_SIGMA_M

__all__ = ["DriveBallToGoal", "BehaviourSpec", "load_behaviour", "parse_behaviour", "default_path",
           "Senses", "Percept", "SPACE", "MEANING", "ROLES", "REQUIRED_ROLES", "OPTIONAL_ROLES", "STATES",
           "GOAL", "AIM", "POSE_SIGMA_M", "POSE_SIGMA_DEG"]
