"""Diagnostics are values: severity, a stable code, a source span, a message and a hint.

Every stage returns what it found as a list of `Diagnostic`; only the command line decides how
to print them (rustc/Elm style: file:line:col, the source line, a caret) and which exit code
follows. Nothing is raised at a user for a mistake in their files.
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

from .span import Span


class Severity(str, Enum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


@dataclass(frozen=True)
class Diagnostic:
    severity: Severity
    code: str              # stable, e.g. "E102"; documented in docs/diagnostics.md
    message: str
    span: Span | None = None
    hint: str | None = None
    source_line: str | None = None   # the text of span.line, for the caret display

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def to_json(self) -> dict:
        d = {"severity": self.severity.value, "code": self.code, "message": self.message}
        if self.span:
            d.update(file=self.span.file, line=self.span.line, column=self.span.column,
                     end_line=self.span.end_line or self.span.line,
                     end_column=self.span.end_column or self.span.column)
        if self.hint:
            d["hint"] = self.hint
        return d

    def render(self, color: bool = False) -> str:
        sev = self.severity.value
        if color:
            c = {"error": "\033[1;31m", "warning": "\033[1;33m", "note": "\033[1;36m"}[sev]
            sev = f"{c}{sev}\033[0m"
        where = f"{self.span}: " if self.span else ""
        out = [f"{where}{sev}[{self.code}]: {self.message}"]
        if self.span and self.source_line is not None:
            line = self.source_line.rstrip("\n").expandtabs(1)
            num = str(self.span.line)
            pad = " " * len(num)
            col = max(self.span.column, 1)
            width = 1
            if self.span.end_line in (0, self.span.line) and self.span.end_column > col:
                width = self.span.end_column - col
            out.append(f" {pad} |")
            out.append(f" {num} | {line}")
            out.append(f" {pad} | {' ' * (col - 1)}{'^' * width}")
        if self.hint:
            out.append(f"  = hint: {self.hint}")
        return "\n".join(out)


def error(code: str, message: str, span: Span | None = None, hint: str | None = None, source_line=None) -> Diagnostic:
    return Diagnostic(Severity.ERROR, code, message, span, hint, source_line)


def warning(code: str, message: str, span: Span | None = None, hint: str | None = None, source_line=None) -> Diagnostic:
    return Diagnostic(Severity.WARNING, code, message, span, hint, source_line)


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """A "did you mean ...?" hint for a name close to a known one (case-insensitive)."""
    cands = list(dict.fromkeys(candidates))
    lower = {c.lower(): c for c in cands}
    hits = difflib.get_close_matches(name.lower(), list(lower), n=3, cutoff=0.6)
    if not hits:
        return None
    names = [lower[h] for h in hits]
    return "did you mean " + " or ".join(f"'{n}'" for n in names) + "?"


def has_errors(diags: Iterable[Diagnostic]) -> bool:
    return any(d.is_error for d in diags)


def sort_key(d: Diagnostic):
    s = d.span
    return (s.file if s else "", s.line if s else 0, s.column if s else 0, d.code)


def render_all(diags: Iterable[Diagnostic], fmt: str = "text", color: bool = False) -> str:
    diags = sorted(diags, key=sort_key)
    if fmt == "json":
        return json.dumps({"diagnostics": [d.to_json() for d in diags],
                           "errors": sum(d.is_error for d in diags),
                           "warnings": sum(d.severity is Severity.WARNING for d in diags)}, indent=2)
    return "\n\n".join(d.render(color) for d in diags)
