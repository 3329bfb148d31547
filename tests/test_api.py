"""The public API (skilldsl/__init__.py, docs/api.md): every name resolves, the front end stays
light, and everything the command line does is reachable from it."""

import argparse
import subprocess
import sys

import skilldsl
from skilldsl.cli import build_parser

# each command (and graph's subcommands) -> the API names that do its work
CLI_TO_API = {
    "lint": ["lint_paths", "load_file", "lint_agent", "load_skl"],
    "params": ["load_file", "ParamSpace", "write_params_toml", "write_params_ut"],
    "compile": ["load_file", "SkillTemplate", "CompiledSkill"],
    "fmt": ["format_text"],
    "sim": ["skills_for_run", "Simulator", "run_plan", "RunResult"],
    "render": ["contact_sheet", "snapshot", "render_video"],
    "view": ["view"],
    "graph check": ["load_agent", "check_agent"],
    "graph render": ["load_agent", "render_agent"],
    "graph route": ["load_agent", "find_route", "route"],
    "decouple": ["decouple"],
    "optimize": ["make_task", "run_optimization", "make_executor", "OptimizationResult"],
    "evaluate": ["make_task", "evaluate"],
    "compare-algorithms": ["make_task", "compare_algorithms"],
    "import": ["skl_to_skill", "import_behaviors"],
    "export": ["load_file", "export_skl", "export_fcp"],
    "seedcheck": ["run_seed_checks"],
    "score": ["score_trial", "summarise_scores", "SkillMachine", "load_behaviour", "make_executor"],
    "progression": ["load_agent", "decouple", "run_optimization", "make_executor", "load_behaviour"],
}


def _commands(parser, prefix=""):
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sub in a.choices.items():
                inner = list(_commands(sub, f"{prefix}{name} "))
                yield from inner or [f"{prefix}{name}"]


def test_every_command_is_reachable_from_the_api():
    assert set(_commands(build_parser())) == set(CLI_TO_API)     # a new command needs its API names here
    for names in CLI_TO_API.values():
        for n in names:
            assert n in skilldsl.__all__ and callable(getattr(skilldsl, n)), n


def test_no_name_is_shadowed_by_a_subpackage():
    import pkgutil
    subs = {m.name for m in pkgutil.iter_modules(skilldsl.__path__)}
    assert not subs & set(skilldsl.__all__), subs & set(skilldsl.__all__)   # `import skilldsl.x` would replace it


def test_every_name_resolves_and_is_the_real_one():
    from skilldsl.graph import check
    from skilldsl.lang import load_file
    assert all(getattr(skilldsl, n) is not None for n in skilldsl.__all__)
    assert skilldsl.load_file is load_file and skilldsl.check_agent is check
    assert set(skilldsl.__all__) <= set(dir(skilldsl))
    try:
        skilldsl.no_such_name
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("an unknown name resolved")


def test_the_front_end_never_imports_the_simulator_or_optimiser():
    code = ("import sys, skilldsl\n"
            "m = skilldsl.load_file('library/skills/walk.skill'); m.skills['WalkFront_S'].compile()\n"
            "skilldsl.check_agent(skilldsl.load_agent('library/agents/A2.agent'))\n"
            "skilldsl.lint_paths(['library']); skilldsl.format_text('SKILL A\\n'); skilldsl.ParamSpace()\n"
            "skilldsl.load_skl('tests/interop/fixtures/kick_ut.skl')\n"
            "bad = [m for m in ('mujoco', 'cma', 'matplotlib') if m in sys.modules]\n"
            "print(bad); sys.exit(bool(bad))\n")
    from pathlib import Path
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=Path(__file__).resolve().parents[1])
    assert p.returncode == 0, p.stdout + p.stderr
    p = subprocess.run([sys.executable, "-c", "import sys, skilldsl; print(sorted(m for m in sys.modules "
                        "if m.startswith('skilldsl')))"], capture_output=True, text=True)
    assert p.stdout.strip() == "['skilldsl']"            # `import skilldsl` loads nothing else
