"""Loading skill files: parse, check, and build skill templates (`skilldsl.lang`'s functions).

    from skilldsl.lang import load_file
    mod = load_file("walk.skill", params=["walk.toml"])
    mod.diagnostics          # list of Diagnostic (nothing is raised for mistakes in the text)
    mod.skills["WalkFront_S"].compile()      # CompiledSkill at the defaults (or parameter files)
    mod.params               # ParamSpace of all the file's skills
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ..diagnostics import Diagnostic, Severity, error, has_errors
from ..files import read_source
from ..params import ParamSpace
from ..robot import RobotProfile
from ..skill import SkillTemplate
from ..span import Span
from . import ast
from .checker import check_tree
from .paramfile import read_many, unknown_names
from .parser import parse_text


@dataclass
class Module:
    path: str
    tree: ast.SkillFile | None
    skills: dict[str, SkillTemplate] = field(default_factory=dict)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    params: ParamSpace = field(default_factory=ParamSpace)
    robot: RobotProfile | None = None

    @property
    def ok(self) -> bool:
        return not has_errors(self.diagnostics)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity is Severity.ERROR]

    def skill(self, name: str | None = None) -> SkillTemplate:
        """The named skill, or the only one; KeyError with the choices otherwise."""
        if name is None:
            if len(self.skills) == 1:
                return next(iter(self.skills.values()))
            raise KeyError(f"{self.path} holds {len(self.skills)} skills; name one of: {', '.join(self.skills)}")
        if name not in self.skills:
            raise KeyError(f"no skill {name} in {self.path} (skills: {', '.join(self.skills) or 'none'})")
        return self.skills[name]


def load_text(text: str, file: str = "<text>", values: Mapping[str, float] | None = None,
              robot: RobotProfile | None = None) -> Module:
    tree, diags = parse_text(text, file)
    res = check_tree(tree, values, robot)
    return Module(file, tree, res.skills, diags + res.diagnostics, res.params, res.robot)


def load_file(path: str | Path, params: Iterable[str | Path] = (), robot: RobotProfile | None = None) -> Module:
    """Parse and check one skill file (`.skill`); `params` are parameter files applied in order."""
    p = Path(path)
    try:
        text = read_source(p)
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
        return Module(str(p), None, diagnostics=[error("E000", f"cannot read {p}: {why}", Span(str(p), 1, 1))])
    params = list(params)
    values, pdiags = read_many(params)
    mod = load_text(text, str(p), values, robot)
    mod.diagnostics = pdiags + mod.diagnostics
    if params and values:
        mod.diagnostics += unknown_names(values, mod.params.names, str(params[-1]))
    return mod


def load_paths(paths: Iterable[str | Path], params: Iterable[str | Path] = ()) -> list[Module]:
    """Every .skill file under the given files and folders."""
    out = []
    for p in expand(paths, (".skill",)):
        out.append(load_file(p, params))
    return out


def expand(paths: Iterable[str | Path], suffixes: tuple[str, ...]) -> list[Path]:
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out.extend(sorted(q for q in p.rglob("*") if q.suffix in suffixes and q.is_file()))
        else:
            out.append(p)
    return out


__all__ = ["Module", "load_text", "load_file", "load_paths", "expand", "parse_text", "check_tree"]
