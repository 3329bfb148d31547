"""What every command prints of its own (not diagnostics): a one-line failure on stderr, and
whether a stream takes colour."""

from __future__ import annotations

import sys


def fail(msg: str, code: int = 2) -> int:
    """Print "skilldsl: msg" on stderr; the exit code (2: usage or input error)."""
    print(f"skilldsl: {msg}", file=sys.stderr)
    return code


def use_color(stream=None) -> bool:
    """True where `stream` (stderr by default) is a terminal."""
    stream = sys.stderr if stream is None else stream
    return hasattr(stream, "isatty") and stream.isatty()
