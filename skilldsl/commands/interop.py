"""import, export: UT Austin Villa .skl files and FC Portugal slot behaviours, in and out.

    skilldsl import kick.skl --params defaultParams.txt -o kick.skill
    skilldsl import behaviors/ -o fcp.skill                # every *.xml of the folder
    skilldsl export kick.skill --to skl -o kick.skl --params-out kick_params.txt
    skilldsl export kick.skill --to fcp-xml -o behaviors/

Exit codes: 0 done (warnings allowed), 1 the input has errors (nothing written), 2 usage or I/O.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..diagnostics import Diagnostic, Severity, render_all
from ..files import OutputRefused, check_outputs, write_all
from .lang import report_warnings, unreadable, unused_param_warnings
from .report import fail, use_color


def _report(diags: list[Diagnostic]) -> None:
    if diags:
        color = use_color(sys.stderr)
        print(render_all(diags, color=color), file=sys.stderr)
        print(file=sys.stderr)


def _summary(diags: list[Diagnostic]) -> str:
    e = sum(d.severity is Severity.ERROR for d in diags)
    w = sum(d.severity is Severity.WARNING for d in diags)
    return f"{e} error(s), {w} warning(s)"


def _write(files: list[tuple[str | Path, str]], inputs) -> int | None:
    """Write every file atomically, or none (an exit code on failure): never onto an input."""
    try:
        write_all(files, inputs)
    except OutputRefused as exc:
        return fail(f"{exc}; nothing written")
    except OSError as exc:
        return fail(f"cannot write {exc.filename or ''}: {exc.strerror}; nothing written")
    return None


def _refused(outputs, inputs) -> int | None:
    """Exit 2 before any work where an output is one of the inputs (or a folder)."""
    try:
        check_outputs([o for o in outputs if o], inputs)
    except OutputRefused as exc:
        return fail(f"{exc}; nothing written")
    return None


def _same_ir(a_skills: dict, b_skills: dict, values=None, scales: bool = True) -> str | None:
    from ..interop.skl_writer import _first_difference
    for name, tpl in a_skills.items():
        if name not in b_skills:
            return f"skill {name} is missing"
        a = tpl.compile(values)
        b = b_skills[name].compile()
        if not scales:
            from dataclasses import replace
            a = replace(a, keyframes=tuple(replace(k, scales={}) for k in a.keyframes))
            b = replace(b, keyframes=tuple(replace(k, scales={}) for k in b.keyframes))
        diff = _first_difference(a, b, 1e-6)
        if diff:
            return f"skill {name}: {diff}"
    return None


# -- import --------------------------------------------------------------------------------------

def cmd_import(args) -> int:
    from ..lang import load_text
    paths = [Path(p) for p in args.files]
    for p in paths:
        if not p.exists():
            return fail(f"{p}: no such file or folder")
    skl = [p for p in paths if p.suffix.lower() == ".skl"]
    xml = [p for p in paths if p.is_dir() or p.suffix.lower() == ".xml"]
    other = [p for p in paths if p not in skl and p not in xml]
    if other:
        return fail(f"{other[0]}: import reads .skl files (UT Austin Villa) and .xml files or folders (FC Portugal)")
    if skl and xml:
        return fail("import one kind at a time: .skl files or FC Portugal .xml behaviours")
    if len(skl) > 1:
        return fail("import one .skl file at a time (its REFLECTSKILLs name skills of the same file)")
    inputs = [*paths, *(args.params or ())]
    if xml:
        from ..interop.fcp import xml_files
        inputs += xml_files(xml)
    if (rc := _refused([args.output], inputs)) is not None:
        return rc
    if skl:
        from ..interop.skl import skl_to_skill
        res = skl_to_skill(skl[0], args.params or (), args.type)
        source_skills = res.module.skills
        check_values = None
    else:
        from ..interop.fcp import import_behaviors, xml_files
        if args.params:
            return fail("--params applies to .skl files; FC Portugal behaviours hold plain numbers")
        files = xml_files(xml)
        if not files:
            return fail(f"no .xml files in {', '.join(map(str, xml))}")
        res = import_behaviors(xml, args.type if args.type is not None else 0)
        source_skills = None
        check_values = None
    _report(res.diagnostics)
    if not res.ok:
        print(f"import: {_summary(res.diagnostics)}; nothing written", file=sys.stderr)
        return 2 if unreadable(res.diagnostics) else 1
    # self-check: our language reads back to the same skills
    back = load_text(res.text, str(args.output or "<imported>"))
    if not back.ok:
        _report(back.errors)
        print("import: internal error: the written skill file does not check; nothing written", file=sys.stderr)
        return 1
    if source_skills is not None:
        diff = _same_ir(source_skills, back.skills, check_values)
        if diff:
            print(f"import: internal error: the written skill file differs from the source ({diff})", file=sys.stderr)
            return 1
    if args.output:
        if (rc := _write([(args.output, res.text)], inputs)) is not None:
            return rc
        print(f"wrote {args.output}: {len(back.skills)} skill(s) ({_summary(res.diagnostics)})", file=sys.stderr)
    else:
        sys.stdout.write(res.text)
    return 0


# -- export --------------------------------------------------------------------------------------

def cmd_export(args) -> int:
    from ..lang import load_file
    src = Path(args.file)
    if not src.exists():
        return fail(f"{src}: no such file")
    inputs = [src, *(args.params or ())]
    if args.to == "skl" and (rc := _refused([args.output, args.params_out], inputs)) is not None:
        return rc
    mod = load_file(src, args.params or ())
    if not mod.ok:
        _report(mod.diagnostics)
        print(f"export: {src}: {len(mod.errors)} error(s); nothing written", file=sys.stderr)
        return 2 if unreadable(mod.diagnostics) else 1
    if args.skill:
        missing = [s for s in args.skill if s not in mod.skills]
        if missing:
            from ..diagnostics import did_you_mean
            hint = did_you_mean(missing[0], mod.skills) or f"skills: {', '.join(mod.skills)}"
            return fail(f"no skill {missing[0]} in {src} ({hint})")
    chosen = [mod.skills[s] for s in args.skill] if args.skill else list(mod.skills.values())
    report_warnings(mod.diagnostics + unused_param_warnings(mod, chosen, args.params or ()))
    if args.to == "skl":
        return _export_skl(args, mod)
    return _export_fcp(args, mod)


def _export_skl(args, mod) -> int:
    from ..interop.skl_writer import export_skl
    from ..lang.paramfile import format_ut
    if args.skill:
        return fail("--skill applies to --to fcp-xml; a .skl export writes the whole file (REFLECTSKILLs "
                     "need their sources)")
    out = export_skl(mod)
    _report(out.diagnostics)
    params_out = args.params_out
    if params_out is None and args.output and out.values:
        params_out = str(Path(args.output).with_suffix("")) + "_params.txt"
    header = f"parameters of {Path(mod.path).name}, exported by skilldsl (UT Austin Villa: name<TAB>value)"
    inputs = [mod.path, *(args.params or ())]
    files = ([(args.output, out.text)] if args.output else []) + (
        [(params_out, format_ut(out.values, header))] if params_out else [])
    if (rc := _write(files, inputs)) is not None:      # both files, or neither
        return rc
    if not args.output:
        sys.stdout.write(out.text)
    where = args.output or "stdout"
    print(f"wrote {where}" + (f" and {params_out} ({len(out.values)} parameter(s))" if params_out else "")
          + f": {len(mod.skills)} skill(s), {_summary(out.diagnostics)}", file=sys.stderr)
    if out.values and not params_out:
        print("note: the .skl uses $parameters; give --params-out P.txt to write their values", file=sys.stderr)
    return 0


def _export_fcp(args, mod) -> int:
    from ..interop.fcp import export_fcp
    if not args.output:
        return fail("--to fcp-xml needs -o DIR (one <skill>.xml per skill)")
    if args.params_out:
        return fail("--params-out applies to --to skl; FC Portugal behaviours hold plain numbers")
    out_dir = Path(args.output)
    if out_dir.exists() and not out_dir.is_dir():
        return fail(f"{out_dir} is not a folder")
    out = export_fcp(mod, args.skill)
    _report(out.diagnostics)
    if (rc := _write([(out_dir / name, text) for name, text in out.files.items()],
                     [mod.path, *(args.params or ())])) is not None:
        return rc
    print(f"wrote {len(out.files)} behaviour(s) to {out_dir}/ ({_summary(out.diagnostics)})", file=sys.stderr)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("import", help="UT Austin Villa .skl or FC Portugal .xml behaviours -> our skill language")
    p.add_argument("files", nargs="+", metavar="FILE", help="one .skl file, or .xml behaviours / folders of them")
    p.add_argument("--params", action="append", metavar="P",
                   help="UT parameter file (name<TAB>value) for the .skl's $names; repeatable, later override earlier")
    p.add_argument("--type", type=int, choices=range(5), metavar="N", help="robot type 0-4 (default 0)")
    p.add_argument("-o", "--output", metavar="OUT.skill", help="write here (default: standard output)")
    p.set_defaults(func=cmd_import)

    p = sub.add_parser("export", help="our skill file -> UT Austin Villa .skl or FC Portugal .xml behaviours")
    p.add_argument("file", metavar="FILE.skill")
    p.add_argument("--to", required=True, choices=("skl", "fcp-xml"))
    p.add_argument("-o", "--output", metavar="OUT", help="the .skl file (default: standard output), or the folder "
                                                         "for fcp-xml")
    p.add_argument("--params-out", metavar="P.txt", help="with --to skl: write the parameter values here "
                                                         "(default with -o: OUT_params.txt)")
    p.add_argument("--params", action="append", metavar="P", help="parameter file with the values to export; repeatable")
    p.add_argument("--skill", action="append", metavar="NAME", help="with --to fcp-xml: only this skill; repeatable")
    p.set_defaults(func=cmd_export)
