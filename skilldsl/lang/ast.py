"""The syntax tree of a skill file: plain dataclasses with source spans."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from ..expr import Expr
from ..span import Span


@dataclass
class Name:
    text: str
    span: Span


@dataclass
class ParamDecl:
    name: Name                     # without "$"
    default: Expr
    range: tuple[Expr, Expr] | None = None
    sigma: Expr | None = None
    unit: Name | None = None
    span: Span | None = None


@dataclass
class Statement:
    kind: str                      # "reset" | "setTarget" | "increaseTarget" | "setScale" | "wait"
    span: Span
    pairs: list[tuple[Name, Expr]] = field(default_factory=list)   # joint, value
    groups: list[Name] = field(default_factory=list)               # reset
    value: Expr | None = None                                      # wait


@dataclass
class KeyframeDecl:
    number: int
    span: Span
    mirror: tuple[int, Span] | None = None
    interp: str = "step"
    statements: list[Statement] = field(default_factory=list)


@dataclass
class SkillDecl:
    name: Name
    span: Span
    mirror: Name | None = None
    convention: Name | None = None     # MIRROR ... CONVENTION ut|standard
    loop: Span | None = None
    params: list[ParamDecl] = field(default_factory=list)
    keyframes: list[KeyframeDecl] = field(default_factory=list)


@dataclass
class RobotDecl:
    name: Name
    type: int
    span: Span


@dataclass
class Line:
    """One source line as the formatter sees it: the item on it (if any) and its comment."""
    number: int
    item: object | None
    comment: str | None


@dataclass
class SkillFile:
    path: str
    text: str
    robot: RobotDecl | None = None
    params: list[ParamDecl] = field(default_factory=list)
    skills: list[SkillDecl] = field(default_factory=list)
    lines: list[Line] = field(default_factory=list)

    @cached_property
    def _lines(self) -> list[str]:
        return self.text.splitlines()      # once: a diagnostic per line must not split the text again

    def source_line(self, n: int) -> str:
        lines = self._lines
        return lines[n - 1] if 0 < n <= len(lines) else ""
