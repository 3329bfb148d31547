"""skilldsl: humanoid robot skills as text: write them, check them, run them in simulation and
optimise them (docs/api.md).

    import skilldsl
    mod = skilldsl.load_file("library/skills/walk.skill")     # parse and check: .diagnostics, .skills
    walk = mod.skills["WalkFront_S"].compile()                # plain keyframes at the defaults
    agent = skilldsl.load_agent("library/agents/A2.agent")    # an agent graph; check_agent(agent)

Every name below is loaded on first use, so `import skilldsl` stays light: the front end
(skills, parameters, agents, interop, lint) never imports mujoco, cma or matplotlib; the
simulator, tasks and optimiser import theirs when first touched.
"""

from __future__ import annotations

import importlib

# name -> "module:attribute"; grouped as docs/api.md lists them
_EXPORTS = {
    # skills, parameters, diagnostics
    "load_file": "skilldsl.lang:load_file",
    "load_text": "skilldsl.lang:load_text",
    "Module": "skilldsl.lang:Module",
    "format_text": "skilldsl.lang.fmt:format_text",
    "read_params": "skilldsl.lang.paramfile:read_params",
    "write_params_toml": "skilldsl.lang.paramfile:write_params_toml",
    "write_params_ut": "skilldsl.lang.paramfile:write_params_ut",
    "SkillTemplate": "skilldsl.skill:SkillTemplate",
    "CompiledSkill": "skilldsl.skill:CompiledSkill",
    "ParamSpace": "skilldsl.params:ParamSpace",
    "Param": "skilldsl.params:Param",
    "Diagnostic": "skilldsl.diagnostics:Diagnostic",
    "render_all": "skilldsl.diagnostics:render_all",
    "lint_paths": "skilldsl.commands.lang:lint_paths",
    "load_robot": "skilldsl.robot:load_robot",
    # agents
    "load_agent": "skilldsl.graph:load_agent",
    "check_agent": "skilldsl.graph:check",
    "lint_agent": "skilldsl.graph:lint_agent",
    "find_route": "skilldsl.graph:find_route",
    "route": "skilldsl.graph:route",
    "render_agent": "skilldsl.graph.render:render",
    "decouple": "skilldsl.graph.decouple:decouple",
    # other codebases' files
    "load_skl": "skilldsl.interop.skl:load_skl",
    "skl_to_skill": "skilldsl.interop.skl:skl_to_skill",
    "export_skl": "skilldsl.interop.skl_writer:export_skl",
    "import_behaviors": "skilldsl.interop.fcp:import_behaviors",
    "export_fcp": "skilldsl.interop.fcp:export_fcp",
    # simulation (mujoco)
    "Simulator": "skilldsl.sim:Simulator",
    "skills_for_run": "skilldsl.sim.load:skills_for_run",
    "library_skills": "skilldsl.sim.load:library_skills",
    "run_plan": "skilldsl.runtime:run_plan",
    "run_many": "skilldsl.runtime:run_many",
    "RunResult": "skilldsl.runtime:RunResult",
    "contact_sheet": "skilldsl.sim.render:contact_sheet",
    "snapshot": "skilldsl.sim.render:snapshot",
    "render_video": "skilldsl.sim.render:video",
    "view": "skilldsl.sim.render:view",
    # tasks and optimisation
    "make_task": "skilldsl.tasks:make_task",
    "TASKS": "skilldsl.tasks:TASKS",
    "run_optimization": "skilldsl.optimize:optimize",   # (skilldsl.optimize is the package)
    "evaluate": "skilldsl.optimize:evaluate",
    "OptimizationResult": "skilldsl.optimize:OptimizationResult",
    "make_executor": "skilldsl.optimize:make_executor",
    "compare_algorithms": "skilldsl.optimize.compare:compare_algorithms",
    "run_seed_checks": "skilldsl.tasks.seeds:run_checks",
    # agents on the robot: the skill machine, the behaviour, time-to-score
    "SkillMachine": "skilldsl.runtime.machine:SkillMachine",
    "load_behaviour": "skilldsl.behaviours:load_behaviour",
    "Senses": "skilldsl.behaviours:Senses",
    "score_trial": "skilldsl.tasks.score:score_trial",
    "summarise_scores": "skilldsl.tasks.score:summarise",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    target = _EXPORTS.get(name)
    if target is None:
        raise AttributeError(f"module 'skilldsl' has no attribute '{name}'")
    module, _, attr = target.partition(":")
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value        # looked up once
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
