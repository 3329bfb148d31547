"""Agent graphs: the skills an agent has and the legal transitions between them (the paper's
Figure 4), as a small language (grammar/agent.lark), checks, routes, decoupling and drawings.

    from skilldsl.graph import load_agent, check, route, next_skill
    agent = load_agent("library/agents/A2.agent")
    diags = check(agent)                              # list[Diagnostic]
    route(agent, "WalkFront_F", "Turn_L")             # ['WalkFront_F', 'WalkFront_S', 'Turn_L']
    agent.getup_for("front")                          # 'GetUp_Front' (ON FALL FRONT -> GetUp_Front)
    runnable_diagnostics(agent)                       # the skill machine's pre-flight: errors only

Nothing here imports mujoco, cma or matplotlib.
"""

from __future__ import annotations

from pathlib import Path

from .checks import DEFAULT_MAX_JUMP_DEG, check, pose_jump, runnable_diagnostics
from .load import library_skill_files, load_agent, load_agent_text
from .model import AgentGraph, BehaviourRef, Edge, FallRule, LoadedSkill, SkillNode
from .ast import AgentFile
from .parser import parse_agent_text
from .routing import NoRoute, find_route, next_skill, route, route_table


def lint_agent(path: str | Path, *, max_jump: float | None = DEFAULT_MAX_JUMP_DEG, allow=()) -> list:
    """Every diagnostic for an agent file (syntax, names, files, graph checks); never raises.
    `allow`: folders besides the agent's own and the library that USE and WITH may read."""
    return check(load_agent(path, allow=allow), max_jump=max_jump)


def is_agent_file(path: str | Path) -> bool:
    return str(path).endswith(".agent")


__all__ = ["AgentGraph", "AgentFile", "BehaviourRef", "Edge", "FallRule", "LoadedSkill", "SkillNode", "NoRoute",
           "DEFAULT_MAX_JUMP_DEG", "check", "find_route", "is_agent_file", "library_skill_files", "lint_agent",
           "load_agent", "load_agent_text", "next_skill", "parse_agent_text", "pose_jump", "route", "route_table",
           "runnable_diagnostics"]
