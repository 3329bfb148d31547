"""Parameter files: TOML, and UT Austin Villa's tab-separated `name<TAB>value` form.

TOML: either top-level `name = value` pairs or a `[params]` table (what `skilldsl params
--write` and the optimiser write). UT form: one `name<TAB>value` per line (any run of spaces or
tabs separates), names without `$`, comments `#`, `//` and `/* ... */`. Later files override
earlier ones. Malformed lines give located errors; nothing is raised.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path

from ..diagnostics import Diagnostic, did_you_mean, error, warning
from ..files import atomic_write, read_source
from ..span import Span

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_NUMBER = re.compile(r"^[+-]?([0-9]+\.[0-9]*|\.[0-9]+|[0-9]+)([eE][+-]?[0-9]+)?$")


def _is_toml(path: Path, text: str) -> bool:
    if path.suffix.lower() == ".toml":
        return True
    if path.suffix.lower() in (".txt", ".params", ".param", ""):
        return False
    return "=" in text and "\t" not in text


def parse_ut(text: str, file: str = "<params>") -> tuple[dict[str, float], list[Diagnostic]]:
    values: dict[str, float] = {}
    first_line: dict[str, int] = {}
    diags: list[Diagnostic] = []
    lines = text.splitlines()
    in_block = False
    for n, raw in enumerate(lines, start=1):
        line = raw
        out = ""
        i = 0
        while i < len(line):   # strip /* */ (possibly spanning lines) and // and # comments
            if in_block:
                end = line.find("*/", i)
                if end < 0:
                    i = len(line)
                    break
                in_block, i = False, end + 2
                continue
            if line.startswith("/*", i):
                in_block, i = True, i + 2
                continue
            if line.startswith("//", i) or line[i] == "#":
                break
            out += line[i]
            i += 1
        fields = out.split()
        if not fields:
            continue
        col = len(raw) - len(raw.lstrip()) + 1
        if len(fields) != 2:
            diags.append(error("P001", f"expected 'name<TAB>value', found {len(fields)} field(s)",
                               Span(file, n, col), "one parameter per line: name, then its value", raw))
            continue
        name, value = fields
        if name.startswith("$"):
            name = name[1:]
        if not _NAME.match(name):
            diags.append(error("P002", f"'{fields[0]}' is not a parameter name", Span(file, n, col), None, raw))
            continue
        vcol = raw.find(value, col - 1 + len(fields[0])) + 1
        if not _NUMBER.match(value) or not math.isfinite(float(value)):
            diags.append(error("P003", f"the value of {name} is not a number: '{value}'",
                               Span(file, n, vcol, n, vcol + len(value)), None, raw))
            continue
        if name in first_line:
            diags.append(warning("P005", f"{name} is given twice (first on line {first_line[name]}): the last "
                                         "value counts", Span(file, n, col, n, col + len(fields[0])),
                                 "give each parameter once", raw))
        first_line.setdefault(name, n)
        values[name] = float(value)
    if in_block:
        diags.append(error("P004", "a /* comment is never closed", Span(file, len(lines), 1)))
    bad = [d for d in diags if d.code in ("P001", "P002", "P003")]
    if len(bad) > 3 and len(bad) > len(first_line):
        # mostly not name<TAB>value lines: not a parameter file, so none of its lines is echoed
        return {}, [error("P006", f"{file} is not a parameter file: {len(bad)} of its lines are not "
                                  "'name<TAB>value'", Span(file, bad[0].span.line, 1),
                          "a parameter file is TOML or one 'name<TAB>value' per line")]
    return values, diags


def parse_toml(text: str, file: str = "<params>") -> tuple[dict[str, float], list[Diagnostic]]:
    try:
        data = tomllib.loads(text)
    except RecursionError:
        return {}, [error("P010", "not valid TOML: nested too deeply", Span(file, 1, 1))]
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+), column (\d+)", str(exc))
        span = Span(file, int(m.group(1)), int(m.group(2))) if m else Span(file, 1, 1)
        lines = text.splitlines()
        src = lines[span.line - 1] if 0 < span.line <= len(lines) else None
        return {}, [error("P010", f"not valid TOML: {exc}", span, None, src)]
    table = data.get("params", data) if isinstance(data.get("params"), dict) else data
    values: dict[str, float] = {}
    diags: list[Diagnostic] = []
    for k, v in table.items():
        if isinstance(v, dict) and "value" in v:
            v = v["value"]
        if isinstance(v, dict) and "default" in v:
            v = v["default"]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
            if k in ("meta", "skill", "task") and isinstance(v, (dict, str)):
                continue
            line = next((i for i, ln in enumerate(text.splitlines(), 1) if ln.strip().startswith(k)), 1)
            diags.append(error("P011", f"the value of {k} is not a number: {v!r}", Span(file, line, 1)))
            continue
        values[k.lstrip("$")] = float(v)
    return values, diags


def read_params(path: str | Path) -> tuple[dict[str, float], list[Diagnostic]]:
    """Values from one parameter file (TOML or UT tab form), and what was wrong with it."""
    p = Path(path)
    try:
        text = read_source(p)
    except (OSError, UnicodeDecodeError) as exc:
        return {}, [error("P000", f"cannot read parameter file {p}: {exc.strerror if isinstance(exc, OSError) else exc}",
                          Span(str(p), 1, 1))]
    return parse_toml(text, str(p)) if _is_toml(p, text) else parse_ut(text, str(p))


def read_many(paths: Iterable[str | Path]) -> tuple[dict[str, float], list[Diagnostic]]:
    """Later files override earlier ones."""
    values: dict[str, float] = {}
    diags: list[Diagnostic] = []
    for p in paths:
        v, d = read_params(p)
        values.update(v)
        diags.extend(d)
    return values, diags


def unknown_names(values: Mapping[str, float], known: Iterable[str], file: str = "") -> list[Diagnostic]:
    known = list(known)
    return [warning("P020", f"parameter {k} from the parameter file is not used by these skills",
                    Span(file, 1, 1) if file else None, did_you_mean(k, known)) for k in values if k not in known]


def format_toml(values: Mapping[str, float], header: str = "") -> str:
    from ..expr import fmt_number
    lines = [f"# {ln}" for ln in header.splitlines()] if header else []
    lines.append("[params]")
    lines += [f"{k} = {fmt_number(float(v)) if float(v) != int(float(v)) else repr(float(v))}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


def format_ut(values: Mapping[str, float], header: str = "") -> str:
    from ..expr import fmt_number
    lines = [f"# {ln}" for ln in header.splitlines()] if header else []
    lines += [f"{k}\t{fmt_number(float(v))}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


def write_params_toml(path: str | Path, values: Mapping[str, float], header: str = "", inputs=()) -> None:
    """Atomic; refuses (OutputRefused) a path that is one of `inputs`."""
    atomic_write(path, format_toml(values, header), inputs)


def write_params_ut(path: str | Path, values: Mapping[str, float], header: str = "", inputs=()) -> None:
    atomic_write(path, format_ut(values, header), inputs)
