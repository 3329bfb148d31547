"""lint, params, compile, fmt: the skill language on the command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..diagnostics import Diagnostic, Severity, render_all
from ..files import BOM, OutputRefused, atomic_write
from ..lang import Module, expand, load_file, load_text
from ..lang.fmt import format_text
from ..lang.paramfile import write_params_toml, write_params_ut
from .report import fail, use_color


# Linters for other file kinds, by suffix: "module:function" taking a path, returning diagnostics.
# Other parts of the toolkit add theirs here (agent graphs, UT Austin Villa .skl files).
LINTERS = {
    ".skill": "skilldsl.commands.lang:lint_skill_file",
    ".agent": "skilldsl.graph:lint_agent",
    ".skl": "skilldsl.interop.skl:lint_skl",
}


# "cannot read" diagnostics of the readers: the file is missing, unreadable or not UTF-8 (exit 2)
UNREADABLE = frozenset({"E000", "P000", "X000", "X200", "G002"})


def unreadable(diags) -> bool:
    return any(d.code in UNREADABLE for d in diags)


def lint_skill_file(path: str, params=()) -> list[Diagnostic]:
    return load_file(path, params).diagnostics


def _linter(suffix: str):
    import importlib
    spec = LINTERS.get(suffix)
    if spec is None:
        return None
    mod, fn = spec.split(":")
    return getattr(importlib.import_module(mod), fn)    # a module that fails to import is a bug: it says so


def lint_paths(paths, params=(), allow=()) -> tuple[list[Diagnostic], int, list[str]]:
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
        if f.suffix in (".skill", ".skl"):
            diags.extend(fn(str(f), params))
        elif f.suffix == ".agent" and allow:
            diags.extend(fn(str(f), allow=allow))
        else:
            diags.extend(fn(str(f)))
        checked += 1
    return diags, checked, problems


def cmd_lint(args) -> int:
    diags, checked, problems = lint_paths(args.paths, args.params or (), args.allow_path or ())
    for p in problems:
        print(f"skilldsl: {p}", file=sys.stderr)
    errors = sum(d.severity is Severity.ERROR for d in diags)
    warnings = sum(d.severity is Severity.WARNING for d in diags)
    if args.format == "json":
        print(render_all(diags, "json"))
    else:
        if diags:
            print(render_all(diags, color=use_color(sys.stdout)))
            print()
        print(f"{checked} file(s) checked: {errors} error(s), {warnings} warning(s)")
    if (problems and not checked) or unreadable(diags):
        return 2
    if errors or (args.werror and warnings):
        return 1
    return 2 if problems else 0


def _load_one(args) -> tuple[Module | None, int]:
    p = Path(args.file)
    if not p.exists():
        return None, fail(f"{p}: no such file")
    mod = load_file(p, args.params or ())
    if not mod.ok:
        print(render_all(mod.diagnostics, color=use_color(sys.stderr)), file=sys.stderr)
        print(f"{p}: {len(mod.errors)} error(s); nothing compiled", file=sys.stderr)
        return None, 2 if unreadable(mod.diagnostics) else 1
    return mod, 0


def report_warnings(diags) -> None:
    """Warnings of a file that loaded (a parameter file for other skills, say): said, not fatal."""
    warns = [d for d in diags if d.severity is Severity.WARNING]
    if warns:
        print(render_all(warns, color=use_color(sys.stderr)), file=sys.stderr)
        print(file=sys.stderr)


def unused_param_warnings(mod: Module, skills, params) -> list[Diagnostic]:
    """P020 for parameter-file names that the chosen skills do not use (but other skills of the
    file do: load_file has warned of the names no skill uses)."""
    from ..lang.paramfile import read_many, unknown_names
    if not params:
        return []
    values, _ = read_many(params)
    used = {n for s in skills for n in s.params.names}
    values = {k: v for k, v in values.items() if k in mod.params and k not in used}
    return unknown_names(values, used, str(params[-1])) if values else []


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
    if skills is not None:
        report_warnings(mod.diagnostics + unused_param_warnings(mod, skills, args.params or ()))
    return mod, skills, rc


def cmd_params(args) -> int:
    mod, skills, rc = _load_skills(args)
    if skills is None:
        return rc
    space = skills[0].params.merge(*(s.params for s in skills[1:])) if skills else mod.params
    if args.write:
        values = dict(zip(space.names, space.defaults))
        header = f"parameters of {', '.join(s.name for s in skills)} from {mod.path}"
        inputs = [args.file, *(args.params or ())]
        try:
            if args.write.endswith(".toml"):
                write_params_toml(args.write, values, header, inputs)
            else:
                write_params_ut(args.write, values, header, inputs)
        except OutputRefused as exc:
            return fail(f"{exc}; nothing written")
        except OSError as exc:
            return fail(f"cannot write {args.write}: {exc.strerror}")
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
            raw = f.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            why = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
            print(f"skilldsl: cannot read {f}: {why}", file=sys.stderr)
            rc = 2
            continue
        text = raw[1:] if raw.startswith(BOM) else raw     # the canonical form has no byte-order mark
        out = format_text(text, str(f))
        if out == raw:
            continue
        why = fmt_changes_meaning(text, out, str(f))
        if why:
            print(f"skilldsl: {f}: not written: formatting would {why} (a bug in fmt; please report it)",
                  file=sys.stderr)
            rc = max(rc, 1)
            continue
        changed += 1
        if args.check:
            print(f"would reformat {f}")
        else:
            try:
                atomic_write(f, out)
            except OSError as exc:
                print(f"skilldsl: cannot write {f}: {exc.strerror}", file=sys.stderr)
                rc = 2
                continue
            print(f"reformatted {f}")
    if rc:
        return rc
    return 1 if (args.check and changed) else 0


def fmt_changes_meaning(before: str, after: str, file: str = "<text>") -> str | None:
    """None where `after` (fmt's output) reads back as `before` does: the same errors (by code),
    and for a file without errors the same parameters and the same compiled skills."""
    from collections import Counter
    a, b = load_text(before, file), load_text(after, file)
    ea = Counter(d.code for d in a.diagnostics if d.is_error)
    eb = Counter(d.code for d in b.diagnostics if d.is_error)
    if ea != eb:
        new = sorted((eb - ea).elements()) or sorted((ea - eb).elements())
        return f"change the file's errors ({', '.join(new[:5])})"
    if ea:
        return None
    if a.params.to_list() != b.params.to_list():
        return "change the parameters"
    if list(a.skills) != list(b.skills):
        return "change the skills"
    for name, tpl in a.skills.items():
        try:
            same = tpl.compile().to_json() == b.skills[name].compile().to_json()
        except Exception:  # noqa: BLE001 - a skill that does not compile either way is compared by errors
            same = True
        if not same:
            return f"change skill {name}'s keyframes"
    return None


def add_allow_path(p: argparse.ArgumentParser) -> None:
    p.add_argument("--allow-path", action="append", metavar="DIR",
                   help="let agent files' USE and WITH read DIR too (default: the agent's folder and the "
                        "library only); repeatable")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("lint", help="check skill (and agent, .skl) files and folders")
    p.add_argument("paths", nargs="+", metavar="PATH")
    p.add_argument("--params", action="append", metavar="P", help="parameter file (TOML or UT tab form); repeatable")
    p.add_argument("--werror", action="store_true", help="treat warnings as errors")
    p.add_argument("--format", choices=("text", "json"), default="text")
    add_allow_path(p)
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
