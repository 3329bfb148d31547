"""Skills for a simulated run: a skill file's skills compiled for one robot type, completed with
the standard library's Stand and get-ups (which a run uses as lead-in and for recovery)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from ..diagnostics import Diagnostic, has_errors
from ..resources import library_path

from ..runtime.episode import SUPPORT_SKILLS as SUPPORT


def compile_file(path: str | Path, params: Iterable[str | Path] = (), robot_type: int = 0):
    """(dict name -> CompiledSkill, diagnostics) of one .skill file; no skills when it has errors."""
    from ..lang import load_file
    from ..robot import load_robot
    mod = load_file(path, list(params), robot=load_robot("nao", robot_type))
    if has_errors(mod.diagnostics):
        return {}, mod.diagnostics
    return {n: t.compile() for n, t in mod.skills.items()}, mod.diagnostics


def library_skills(robot_type: int = 0, names: Iterable[str] | None = None) -> dict:
    """The standard library's seed skills (library/skills/*.skill), compiled for a robot type."""
    out = {}
    for f in sorted(library_path("skills").glob("*.skill")):
        skills, diags = compile_file(f, (), robot_type)
        out.update(skills)
    if names is not None:
        out = {n: s for n, s in out.items() if n in set(names)}
    return out


def skills_for_run(path: str | Path, params: Iterable[str | Path] = (), robot_type: int = 0
                   ) -> tuple[dict, list[Diagnostic]]:
    """The file's skills plus the library's Stand / GetUp_* where the file has none of its own."""
    skills, diags = compile_file(path, params, robot_type)
    if not skills:
        return skills, diags
    lib = library_skills(robot_type, SUPPORT)
    for n, s in lib.items():
        skills.setdefault(n, s)
    return skills, diags
