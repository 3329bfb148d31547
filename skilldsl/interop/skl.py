"""UT Austin Villa's keyframe skill files (.skl): read, lint, import to our language, export.

    from skilldsl.interop.skl import load_skl, skl_to_skill
    from skilldsl.interop.skl_writer import export_skl
    mod = load_skl("kick.skl", params=["defaultParams.txt"])   # a skilldsl.lang.Module
    mod.diagnostics            # located errors for every malformed statement, never raised
    mod.skills["KickLeft"].compile()
    mod.skills["KickLeft"].extra["ik"]   # setfoot / stabilize / curves, kept, not simulated
    text = skl_to_skill("kick.skl", params=["defaultParams.txt"]).text   # our language
    out = export_skl(load_file("kick.skill"))   # .skl text + the parameter values

Three modules: skl_reader.py reads the text (parse_skl -> SklFile, grammar/skl.lark); this one
checks it into a Module (load_skl, lint_skl) and converts it to our language (skl_to_skill,
write_skill); skl_writer.py writes .skl files from ours (export_skl).

Mapping (docs/interop.md): STARTSKILL/ENDSKILL -> SKILL; STARTSTATE/ENDSTATE -> KEYFRAME n
(numbered 1, 2, ...); settar -> setTarget, inctar -> increaseTarget, setscale -> setScale,
reset -> reset, wait -> wait; REFLECTSKILL a b -> SKILL b MIRROR a CONVENTION ut. A state
with no wait lasts one control cycle in UT's agent, so it is read as `wait 0.02`. The IK
statements (setfoot, stabilize, STARTCURVE ... ENDCURVE) are kept in SkillTemplate.extra["ik"]
and reported as "not simulated yet"; in our language they travel as `# @skl ...` comments.
What UT's format cannot say travels as `# @skilldsl <line of our language>` comments (ROBOT,
PARAM with RANGE/SIGMA/UNIT, LOOP, KEYFRAME n LINEAR) that this reader applies.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from ..diagnostics import Diagnostic, did_you_mean, error, has_errors, warning
from ..expr import Expr, Num, Var, fmt_number
from ..files import read_source
from ..lang import Module
from ..lang import ast
from ..lang.checker import check_tree
from ..lang.fmt import format_item, format_text
from ..lang.paramfile import read_many
from ..robot import RobotProfile, load_robot
from ..span import Span
from .skl_reader import IK_COMMENT, IK_PARAM, UT_CYCLE, SklFile, SklText, parse_skl


# ---------------------------------------------------------------------------------------------
# Load, lint

def _robot_for(robot_type: int | None) -> RobotProfile | None:
    if robot_type is not None:
        return load_robot("nao", robot_type)
    return None  # the checker reads the ROBOT annotation (default nao type 0)


def load_skl_text(text: str, file: str = "<skl>", values: Mapping[str, float] | None = None,
                  robot_type: int | None = None, params_given: bool = True) -> tuple[Module, SklFile]:
    """Check a .skl text: a Module (skills as templates, IK in extra["ik"]) and the read file."""
    sf = parse_skl(text, file)
    values = dict(values or {})
    diags = list(sf.diagnostics)
    tx = SklText(text, file)
    declared = {p.name.text for p in sf.tree.params} | {p.name.text for s in sf.tree.skills for p in s.params}
    missing = set()
    for name, span in sf.var_uses:
        if name not in values and name not in declared:
            missing.add(name)
            hint = did_you_mean(name, list(values)) if values else None
            diags.append(error("X030", f"no parameter file defines ${name}", span,
                               hint or ("give the parameter files with --params P.txt (later files override earlier ones)"
                                        if not params_given else "add a line 'name<TAB>value' to a parameter file"),
                               tx.line(span.line)))
    res = check_tree(sf.tree, values, _robot_for(robot_type), reported=missing)   # X030 says it, not E150
    for d in res.diagnostics:
        if d.code == "E130":   # UT's agent clamps a target beyond the limits; so do we: a warning here
            d = warning("X130", d.message, d.span, "the joint stops at its limit, and our compiler clamps the "
                                                   "target to it; import writes the clamped value", d.source_line)
        diags.append(d)
    for name, tpl in res.skills.items():
        tpl.extra["ik"] = list(sf.ik.get(name, []))
        tpl.extra["format"] = "skl"
    mod = Module(file, sf.tree, res.skills, diags, res.params, res.robot)
    return mod, sf


def load_skl(path: str | Path, params: Iterable[str | Path] = (), robot_type: int | None = None) -> Module:
    """Read and check a .skl file with UT parameter files (`name<TAB>value`; later override earlier)."""
    mod, _ = _load(path, params, robot_type)
    return mod


def _load(path, params, robot_type, report_unused: bool = False):
    p = Path(path)
    try:
        text = read_source(p)
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
        return Module(str(p), None, diagnostics=[error("X000", f"cannot read {p}: {why}", Span(str(p), 1, 1))]), None
    params = list(params)
    values, pdiags = read_many(params)
    mod, sf = load_skl_text(text, str(p), values, robot_type, params_given=bool(params))
    mod.diagnostics = pdiags + mod.diagnostics
    if report_unused and params and values:
        # UT's parameter files also hold the walk engine's and the other skill files' parameters:
        # one summary, not a warning per name (and none from lint, which checks files one by one)
        known = set(mod.params.names) | (set(sf.vars_used) if sf is not None else set())
        unused = [k for k in values if k not in known]
        if unused:
            shown = ", ".join(unused[:5]) + (", ..." if len(unused) > 5 else "")
            mod.diagnostics.append(warning(
                "X031", f"{len(unused)} parameter(s) of the parameter files are not used by {p.name}: {shown}",
                Span(str(params[-1]), 1, 1), "they are not carried into the imported skill file"))
    return mod, sf


def lint_skl(path: str, params: Iterable[str] = ()) -> list[Diagnostic]:
    """What `skilldsl lint` reports for a .skl file."""
    return load_skl(path, params).diagnostics


# ---------------------------------------------------------------------------------------------
# .skl -> our language

@dataclass
class Imported:
    text: str                          # the .skill text
    module: Module                     # the .skl as read
    diagnostics: list[Diagnostic]

    @property
    def ok(self) -> bool:
        return not has_errors(self.diagnostics)


def skl_to_skill(path: str | Path, params: Iterable[str | Path] = (), robot_type: int | None = None) -> Imported:
    """Our language for a .skl file (nothing written; `text` is empty when the file has errors)."""
    mod, sf = _load(path, params, robot_type, report_unused=True)
    if sf is None or not mod.ok:
        return Imported("", mod, mod.diagnostics)
    values, _ = read_many(list(params))
    return Imported(write_skill(sf, mod, values), mod, mod.diagnostics)


def write_skill(sf: SklFile, mod: Module, values: Mapping[str, float]) -> str:
    robot = mod.robot
    out: list[str] = []
    used = list(sf.vars_used)

    def param_line(d: ast.ParamDecl) -> str:
        name = d.name.text
        if name in values:
            d = ast.ParamDecl(d.name, Num(None, float(values[name])), d.range, d.sigma, d.unit, d.span)
        note = sf.param_comments.get(name)
        return param_text(d) + (f"  {note}" if note else "")

    if sf.tree.robot is not None:
        out.append(format_item(("robot", sf.tree.robot)))
    elif robot.type != 0:
        out.append(f"ROBOT {robot.name} TYPE {robot.type}")
    file_params = {p.name.text: p for p in sf.tree.params}
    if robot.type != 0 or sf.tree.robot is not None:
        out.append("")
    skill_scoped = {p.name.text for s in sf.tree.skills for p in s.params}
    in_space = set(mod.params.names)
    for name in list(file_params) + [n for n in used if n not in file_params and n not in skill_scoped]:
        if name in file_params:
            out.append(param_line(file_params[name]))
        elif name in values and name in in_space:
            out.append(f"PARAM ${name} = {fmt_number(float(values[name]))}")
        elif name in values:   # used by IK statements only: kept for the exporter's parameter file
            out.append(f"# {IK_PARAM} {name} {fmt_number(float(values[name]))}")
    if len(out):
        out.append("")
    lead = 0
    while lead < len(sf.events) and sf.events[lead][0] == "comment":
        lead += 1
    if lead:
        out[:0] = [ev[1] for ev in sf.events[:lead]] + [""]
    for ev in sf.events[lead:]:
        kind = ev[0]
        if kind == "comment":
            _, txt, trailing = ev
            if trailing and out and out[-1] and not out[-1].lstrip().startswith("#"):
                out[-1] += "  " + txt
            else:
                out.append(txt)
        elif kind == "skill":
            _blank_before_comments(out)
            out.append(f"SKILL {ev[1].name.text}")
        elif kind == "loop":
            out.insert(_after_skill_line(out), "LOOP" + (f"  {ev[1]}" if ev[1] else ""))
        elif kind == "keyframe":
            _blank_before_comments(out)
            out.append(format_item(("keyframe", ev[1])))
        elif kind == "stmt":
            st: ast.Statement = ev[1]
            note = ""
            if st.pairs:
                pairs = []
                for n, v in st.pairs:
                    j = robot.resolve(n.text) or n.text
                    if st.kind == "setTarget" and isinstance(v, Num) and robot.resolve(j) is not None:
                        c = robot.joint(j).clamp(v.value)
                        if c != v.value:
                            note += f"{' ' if note else '  # '}.skl: {n.text} {fmt_number(v.value)}, clamped to the limits;"
                            v = Num(v.span, c)
                    pairs.append((ast.Name(j, n.span), v))
                st = ast.Statement(st.kind, st.span, pairs)
            elif st.groups:
                st = ast.Statement("reset", st.span, groups=[ast.Name(g.text.upper(), g.span) for g in st.groups])
            out.append(format_item(("stmt", st)) + note.rstrip(";"))
        elif kind == "synth_wait":
            out.append(f"wait {fmt_number(UT_CYCLE)}  # the .skl state has no wait: UT's agent ends it on the next cycle")
        elif kind == "ik":
            for ln in ev[1].skl_lines():
                out.append(f"# {IK_COMMENT} {ln}")
        elif kind == "reflect":
            d = ev[1]
            _blank_before_comments(out)
            out.append(f"SKILL {d.name.text} MIRROR {d.mirror.text} CONVENTION ut")
        elif kind == "param" and ev[2]:
            out.append(param_line(ev[1]))   # a skill's own parameter (file-level ones are written above)
    return format_text("\n".join(out) + "\n")


def param_text(d: ast.ParamDecl) -> str:
    """A PARAM line that reads back: values that are not plain non-negative numbers in
    parentheses, so that `RANGE -120 -60` cannot read as one value -120 - 60."""
    def v(e: Expr) -> str:
        s = str(e)
        return s if isinstance(e, (Num, Var)) and not s.startswith("-") else f"({s})"
    out = f"PARAM ${d.name.text} = {d.default}"
    if d.range:
        out += f" RANGE {v(d.range[0])} {v(d.range[1])}"
    if d.sigma is not None:
        out += f" SIGMA {v(d.sigma)}"
    if d.unit is not None:
        out += f" UNIT {d.unit.text}"
    return out


def _blank_before_comments(out: list[str]) -> None:
    """A blank line above the next item and the comment lines that lead up to it."""
    i = len(out)
    while i > 0 and out[i - 1].startswith("#"):
        i -= 1
    if i > 0 and out[i - 1] != "":
        out.insert(i, "")


def _after_skill_line(out: list[str]) -> int:
    for i in range(len(out) - 1, -1, -1):
        if out[i].startswith("SKILL "):
            return i + 1
    return len(out)


__all__ = ["load_skl", "load_skl_text", "lint_skl", "skl_to_skill", "write_skill", "param_text", "Imported"]
