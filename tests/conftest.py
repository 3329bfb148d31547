"""Shared checks: what a well-formed diagnostic is (the fuzz tests assert it of every one)."""

import re
from pathlib import Path

import pytest

from skilldsl.diagnostics import Diagnostic, Severity

_SRC = Path(__file__).resolve().parents[1] / "skilldsl"
# every code the tool can emit is written as a string literal somewhere in skilldsl/
KNOWN_CODES = frozenset(m for f in _SRC.rglob("*.py") for m in re.findall(r'"([A-Z]\d{3})"', f.read_text()))


def check_diagnostics(diags, text: str, path: str, families: str) -> None:
    """Each diagnostic: a known code of one of `families` (letters), a severity, a message; a span
    in `path` lies inside `text`, its source line is that line of `text`; and it renders."""
    lines = text.splitlines()            # the front ends' own notion of a line (\v, \f... break one too)
    for d in diags:
        assert isinstance(d, Diagnostic) and isinstance(d.severity, Severity), d
        assert d.code in KNOWN_CODES and d.code[0] in families, d
        assert d.message.strip(), d
        if d.span is not None and d.span.file == path:
            assert 1 <= d.span.line <= len(lines) + 1 and d.span.column >= 1, (d, len(lines))   # +1: at the end
            if d.source_line is not None and d.span.line <= len(lines):
                assert d.source_line.rstrip("\r\n") == lines[d.span.line - 1], d
        head = d.render().split("\n")[0]
        assert head.endswith(f"{d.severity.value}[{d.code}]: {d.message.splitlines()[0]}"), head


@pytest.fixture(scope="session")
def well_formed():
    return check_diagnostics


@pytest.fixture(scope="module")
def world():
    """The simulated world (robot type 0, noise on), one per test module."""
    from skilldsl.sim import Simulator
    return Simulator(robot_type=0, noise=True)


@pytest.fixture(scope="module")
def skills():
    """The library's skills, compiled for robot type 0."""
    from skilldsl.sim.load import library_skills
    return library_skills(0)
