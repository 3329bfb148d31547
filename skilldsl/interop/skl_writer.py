"""Our skills -> UT Austin Villa's .skl and a tab-separated parameter file.

    from skilldsl.lang import load_file
    from skilldsl.interop.skl_writer import export_skl
    out = export_skl(load_file("kick.skill"))
    out.text          # the .skl
    out.values        # {name: value} for the parameter file (format_ut / write_params_ut)
    out.diagnostics   # what could not be said exactly in .skl (warnings), located in the .skill

The writer follows the source text, so parameters stay `$name`, expressions stay expressions
and comments stay where they were. What .skl cannot say travels in `# @skilldsl <our line>`
comments (ROBOT, PARAM with its RANGE/SIGMA/UNIT, LOOP, KEYFRAME n LINEAR) that our .skl reader
applies and UT's loader skips; `# @skl <statement>` comments (IK statements kept by the importer)
become statements again. KEYFRAME n MIRROR m has no .skl form: the mirrored pose is written out
as settar of every joint, as expressions over the parameters. SKILL x MIRROR y CONVENTION ut is
REFLECTSKILL y x; with the standard convention (neck yaw flipped) it is REFLECTSKILL only when
the neck yaw never moves, else the mirrored keyframes are written out. The result is read back
and compared with the original at the parameter values: any difference is a warning (X301).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from ..diagnostics import Diagnostic, warning
from ..expr import BinOp, Expr, Neg, Num
from ..lang import Module, ast
from ..lang.fmt import format_item
from ..robot import RobotProfile
from ..span import Span
from .skl import load_skl_text, param_text
from .skl_reader import ANNOTATION, IK_COMMENT, IK_PARAM, UT_CYCLE, ut_value

PAIRS_PER_LINE = 6


@dataclass
class Exported:
    text: str
    values: dict[str, float]
    diagnostics: list[Diagnostic] = field(default_factory=list)


def effector(robot: RobotProfile, joint: str) -> str:
    j = robot.joint(joint)
    return next((a for a in j.aliases if a.upper().startswith("EFF_")), j.name)


# -- symbolic poses (for mirrored keyframes and written-out mirrored skills) -------------------

def _neg(e: Expr) -> Expr:
    if isinstance(e, Num):
        return Num(None, -e.value)
    if isinstance(e, Neg):
        return e.operand
    return Neg(None, e)


@dataclass
class _Frame:
    number: int
    pose: dict[str, Expr]
    scales: dict[str, Expr]
    wait: Expr | None
    interp: str


_MIRRORS: dict[tuple[str, int], list[tuple[str, str, bool, bool]]] = {}


def _mirror(robot: RobotProfile, pose: Mapping[str, Expr], ut: bool) -> dict[str, Expr]:
    key = (robot.name, robot.type)
    if key not in _MIRRORS:
        _MIRRORS[key] = [(j.name, robot.joint(j.mirror).name, robot.joint(j.mirror).flip, robot.joint(j.mirror).ut_flip)
                         for j in robot.joints]
    out = {}
    for name, src, flip, ut_flip in _MIRRORS[key]:
        out[name] = _neg(pose[src]) if (ut_flip if ut else flip) else pose[src]
    return out


def symbolic_frames(tree: ast.SkillFile, robot: RobotProfile) -> dict[str, list[_Frame]]:
    """Per skill, the pose after each keyframe as expressions over the parameters (clamping
    of literal arithmetic done; a parameter expression is not clamped)."""
    decls = {s.name.text: s for s in tree.skills}
    memo: dict[str, list[_Frame]] = {}

    def frames(name: str, chain=()) -> list[_Frame]:
        if name in memo:
            return memo[name]
        d = decls[name]
        if d.mirror is not None:
            if d.mirror.text in chain or d.mirror.text not in decls:
                return []
            ut = d.convention is not None and d.convention.text.lower() == "ut"
            out = [_Frame(f.number, _mirror(robot, f.pose, ut), {robot.joint(j).mirror: v for j, v in f.scales.items()},
                          f.wait, f.interp) for f in frames(d.mirror.text, chain + (name,))]
            memo[name] = out
            return out
        defaults = robot.default_pose()
        pose: dict[str, Expr] = {j: Num(None, v) for j, v in defaults.items()}
        scales: dict[str, Expr] = {}
        out: list[_Frame] = []
        numbers: dict[int, int] = {}
        for kf in d.keyframes:
            wait = None
            if kf.mirror is not None and kf.mirror[0] in numbers:
                m = out[numbers[kf.mirror[0]]]
                pose, wait = _mirror(robot, m.pose, False), m.wait
            for st in kf.statements:
                if st.kind == "reset":
                    for g in st.groups:
                        for j in robot.group(g.text.upper()):
                            pose[j] = Num(None, defaults[j])
                elif st.kind == "wait":
                    wait = st.value
                else:
                    for n, v in st.pairs:
                        j = robot.resolve(n.text)
                        if j is None:
                            continue
                        if st.kind == "setScale":
                            scales[j] = v
                        elif st.kind == "setTarget":
                            pose[j] = Num(None, robot.joint(j).clamp(v.value)) if isinstance(v, Num) else v
                        else:
                            prev = pose[j]
                            if isinstance(prev, Num) and isinstance(v, Num):
                                pose[j] = Num(None, robot.joint(j).clamp(prev.value + v.value))
                            else:
                                pose[j] = (BinOp(None, "-", prev, Num(None, -v.value)) if isinstance(v, Num) and v.value < 0
                                           else BinOp(None, "+", prev, v))
            numbers.setdefault(kf.number, len(out))
            out.append(_Frame(kf.number, dict(pose), dict(scales), wait, kf.interp))
        memo[name] = out
        return out

    return {n: frames(n) for n in decls}


# -- the writer ----------------------------------------------------------------------------------

def export_skl(mod: Module) -> Exported:
    """The .skl text of a checked module (mod.ok), the parameter values and the warnings."""
    tree, robot = mod.tree, mod.robot
    diags: list[Diagnostic] = []
    frames = symbolic_frames(tree, robot)
    decls = {s.name.text: s for s in tree.skills}
    out: list[str] = []
    pending: list[str] = []          # comments and blank lines, written before the next item
    ik_params: dict[str, float] = {}
    state = {"skill": None, "state": False}
    written: set[str] = set()
    deferred: list[ast.SkillDecl] = []

    def warn(code, msg, span, hint=None):
        diags.append(warning(code, msg, span, hint, tree.source_line(span.line) if span else None))

    def flush():
        out.extend(pending)
        pending.clear()

    def close_state():
        if state["state"]:
            out.append("ENDSTATE")
            state["state"] = False

    def close_skill():
        close_state()
        if state["skill"] is not None:
            out.append("ENDSKILL")
            written.add(state["skill"])
            state["skill"] = None
            emit_deferred()

    def emit_deferred():
        for d in list(deferred):
            if d.mirror.text in written:
                deferred.remove(d)
                out.append("")
                mirror_skill(d)

    def settar(pose: Mapping[str, Expr], joints) -> list[str]:
        pairs = [f"{effector(robot, j)} {ut_value(pose[j])}" for j in joints]
        return [f"settar {' '.join(pairs[i:i + PAIRS_PER_LINE])} end" for i in range(0, len(pairs), PAIRS_PER_LINE)]

    def mirror_skill(d: ast.SkillDecl):
        ut = d.convention is not None and d.convention.text.lower() == "ut"
        src_frames = frames.get(d.mirror.text, [])
        safe = ut or all(isinstance(f.pose["hj1"], Num) and f.pose["hj1"].value == 0 for f in src_frames)
        src_loop = decls[d.mirror.text].loop is not None if d.mirror.text in decls else False
        if safe and not (d.loop is not None and not src_loop):
            out.append(f"REFLECTSKILL {d.mirror.text} {d.name.text}")
            written.add(d.name.text)
            return
        why = ("UT's REFLECTSKILL keeps the neck yaw, this skill flips it (CONVENTION standard)" if not safe
               else "it adds LOOP to its source")
        warn("X302", f"{d.name.text} is written out keyframe by keyframe: {why}", d.span,
             "write 'CONVENTION ut' to export it as REFLECTSKILL" if not safe
             else "REFLECTSKILL copies its source's LOOP (or its absence)")
        out.append(f"STARTSKILL {d.name.text}")
        if d.loop is not None or src_loop:
            out.append(f"# {ANNOTATION} LOOP")
        root, seen = decls.get(d.mirror.text), set()
        while root is not None and root.mirror is not None and root.name.text not in seen:
            seen.add(root.name.text)
            root = decls.get(root.mirror.text)
        for p in (root.params if root is not None else ()):   # the source's own parameters, same names
            out.append(f"# {ANNOTATION} {param_text(p)}")
        prev_scales: dict[str, Expr] = {}
        for f in frames[d.name.text]:
            out.append(f"STARTSTATE  # {ANNOTATION} KEYFRAME {f.number}{' LINEAR' if f.interp == 'linear' else ''}")
            out.extend(settar(f.pose, robot.joint_names))
            changed = [j for j, v in f.scales.items() if prev_scales.get(j) is not v]
            if changed:
                out.append("setscale " + " ".join(f"{effector(robot, j)} {ut_value(f.scales[j])}" for j in changed) + " end")
            prev_scales = f.scales
            if f.wait is not None:
                out.append(f"wait {ut_value(f.wait)} end")
            out.append("ENDSTATE")
        out.append("ENDSKILL")
        written.add(d.name.text)

    for line in tree.lines:
        item, comment = line.item, line.comment
        tail = f"  {comment}" if comment else ""
        if item is None:
            if comment is None:
                pending.append("")
            elif comment.startswith(f"# {IK_PARAM} "):
                parts = comment.split()
                try:
                    ik_params[parts[2]] = float(parts[3])
                except (IndexError, ValueError):
                    warn("X303", f"cannot read this {IK_PARAM} comment", Span(tree.path, line.number, 1))
            elif comment.startswith(f"# {IK_COMMENT} "):
                flush()
                if state["state"]:
                    out.append(comment[len(IK_COMMENT) + 3:].strip())
                else:
                    out.append(comment)
                    warn("X305", f"an {IK_COMMENT} statement outside a keyframe stays a comment",
                         Span(tree.path, line.number, 1), "IK statements belong to a keyframe (a .skl state)")
            else:
                pending.append(comment)
            continue
        kind, node = item
        if kind == "robot":
            flush()
            out.append(f"# {ANNOTATION} {format_item(item)}{tail}")
        elif kind == "param":
            flush()
            out.append(f"# {ANNOTATION} {param_text(node)}{tail}")
        elif kind == "skill":
            close_skill()
            while pending and pending[0] == "":
                pending.pop(0)
            out.append("")
            flush()
            if node.mirror is not None:
                if node.mirror.text in written:
                    mirror_skill(node)
                else:
                    deferred.append(node)
                if tail:
                    out.append(comment)
                continue
            state["skill"] = node.name.text
            out.append(f"STARTSKILL {node.name.text}{tail}")
        elif kind == "loop":
            flush()
            if state["skill"] is not None:     # a mirrored skill's LOOP is handled with its REFLECTSKILL
                out.append(f"# {ANNOTATION} LOOP{tail}")
        elif kind == "keyframe":
            close_state()
            flush()
            state["state"] = True
            sk = frames.get(state["skill"] or "", [])
            head = f"KEYFRAME {node.number}{' LINEAR' if node.interp == 'linear' else ''}"
            out.append(f"STARTSTATE  # {ANNOTATION} {head}{'  ' + comment if comment else ''}")
            if node.mirror is not None:
                m = node.mirror[0]
                src = next((f for f in sk if f.number == m), None)
                if src is not None:
                    out.append(f"# KEYFRAME {node.number} MIRROR {m}: keyframe {m}'s pose mirrored")
                    out.extend(settar(_mirror(robot, src.pose, False), robot.joint_names))
                    own_wait = any(st.kind == "wait" for st in node.statements)
                    if not own_wait and src.wait is not None:
                        out.append(f"wait {ut_value(src.wait)} end")
            if not any(st.kind == "wait" for st in node.statements) and node.mirror is None:
                warn("X304", f"keyframe {node.number} has no wait: UT's agent holds a state without wait for one "
                             f"cycle ({UT_CYCLE:g} s), ours for none", node.span, "add a wait")
        elif kind == "stmt":
            flush()
            st: ast.Statement = node
            if st.kind == "reset":
                out.append("reset " + " ".join(g.text.upper() for g in st.groups) + f" end{tail}")
            elif st.kind == "wait":
                out.append(f"wait {ut_value(st.value)} end{tail}")
            else:
                word = {"setTarget": "settar", "increaseTarget": "inctar", "setScale": "setscale"}[st.kind]
                pairs = " ".join(f"{effector(robot, robot.resolve(n.text) or n.text)} {ut_value(v)}"
                                 for n, v in st.pairs)
                out.append(f"{word} {pairs} end{tail}")
        else:
            flush()
            out.append(f"# {line}")
    close_skill()
    flush()
    for d in deferred:
        out.append("")
        mirror_skill(d)
    while out and out[0] == "":
        out.pop(0)
    text = "\n".join(out).rstrip() + "\n"
    values = {n: float(v) for n, v in zip(mod.params.names, mod.params.defaults)}
    values.update(ik_params)
    diags += _compare(mod, text, values)
    return Exported(text, values, diags)


def _compare(mod: Module, text: str, values: Mapping[str, float]) -> list[Diagnostic]:
    """Read the .skl back and compare the compiled skills with the originals."""
    back, _ = load_skl_text(text, "<exported .skl>", values, mod.robot.type)
    diags: list[Diagnostic] = []
    if not back.ok:
        first = back.errors[0]
        return [warning("X301", f"the exported .skl does not read back cleanly: {first.message} "
                                f"(line {first.span.line if first.span else '?'})", None)]
    for name, tpl in mod.skills.items():
        if name not in back.skills:
            diags.append(warning("X301", f"skill {name} is missing from the exported .skl", tpl.span))
            continue
        a, b = tpl.compile(), back.skills[name].compile(values)
        diff = _first_difference(a, b)
        if diff:
            diags.append(warning("X301", f"skill {name} reads back differently from the .skl: {diff}", tpl.span,
                                 "an increaseTarget past a joint limit inside a mirrored keyframe is clamped in "
                                 "ours, not in the written-out expression"))
    return diags


def _first_difference(a, b, tol: float = 1e-9) -> str | None:
    if a.loop != b.loop:
        return f"LOOP {a.loop} vs {b.loop}"
    if len(a.keyframes) != len(b.keyframes):
        return f"{len(a.keyframes)} keyframes vs {len(b.keyframes)}"
    for ka, kb in zip(a.keyframes, b.keyframes):
        if ka.index != kb.index or ka.interp != kb.interp:
            return f"keyframe {ka.index} {ka.interp} vs {kb.index} {kb.interp}"
        if abs(ka.wait - kb.wait) > tol:
            return f"keyframe {ka.index} wait {ka.wait:g} vs {kb.wait:g}"
        for j, v in ka.targets.items():
            if abs(v - kb.targets.get(j, float("nan"))) > tol or kb.targets.get(j) is None:
                return f"keyframe {ka.index} {j} {v:g} vs {kb.targets.get(j)}"
        sa = {j: v for j, v in ka.scales.items()}
        sb = {j: v for j, v in kb.scales.items()}
        for j in set(sa) | set(sb):
            if abs(sa.get(j, 1.0) - sb.get(j, 1.0)) > tol:
                return f"keyframe {ka.index} scale of {j} {sa.get(j, 1.0):g} vs {sb.get(j, 1.0):g}"
    return None


__all__ = ["export_skl", "Exported", "ut_value", "effector", "symbolic_frames"]
