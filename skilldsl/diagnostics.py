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
            col = max(self.span.column, 1)
            width = 1
            if self.span.end_line in (0, self.span.line) and self.span.end_column > col:
                width = self.span.end_column - col
            line, col, width = source_window(self.source_line, col, width)
            num = str(self.span.line)
            pad = " " * len(num)
            out.append(f" {pad} |")
            out.append(f" {num} | {line}")
            out.append(f" {pad} | {' ' * (col - 1)}{'^' * width}")
        if self.hint:
            out.append(f"  = hint: {self.hint}")
        return "\n".join(out)


WINDOW = 100            # columns of a source line shown around the caret
MAX_PER_FILE = 50       # diagnostics shown per file; the rest are counted


def source_window(line: str, col: int, width: int = 1, size: int = WINDOW) -> tuple[str, int, int]:
    """At most `size` columns of `line` around columns col..col+width: (text, col, width) with
    "..." where the line was cut; the caret's column and width in that text."""
    line = line.rstrip("\n")
    if len(line) > 4 * size:          # expandtabs on a window only: linear in the line
        lo = max(0, col - 1 - 2 * size)
        line, col = line[lo:lo + 4 * size], col - lo
        if lo:
            line, col = "..." + line[3:], col
    line = line.expandtabs(1)
    if len(line) <= size:
        return line, col, max(1, min(width, len(line) - col + 2))
    width = max(1, min(width, size // 2))
    start = max(0, min(col - 1 - size // 3, len(line) - size))
    text = line[start:start + size]
    if start > 0:
        text = "..." + text[3:]
    if start + size < len(line):
        text = text[:-3] + "..."
    return text, col - start, width


def cap_per_file(diags: Iterable[Diagnostic], limit: int | None = MAX_PER_FILE
                 ) -> tuple[list[Diagnostic], dict[str, int]]:
    """The first `limit` diagnostics of each file (sorted), and how many were left out per file."""
    kept: list[Diagnostic] = []
    seen: dict[str, int] = {}
    left: dict[str, int] = {}
    for d in sorted(diags, key=sort_key):
        f = str(d.span.file) if d.span else ""
        seen[f] = seen.get(f, 0) + 1
        if limit is not None and seen[f] > limit:
            left[f] = left.get(f, 0) + 1
        else:
            kept.append(d)
    return kept, left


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
    return (str(s.file) if s else "", s.line if s else 0, s.column if s else 0, d.code)


def render_all(diags: Iterable[Diagnostic], fmt: str = "text", color: bool = False,
               limit: int | None = MAX_PER_FILE) -> str:
    """Diagnostics as text (or JSON), sorted; at most `limit` per file, the rest counted."""
    diags = list(diags)
    shown, left = cap_per_file(diags, limit)
    if fmt == "json":
        out = {"diagnostics": [d.to_json() for d in shown],
               "errors": sum(d.is_error for d in diags),
               "warnings": sum(d.severity is Severity.WARNING for d in diags)}
        if left:
            out["omitted"] = sum(left.values())
        return json.dumps(out, indent=2)
    parts = [d.render(color) for d in shown]
    for f, n in left.items():
        parts.append(f"{f or 'skilldsl'}: note: {n} more diagnostic(s) not shown (the first {limit} are)")
    return "\n\n".join(parts)
