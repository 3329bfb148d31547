"""The agent language's syntax tree: plain dataclasses with source spans (built by parser.py)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from ..diagnostics import Diagnostic
from ..span import Span


@dataclass(frozen=True)
class Name:
    text: str
    span: Span

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class AgentDecl:
    name: Name
    span: Span


@dataclass(frozen=True)
class UseItem:
    kind: str          # "path": a file or glob, relative to the agent file | "name": a library skill
    value: str
    span: Span


@dataclass(frozen=True)
class Use:
    items: tuple[UseItem, ...]
    span: Span


@dataclass(frozen=True)
class Initial:
    name: Name
    span: Span


@dataclass(frozen=True)
class Alias:
    """`SKILL name = template WITH "params"`, or `SKILL name WITH "params"` for a loaded skill."""
    name: Name
    template: Name | None
    params: str | None
    params_span: Span | None
    span: Span


@dataclass(frozen=True)
class EdgeStmt:
    src: Name
    both: bool                 # "<->"
    targets: tuple[Name, ...]
    anytime: bool
    span: Span


@dataclass(frozen=True)
class Require:
    kind: str                  # "from" | "only_via"
    skill: Name
    allowed: tuple[Name, ...]
    span: Span


FALL_DIRECTIONS = ("front", "back", "left", "right", "any", "first")   # FIRST: not a direction, the skill every fall plays first


@dataclass(frozen=True)
class FallStmt:
    """`ON FALL FRONT -> GetUp_Front`: on a fall in that direction, from any skill, switch at once
    to the get-up."""
    direction: str             # one of FALL_DIRECTIONS
    direction_span: Span
    skill: Name
    span: Span


@dataclass(frozen=True)
class BehaviourStmt:
    """`BEHAVIOUR DriveBallToGoal WITH "../behaviours/drive_ball_to_goal.toml"`."""
    name: Name
    path: str | None           # as written, relative to the agent file
    path_span: Span | None
    span: Span


Statement = AgentDecl | Use | Initial | Alias | EdgeStmt | Require | FallStmt | BehaviourStmt


@dataclass
class AgentFile:
    path: str
    text: str
    statements: list = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @cached_property
    def lines(self) -> list[str]:
        return self.text.splitlines()      # once: a diagnostic per line must not split the text again

    def source_line(self, span: Span | None) -> str | None:
        if span is None:
            return None
        lines = self.lines
        return lines[span.line - 1] if 0 < span.line <= len(lines) else None
