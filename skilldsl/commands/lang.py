"""lint, params, compile, fmt: the skill language on the command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..diagnostics import Diagnostic, Severity, render_all
from ..lang import Module, expand, load_file
from ..lang.fmt import format_text
from ..lang.paramfile import write_params_toml, write_params_ut

# Linters for other file kinds, by suffix: "module:function" taking a path, returning diagnostics.
# Other parts of the toolkit add theirs here (agent graphs, UT Austin Villa .skl files).
LINTERS = {
    ".skill": "skilldsl.commands.lang:lint_skill_file",
    ".agent": "skilldsl.graph:lint_agent",
    ".skl": "skilldsl.interop.skl:lint_skl",
}


def _color(stream) -> bool:
    return hasattr(stream, "isatty") and stream.isatty()


def _fail_io(msg: str) -> int:
    print(f"skilldsl: {msg}", file=sys.stderr)
    return 2


def lint_skill_file(path: str, params=()) -> list[Diagnostic]:
    return load_file(path, params).diagnostics


def _linter(suffix: str):
    import importlib
    spec = LINTERS.get(suffix)
    if spec is None:
        return None
    mod, fn = spec.split(":")
    try:
        return getattr(importlib.import_module(mod), fn)
    except (ImportError, AttributeError):
        return None


def lint_paths(paths, params=()) -> tuple[list[Diagnostic], int, list[str]]:
    """All diagnostics for files and folders; returns (diagnostics, files checked, problems)."""
    diags: list[Diagnostic] = []
    problems: list[str] = []
    files = expand(paths, tuple(LINTERS))
    checked = 0
    for f in files:
        if not f.exists():
            problems.append(f"{f}: no such file or folder")
            continue
        fn = _linter(f.suffix)
        if fn is None:
            problems.append(f"{f}: not a file skilldsl can lint (suffixes: {', '.join(LINTERS)})")
            continue
        diags.extend(fn(str(f), params) if f.suffix in (".skill", ".skl") else fn(str(f)))
        checked += 1
    return diags, checked, problems


def cmd_lint(args) -> int:
    diags, checked, problems = lint_paths(args.paths, args.params or ())
    for p in problems:
        print(f"skilldsl: {p}", file=sys.stderr)
    errors = sum(d.severity is Severity.ERROR for d in diags)
    warnings = sum(d.severity is Severity.WARNING for d in diags)
    if args.format == "json":
        print(render_all(diags, "json"))
    else:
        if diags:
            print(render_all(diags, color=_color(sys.stdout)))
            print()
        print(f"{checked} file(s) checked: {errors} error(s), {warnings} warning(s)")
    if problems and not checked:
        return 2
    if errors or (args.werror and warnings):
        return 1
    return 2 if problems else 0


def _load_one(args) -> tuple[Module | None, int]:
    p = Path(args.file)
    if not p.exists():
        return None, _fail_io(f"{p}: no such file")
    mod = load_file(p, args.params or ())
    if not mod.ok:
        print(render_all(mod.diagnostics, color=_color(sys.stderr)), file=sys.stderr)
        print(f"{p}: {len(mod.errors)} error(s); nothing compiled", file=sys.stderr)
        return None, 1
    return mod, 0


def _skills(mod: Module, name: str | None):
    if name is None:
        return list(mod.skills.values()), 0
    if name not in mod.skills:
        from ..diagnostics import did_you_mean
        hint = did_you_mean(name, mod.skills) or f"skills in the file: {', '.join(mod.skills)}"
        print(f"skilldsl: no skill {name} in {mod.path} ({hint})", file=sys.stderr)
        return None, 2
    return [mod.skills[name]], 0


def _load_skills(args):
    """The file of `args.file` and its skills (all, or `args.skill`), or an exit code."""
    mod, rc = _load_one(args)
    if mod is None:
        return None, None, rc
    skills, rc = _skills(mod, args.skill)
    return mod, skills, rc


def cmd_params(args) -> int:
    mod, skills, rc = _load_skills(args)
    if skills is None:
        return rc
    space = skills[0].params.merge(*(s.params for s in skills[1:])) if skills else mod.params
    if args.write:
        values = dict(zip(space.names, space.defaults))
        header = f"parameters of {', '.join(s.name for s in skills)} from {mod.path}"
        try:
            if args.write.endswith(".toml"):
                write_params_toml(args.write, values, header)
            else:
                write_params_ut(args.write, values, header)
        except OSError as exc:
            return _fail_io(f"cannot write {args.write}: {exc.strerror}")
        print(f"wrote {len(space)} parameter(s) to {args.write}", file=sys.stderr)
    if args.format == "json":
        print(json.dumps({"params": space.to_list()}, indent=2))
    else:
        rows = [("name", "default", "lo", "hi", "sigma", "unit")]
        rows += [(f"${p.name}", f"{p.default:g}", f"{p.lo:g}", f"{p.hi:g}", f"{p.sigma:.3g}", p.unit or "-")
                 for p in space]
        widths = [max(len(r[i]) for r in rows) for i in range(6)]
        for r in rows:
            print("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
        print(f"{len(space)} parameter(s)")
    return 0


def cmd_compile(args) -> int:
    mod, skills, rc = _load_skills(args)
    if skills is None:
        return rc
    compiled = [s.compile() for s in skills]
    if args.format == "json":
        print(json.dumps({"skills": [c.to_json() for c in compiled]}, indent=2))
        return 0
    for c in compiled:
        print(f"SKILL {c.name}  ({'LOOP' if c.loop else 'one-shot'}, {len(c.keyframes)} keyframes, "
              f"{c.duration:g} s per pass)")
        for k in c.keyframes:
            moved = ", ".join(f"{j} {v:g}" for j, v in k.targets.items())
            print(f"  KEYFRAME {k.index}  wait {k.wait:g} s  {k.interp}")
            print(f"    {moved}")
            if k.scales:
                print("    scales: " + ", ".join(f"{j} x{v:g}" for j, v in k.scales.items()))
    return 0


def cmd_fmt(args) -> int:
    changed = 0
    rc = 0
    for f in expand(args.files, (".skill",)):
        try:
            text = f.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            print(f"skilldsl: cannot read {f}: {getattr(exc, 'strerror', exc)}", file=sys.stderr)
            rc = 2
            continue
        out = format_text(text, str(f))
        if out == text:
            continue
        changed += 1
        if args.check:
            print(f"would reformat {f}")
        else:
            f.write_text(out, encoding="utf-8")
            print(f"reformatted {f}")
    if rc:
        return rc
    return 1 if (args.check and changed) else 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("lint", help="check skill (and agent, .skl) files and folders")
    p.add_argument("paths", nargs="+", metavar="PATH")
    p.add_argument("--params", action="append", metavar="P", help="parameter file (TOML or UT tab form); repeatable")
    p.add_argument("--werror", action="store_true", help="treat warnings as errors")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=cmd_lint)

    p = sub.add_parser("params", help="the parameter table of a skill file")
    p.add_argument("file")
    p.add_argument("--skill", metavar="NAME")
    p.add_argument("--params", action="append", metavar="P")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--write", metavar="OUT", help="write the defaults to OUT (.toml, else UT tab form)")
    p.set_defaults(func=cmd_params)

    p = sub.add_parser("compile", help="compile skills to the IR (keyframes as numbers)")
    p.add_argument("file")
    p.add_argument("--skill", metavar="NAME")
    p.add_argument("--params", action="append", metavar="P", help="parameter file; repeatable, later override earlier")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=cmd_compile)

    p = sub.add_parser("fmt", help="format skill files canonically")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--check", action="store_true", help="report files that would change; change nothing")
    p.set_defaults(func=cmd_fmt)
