"""FC Portugal's slot behaviours (XML): read, import to our language, export.

    <behavior description="kick" auto_head="0">
      <slot delta="0.08">
        <move id="6" angle="40"/>        <!-- llj3 -->
      </slot>
    </behavior>

Joint ids in FC Portugal's order: 0 hj1, 1 hj2, then left and right interleaved (2 llj1, 3 rlj1,
4 llj2, 5 rlj2, ... 12 llj6, 13 rlj6), then the arms (14 laj1, 15 raj1, ... 20 laj4, 21 raj4),
and on type 4 the toes (22 llj7, 23 rlj7). Their sign convention negates rlj2, rlj6, raj2, laj3
and laj4 against ours, so that a symmetric pose reads the same on both sides; this module
converts both ways. Each slot moves the listed joints linearly from the pose at the slot's start
to its targets over `delta` seconds: a slot is our `KEYFRAME n LINEAR` with `wait delta`.

What FC Portugal's format cannot say travels in attributes their reader ignores:
`skilldsl_loop="1"` on <behavior> (LOOP), `skilldsl_keyframe="n"` (the keyframe number) and
`skilldsl_interp="step"` (a step keyframe) on <slot>.
"""

from __future__ import annotations

import re
import xml.parsers.expat
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

from ..diagnostics import Diagnostic, error, has_errors, warning
from ..expr import Num, fmt_number
from ..lang import Module, ast
from ..lang.checker import check_tree
from ..robot import RobotProfile, load_robot
from ..span import Span

FCP_ORDER = ("hj1", "hj2",
             "llj1", "rlj1", "llj2", "rlj2", "llj3", "rlj3", "llj4", "rlj4", "llj5", "rlj5", "llj6", "rlj6",
             "laj1", "raj1", "laj2", "raj2", "laj3", "raj3", "laj4", "raj4",
             "llj7", "rlj7")
FCP_NEGATED = frozenset({"rlj2", "rlj6", "raj2", "laj3", "laj4"})
TOL = 1e-9


def to_fcp(joint: str, deg: float) -> float:
    """Our angle -> FC Portugal's (their sign convention)."""
    return -deg if joint in FCP_NEGATED else deg


def from_fcp(joint: str, deg: float) -> float:
    return -deg if joint in FCP_NEGATED else deg


def fcp_id(joint: str) -> int:
    return FCP_ORDER.index(joint)


@dataclass
class Move:
    joint: str
    angle: float              # ours (sign converted, clamped to the joint's limits), degrees
    span: Span
    shipped: float | None = None   # FC Portugal's angle as written, when the limits clamped it


@dataclass
class Slot:
    delta: float
    moves: list[Move]
    span: Span
    keyframe: int | None = None
    interp: str = "linear"


@dataclass
class Behavior:
    name: str
    path: str
    description: str = ""
    auto_head: bool = False
    loop: bool = False
    slots: list[Slot] = field(default_factory=list)
    span: Span | None = None


def skill_name(stem: str) -> str:
    """A behaviour's file name as a skill name (letters, digits, '_')."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", stem)
    return name if re.match(r"[A-Za-z_]", name) else f"fcp_{name}"


def parse_behavior(text: str, file: str = "<xml>", robot: RobotProfile | None = None) -> tuple[Behavior, list[Diagnostic]]:
    """Read one behaviour; every problem is a located Diagnostic (nothing raised)."""
    robot = robot or load_robot("nao", 0)
    lines = text.splitlines()
    diags: list[Diagnostic] = []
    b = Behavior(skill_name(Path(file).stem), file)
    p = xml.parsers.expat.ParserCreate()
    stack: list[str] = []
    slot: Slot | None = None

    def here() -> Span:
        return Span(file, p.CurrentLineNumber, p.CurrentColumnNumber + 1)

    def src(sp: Span) -> str:
        return lines[sp.line - 1] if 0 < sp.line <= len(lines) else ""

    def err(code, msg, sp, hint=None):
        diags.append(error(code, msg, sp, hint, src(sp)))

    def warn(code, msg, sp, hint=None):
        diags.append(warning(code, msg, sp, hint, src(sp)))

    def number(attrs, key, sp, what) -> float | None:
        raw = attrs.get(key)
        if raw is None:
            err("X203", f"<{what}> needs a {key}=\"...\" attribute", sp)
            return None
        try:
            v = float(raw)
        except ValueError:
            v = float("nan")
        if v != v or v in (float("inf"), float("-inf")):
            err("X204", f"{key}=\"{raw}\" is not a number", sp)
            return None
        return v

    def start(name, attrs):
        nonlocal slot
        sp = here()
        depth = len(stack)
        stack.append(name)
        if depth == 0:
            if name != "behavior":
                err("X202", f"the root element is <{name}>, expected <behavior>", sp)
                return
            b.span = sp
            b.description = attrs.get("description", "")
            b.auto_head = attrs.get("auto_head", "0").strip() == "1"
            b.loop = attrs.get("skilldsl_loop", "0").strip() == "1"
            return
        parent = stack[-2]
        if name == "slot" and parent == "behavior":
            delta = number(attrs, "delta", sp, "slot")
            if delta is not None and delta < 0:
                err("X205", f"delta must not be negative, got {delta:g}", sp)
            elif delta == 0:
                warn("X253", "a slot of delta 0 ends as it starts: its moves become the next slot's start pose", sp)
            slot = Slot(delta if delta is not None else 0.0, [], sp)
            kf = attrs.get("skilldsl_keyframe")
            if kf is not None:
                try:
                    slot.keyframe = int(kf)
                except ValueError:
                    err("X204", f"skilldsl_keyframe=\"{kf}\" is not a whole number", sp)
            if attrs.get("skilldsl_interp", "linear") == "step":
                slot.interp = "step"
            b.slots.append(slot)
        elif name == "move" and parent == "slot":
            ident = attrs.get("id")
            angle = number(attrs, "angle", sp, "move")
            if ident is None:
                err("X203", "<move> needs an id=\"...\" attribute", sp)
                return
            try:
                i = int(ident)
            except ValueError:
                err("X204", f"id=\"{ident}\" is not a whole number", sp)
                return
            names = robot.joint_names
            if not 0 <= i < len(FCP_ORDER) or FCP_ORDER[i] not in names:
                top = max(k for k, j in enumerate(FCP_ORDER) if j in names)
                hint = ("ids 22 and 23 are the toes of robot type 4: import with --type 4" if i in (22, 23)
                        else f"FC Portugal's joint ids run 0..{top} for {robot.name} type {robot.type}")
                err("X206", f"unknown joint id {i}", sp, hint)
                return
            if angle is None or slot is None:
                return
            joint = FCP_ORDER[i]
            if any(m.joint == joint for m in slot.moves):
                warn("X254", f"joint id {i} ({joint}) moves twice in one slot: the last one counts", sp)
                slot.moves = [m for m in slot.moves if m.joint != joint]
            ours = from_fcp(joint, angle)
            lim = robot.joint(joint)
            clamped = lim.clamp(ours)
            if clamped != ours:    # FC Portugal ships such targets; the league's server clamps them
                conv = f" (ours {fmt_number(ours)})" if joint in FCP_NEGATED else ""
                warn("X255", f"id {i} ({joint}, {lim.function}): angle {fmt_number(angle)}{conv} is beyond the "
                             f"limits {fmt_number(lim.lo)}..{fmt_number(lim.hi)}: clamped to {fmt_number(clamped)}", sp,
                     "the league's server clamps targets to the limits too; import writes the clamped value")
            slot.moves.append(Move(joint, clamped, sp, angle if clamped != ours else None))
        else:
            warn("X252", f"<{name}> inside <{parent}> is not part of a slot behaviour: ignored", sp,
                 "a behaviour holds <slot delta=...> elements, each holding <move id=... angle=.../>")

    def end(name):
        stack.pop()

    def doctype(*_a):
        err("X207", "a DOCTYPE is not accepted in a behaviour file", here())
        raise _Stop()

    p.StartElementHandler = start
    p.EndElementHandler = end
    p.StartDoctypeDeclHandler = doctype
    try:
        p.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        sp = Span(file, exc.lineno, (exc.offset or 0) + 1)
        err("X201", f"not well-formed XML: {xml.parsers.expat.ErrorString(exc.code)}", sp)
    except _Stop:
        pass
    if b.span is None and not has_errors(diags):
        err("X202", "no <behavior> element", Span(file, 1, 1))
    elif b.span is not None and not b.slots and not has_errors(diags):
        err("X208", "the behaviour has no slots", b.span, "add <slot delta=\"seconds\"> elements")
    return b, diags


class _Stop(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# Behaviour -> our syntax tree -> checked templates

def _tree(behaviors: list[Behavior], robot: RobotProfile, text: str, file: str) -> ast.SkillFile:
    tree = ast.SkillFile(path=file, text=text)
    if robot.type != 0:
        sp = Span(file, 1, 1)
        tree.robot = ast.RobotDecl(ast.Name(robot.name, sp), robot.type, sp)
    for b in behaviors:
        sd = ast.SkillDecl(ast.Name(b.name, b.span), b.span, loop=b.span if b.loop else None)
        for n, s in enumerate(b.slots, start=1):
            kf = ast.KeyframeDecl(s.keyframe if s.keyframe is not None else n, s.span, interp=s.interp)
            if s.moves:
                kf.statements.append(ast.Statement("setTarget", s.span,
                                                   [(ast.Name(m.joint, m.span), Num(m.span, m.angle)) for m in s.moves]))
            kf.statements.append(ast.Statement("wait", s.span, value=Num(s.span, s.delta)))
            sd.keyframes.append(kf)
        tree.skills.append(sd)
    return tree


def load_behavior(path: str | Path, robot_type: int = 0) -> Module:
    """Read and check one behaviour file (its skill is named after the file)."""
    p = Path(path)
    robot = load_robot("nao", robot_type)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
        return Module(str(p), None, diagnostics=[error("X200", f"cannot read {p}: {why}", Span(str(p), 1, 1))])
    b, diags = parse_behavior(text, str(p), robot)
    if has_errors(diags):
        return Module(str(p), None, diagnostics=diags, robot=robot)
    res = check_tree(_tree([b], robot, text, str(p)), None, robot)
    for tpl in res.skills.values():
        tpl.extra["format"] = "fcp-xml"
        tpl.extra["fcp"] = {"description": b.description, "auto_head": b.auto_head}
    return Module(str(p), None, res.skills, diags + res.diagnostics, res.params, res.robot)


def lint_xml(path: str, params: Iterable[str] = ()) -> list[Diagnostic]:
    return load_behavior(path).diagnostics


@dataclass
class ImportedXML:
    text: str
    behaviors: list[Behavior]
    diagnostics: list[Diagnostic]

    @property
    def ok(self) -> bool:
        return not has_errors(self.diagnostics)


def xml_files(paths: Iterable[str | Path]) -> list[Path]:
    out: list[Path] = []
    for p in map(Path, paths):
        out.extend(sorted(q for q in p.glob("*.xml") if q.is_file()) if p.is_dir() else [p])
    return out


def import_behaviors(paths: Iterable[str | Path], robot_type: int = 0) -> ImportedXML:
    """Our language for behaviour files (a folder: every *.xml in it), one skill per file."""
    robot = load_robot("nao", robot_type)
    behaviors: list[Behavior] = []
    diags: list[Diagnostic] = []
    names: dict[str, str] = {}
    for f in xml_files(paths):
        try:
            text = f.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            why = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
            diags.append(error("X200", f"cannot read {f}: {why}", Span(str(f), 1, 1)))
            continue
        b, d = parse_behavior(text, str(f), robot)
        diags += d
        if has_errors(d):
            continue
        if b.name in names:
            diags.append(error("X209", f"two behaviours make the skill name {b.name}: {names[b.name]} and {f}",
                               Span(str(f), 1, 1), "rename one of the files"))
            continue
        names[b.name] = str(f)
        res = check_tree(_tree([b], robot, text, str(f)), None, robot)
        diags += res.diagnostics
        behaviors.append(b)
    if has_errors(diags):
        return ImportedXML("", behaviors, diags)
    return ImportedXML(write_skill(behaviors, robot), behaviors, diags)


def write_skill(behaviors: list[Behavior], robot: RobotProfile) -> str:
    out: list[str] = []
    if robot.type != 0:
        out += [f"ROBOT {robot.name} TYPE {robot.type}", ""]
    for b in behaviors:
        desc = f" description={quoteattr(b.description)}" if b.description else ""
        out += ["", ""] if out and out[-1] != "" else []
        out += [f"# FC Portugal behaviour {Path(b.path).name}:{desc} auto_head=\"{int(b.auto_head)}\"",
                f"SKILL {b.name}"]
        if b.loop:
            out.append("LOOP")
        for n, s in enumerate(b.slots, start=1):
            num = s.keyframe if s.keyframe is not None else n
            out += ["", f"KEYFRAME {num}{' LINEAR' if s.interp == 'linear' else ''}"]
            for i in range(0, len(s.moves), 6):
                line = "setTarget " + " ".join(f"{m.joint} {fmt_number(m.angle)}" for m in s.moves[i:i + 6])
                shipped = [f"{m.joint} {fmt_number(m.shipped)}" for m in s.moves[i:i + 6] if m.shipped is not None]
                if shipped:
                    line += f"  # FC Portugal: {', '.join(shipped)}, clamped to the limits"
                out.append(line)
            out.append(f"wait {fmt_number(s.delta)}")
    return "\n".join(out) + "\n"     # canonical as `skilldsl fmt` writes it (tested)


# ---------------------------------------------------------------------------------------------
# Our skills -> behaviours

@dataclass
class ExportedXML:
    files: dict[str, str]               # file name -> XML text
    diagnostics: list[Diagnostic]


def behavior_xml(compiled, robot: RobotProfile, description: str = "", span: Span | None = None,
                 diags: list[Diagnostic] | None = None) -> str:
    """One compiled skill as an FC Portugal behaviour (numbers at the given parameter values)."""
    diags = diags if diags is not None else []
    defaults = robot.default_pose()
    head_moves = any(abs(k.targets[j] - defaults[j]) > TOL for k in compiled.keyframes for j in ("hj1", "hj2"))
    attrs = f"description={quoteattr(description or compiled.name)} auto_head=\"{0 if head_moves else 1}\""
    if compiled.loop:
        attrs += " skilldsl_loop=\"1\""
    out = ["<?xml version=\"1.0\" encoding=\"utf-8\"?>",
           f"<!-- {compiled.name}: exported by skilldsl; angles in FC Portugal's sign convention -->",
           f"<behavior {attrs}>"]
    prev = None
    step_noted = scale_noted = False
    for k in compiled.keyframes:
        sattrs = f"delta=\"{fmt_number(k.wait)}\" skilldsl_keyframe=\"{k.index}\""
        if k.interp == "step":
            sattrs += " skilldsl_interp=\"step\""
            if not step_noted:
                diags.append(warning("X351", f"{compiled.name}: step keyframes (keyframe {k.index}, ...) become slots, "
                                             "which FC Portugal's agent ramps linearly over delta", span,
                                     "write KEYFRAME n LINEAR for the motion FC Portugal plays"))
                step_noted = True
        if k.scales and not scale_noted and any(abs(v - 1.0) > TOL for v in k.scales.values()):
            diags.append(warning("X352", f"{compiled.name}: setScale has no FC Portugal form: the gain scales are "
                                         "dropped", span))
            scale_noted = True
        if k.wait <= 0:
            diags.append(warning("X353", f"{compiled.name}: keyframe {k.index} has no wait: a slot of delta 0", span))
        out.append(f"  <slot {sattrs}>")
        for j in FCP_ORDER:
            if j not in k.targets:
                continue
            if prev is not None and abs(prev[j] - k.targets[j]) <= TOL:
                continue
            out.append(f"    <move id=\"{fcp_id(j)}\" angle=\"{fmt_number(to_fcp(j, k.targets[j]) + 0.0)}\"/>"
                       f"  <!-- {j} -->")
        out.append("  </slot>")
        prev = k.targets
    out.append("</behavior>")
    return "\n".join(out) + "\n"


def export_fcp(mod: Module, names: Iterable[str] | None = None, values=None) -> ExportedXML:
    """Each skill of a checked module as <skill>.xml (compiled at the defaults or `values`)."""
    diags: list[Diagnostic] = []
    files: dict[str, str] = {}
    for name, tpl in mod.skills.items():
        if names is not None and name not in names:
            continue
        c = tpl.compile(values)
        files[f"{name}.xml"] = behavior_xml(c, tpl.robot, f"{name} (from {Path(mod.path).name})", tpl.span, diags)
    return ExportedXML(files, diags)


def roundtrip_text(files: dict[str, str], robot_type: int = 0) -> str:
    """Re-import exported XML texts (for tests and self-checks)."""
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        for n, t in files.items():
            Path(d, n).write_text(t, encoding="utf-8")
        imp = import_behaviors([d], robot_type)
    return imp.text if imp.ok else ""


__all__ = ["FCP_ORDER", "FCP_NEGATED", "to_fcp", "from_fcp", "parse_behavior", "load_behavior", "lint_xml",
           "import_behaviors", "write_skill", "behavior_xml", "export_fcp", "ExportedXML", "ImportedXML",
           "roundtrip_text"]
