"""Reading sources and writing outputs safely: the one place every command goes through.

- `read_source(path)`: a skilldsl source as text (UTF-8; a leading byte-order mark is dropped).
- `output_conflict(output, inputs)`: why `output` must not be written (it is one of the inputs,
  the same file after resolving links; or it is a folder), or None.
- `atomic_write(path, text, inputs=())` / `write_all([(path, text), ...], inputs=())`: a reader
  (or a Ctrl-C) never sees half a file; a new file gets the user's umask (an existing one keeps
  its mode); a link is written through to its target; `write_all` writes every file or none.

Commands catch `OutputRefused` (exit 2, nothing written) and `OSError` (exit 2).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

BOM = "\ufeff"


class OutputRefused(Exception):
    """An output that would destroy an input (or is a folder): nothing was written."""


def read_source(path: str | Path) -> str:
    """The text of a source file; raises OSError or UnicodeDecodeError."""
    text = Path(path).read_text(encoding="utf-8")
    return text[1:] if text.startswith(BOM) else text


def _real(p: str | Path) -> str:
    return os.path.realpath(os.fspath(p))


def same_file(a: str | Path, b: str | Path) -> bool:
    """True where a and b name the same file (after links; hard links too)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return _real(a) == _real(b)


def output_conflict(output: str | Path, inputs: Iterable[str | Path] = ()) -> str | None:
    """Why `output` may not be written, or None."""
    out = Path(output)
    for i in inputs:
        if i is None:
            continue
        if same_file(out, i):
            same = "" if os.fspath(out) == os.fspath(i) else f" (the same file as {i})"
            return f"{out} is one of the inputs{same}: refusing to overwrite it; choose another output"
    if out.is_dir():
        return f"{out} is a folder; give a file name"
    return None


def check_outputs(outputs: Iterable[str | Path], inputs: Iterable[str | Path] = ()) -> None:
    """Raise OutputRefused for the first output that may not be written (or two equal outputs)."""
    inputs = [i for i in inputs if i is not None]
    seen: list[str | Path] = []
    for o in outputs:
        why = output_conflict(o, inputs)
        if why is None and any(same_file(o, s) for s in seen):
            why = f"{o} is given as two outputs"
        if why:
            raise OutputRefused(why)
        seen.append(o)


def _mode_for(target: str) -> int:
    try:
        return os.stat(target).st_mode & 0o7777
    except OSError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask


def _stage(path: str | Path, text: str, newline: str | None = None) -> tuple[str, str]:
    """Write `text` to a temporary file next to `path`'s target: (temporary, target)."""
    target = _real(path)
    parent = os.path.dirname(target) or "."
    os.makedirs(parent, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=parent, prefix=f".{os.path.basename(target)}.", suffix=".tmp")
    try:
        os.fchmod(fd, _mode_for(target))
        with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as fh:
            fh.write(text)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return tmp, target


def write_all(files: Iterable[tuple[str | Path, str]], inputs: Iterable[str | Path] = (),
              newline: str | None = None) -> None:
    """Write every (path, text) atomically, or none of them (OutputRefused, OSError)."""
    files = list(files)
    check_outputs([p for p, _ in files], inputs)
    staged: list[tuple[str, str]] = []
    try:
        for p, text in files:
            staged.append(_stage(p, text, newline))
        for tmp, target in staged:
            os.replace(tmp, target)
    except BaseException:
        for tmp, _ in staged:
            Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write(path: str | Path, text: str, inputs: Iterable[str | Path] = (),
                 newline: str | None = None) -> None:
    write_all([(path, text)], inputs, newline)


__all__ = ["BOM", "OutputRefused", "read_source", "same_file", "output_conflict", "check_outputs",
           "atomic_write", "write_all"]
