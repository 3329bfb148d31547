"""Reading UT Austin Villa's .skl files: text -> SklFile (a syntax tree of our language plus
the IK statements and parameter uses), every malformed statement a located diagnostic.

Grammar: grammar/skl.lark. The reader cuts the word stream into items (a statement from its
keyword to `end`, block words on their own) and parses each item on its own, so one typo is
reported where it is and the rest of the file is still read -- UT's own loader stops at the
first thing it cannot parse and keeps the prefix. skl.py checks and converts what it reads;
skl_writer.py writes .skl files.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache

from lark import Lark, Token, v_args
from lark.exceptions import UnexpectedInput, VisitError

from ..diagnostics import Diagnostic, did_you_mean, error, warning
from ..expr import BinOp, Expr, Neg, Num, Var, fmt_number
from ..larkerrors import parse_problem, readable_terminal
from ..lang import ast
from ..lang.parser import ExprBuilder, LineBuilder, depth_error, line_parser, syntax_error, too_deep
from ..resources import grammar_text
from ..span import Span


BLOCKS = {"STARTSKILL": 1, "ENDSKILL": 0, "STARTSTATE": 0, "ENDSTATE": 0, "STARTCURVE": 1, "ENDCURVE": 0,
          "REFLECTSKILL": 2}
STATEMENTS = ("settar", "inctar", "setscale", "reset", "wait", "setfoot", "stabilize", "controlpoint")
KEYWORDS = tuple(BLOCKS) + STATEMENTS
OURS = {"settar": "setTarget", "inctar": "increaseTarget", "setscale": "setScale", "reset": "reset", "wait": "wait"}
THEIRS = {v: k for k, v in OURS.items()}
IK = ("setfoot", "stabilize", "curve")
LEGS = ("LEG_LEFT", "LEG_RIGHT")
ANNOTATION = "@skilldsl"        # '# @skilldsl <our language>' in a .skl
IK_COMMENT = "@skl"             # '# @skl <.skl statement>' in a .skill
IK_PARAM = "@skl-param"         # '# @skl-param <name> <value>': a parameter only IK statements use
UT_CYCLE = 0.02                 # s: a state without wait lasts one cycle of UT's agent

_WORD = re.compile(r"#[^\n]*|[^\s#]+")
_READABLE = {"NAME": "a name", "VAR": "a $parameter", "NUMBER": "a number", "SIGNED_NUMBER": "a number",
             "SIGNED_VAR": "a $parameter", "_END": "'end'", "$END": "the end of the statement",
             "LPAR": "'('", "RPAR": "')'", "MINUS": "'-'", "PLUS": "'+'", "STAR": "'*'", "SLASH": "'/'"}


@lru_cache(maxsize=1)
def _lark() -> Lark:
    return Lark(grammar_text("skl"), parser="lalr", propagate_positions=True, maybe_placeholders=True)


# ---------------------------------------------------------------------------------------------
# Positions

class SklText:
    """Offsets <-> (line, column) of one file."""

    def __init__(self, text: str, file: str):
        self.text, self.file = text, file
        self.starts = [0] + [m.end() for m in re.finditer(r"\n", text)]
        self.lines = text.splitlines()

    def pos(self, offset: int) -> tuple[int, int]:
        i = bisect.bisect_right(self.starts, offset) - 1
        return i + 1, offset - self.starts[i] + 1

    def span(self, start: int, end: int | None = None) -> Span:
        line, col = self.pos(start)
        if end is None or end <= start:
            return Span(self.file, line, col)
        eline, ecol = self.pos(end)
        return Span(self.file, line, col, eline, ecol)

    def line(self, n: int) -> str:
        return self.lines[n - 1] if 0 < n <= len(self.lines) else ""


# ---------------------------------------------------------------------------------------------
# Items of the word stream

@dataclass
class _Chunk:
    start: int
    end: int
    args: int = 0          # words a block keyword still takes
    block: bool = False


def _is_keyword(word: str) -> bool:
    return word.upper() in BLOCKS or word.lower() in STATEMENTS


def _chunks(text: str) -> tuple[list[_Chunk], list[tuple[int, str]]]:
    """The items (offset ranges) and the comments (offset, text) of a .skl text."""
    items: list[_Chunk] = []
    comments: list[tuple[int, str]] = []
    cur: _Chunk | None = None

    def close():
        nonlocal cur
        if cur is not None:
            items.append(cur)
        cur = None

    for m in _WORD.finditer(text):
        w, s, e = m.group(), m.start(), m.end()
        if w.startswith("#"):
            comments.append((s, w.rstrip()))
            continue
        if cur is not None and cur.block and cur.args > 0 and not _is_keyword(w):
            cur.end, cur.args = e, cur.args - 1
            if cur.args == 0:
                close()
            continue
        if w.upper() in BLOCKS:
            close()
            cur = _Chunk(s, e, BLOCKS[w.upper()], True)
            if cur.args == 0:
                close()
        elif w.lower() in STATEMENTS:
            close()
            cur = _Chunk(s, e)
        elif w.lower() == "end":
            if cur is None:
                cur = _Chunk(s, e)
            cur.end = e
            close()
        elif cur is None or cur.block:
            close()
            cur = _Chunk(s, e)
        else:
            cur.end = e
    close()
    return items, comments


# ---------------------------------------------------------------------------------------------
# One item -> (kind, payload)

class SklBuilder(ExprBuilder):
    """Parse tree of one .skl statement -> (kind, payload, span) with spans in file coordinates."""

    def __init__(self, tx: SklText, base: int, chunk: str, diags: list):
        super().__init__()
        self.tx, self.base, self.chunk, self.diags = tx, base, chunk, diags

    def _span(self, x) -> Span:
        if isinstance(x, Token):
            return self.tx.span(self.base + x.start_pos, self.base + x.end_pos)
        if getattr(x, "empty", True):
            return self.tx.span(self.base)
        return self.tx.span(self.base + x.start_pos, self.base + x.end_pos)

    def _name(self, tok: Token) -> ast.Name:
        return ast.Name(str(tok), self._span(tok))

    @v_args(meta=True)
    def signed_var(self, meta, children):
        tok = str(children[0])
        v = Var(self._span(meta), tok[2:])
        return Neg(self._span(meta), v) if tok[0] == "-" else v

    def _bin(op):  # noqa: N805
        @v_args(meta=True)
        def f(self, meta, children):
            a, b = children
            if op in "+-" and a.span is not None and b.span is not None:
                self._check_glued_sign(a, b, op)
            return BinOp(self._span(meta), op, a, b)
        return f

    add, sub, mul, div = _bin("+"), _bin("-"), _bin("*"), _bin("/")

    def _check_glued_sign(self, a: Expr, b: Expr, op: str):
        # "5 -3": UT's reader takes "-3" for a value of its own; ours reads 5 - 3.
        lo = self.tx.starts[a.span.end_line - 1] + a.span.end_column - 1 - self.base
        hi = self.tx.starts[b.span.line - 1] + b.span.column - 1 - self.base
        between = self.chunk[lo:hi]
        if re.fullmatch(r"\s+[-+]", between):
            sp = self.tx.span(self.base + hi - 1, self.base + hi)
            a_start = self.tx.starts[a.span.line - 1] + a.span.column - 1 - self.base
            b_end = self.tx.starts[b.span.end_line - 1] + b.span.end_column - 1 - self.base
            whole = " ".join(self.chunk[a_start:b_end].split())
            self.diags.append(warning("X110", f"'{whole}' is read as {a} {op} {b}, one value", sp,
                                      "UT's loader may take it for a separate value; write 'a - b' or '(a) (-b)'",
                                      self.tx.line(sp.line)))

    def start(self, children):
        return children[0]

    def pair(self, children):
        return (self._name(children[0]), children[1])

    @v_args(meta=True)
    def skill_start(self, meta, c):
        return ("STARTSKILL", self._name(c[0]), self._span(meta))

    @v_args(meta=True)
    def skill_end(self, meta, c):
        return ("ENDSKILL", None, self._span(meta))

    @v_args(meta=True)
    def state_start(self, meta, c):
        return ("STARTSTATE", None, self._span(meta))

    @v_args(meta=True)
    def state_end(self, meta, c):
        return ("ENDSTATE", None, self._span(meta))

    @v_args(meta=True)
    def curve_start(self, meta, c):
        return ("STARTCURVE", self._name(c[0]), self._span(meta))

    @v_args(meta=True)
    def curve_end(self, meta, c):
        return ("ENDCURVE", None, self._span(meta))

    @v_args(meta=True)
    def reflect(self, meta, c):
        return ("REFLECTSKILL", (self._name(c[0]), self._name(c[1])), self._span(meta))

    def _pairs(kind):  # noqa: N805
        @v_args(meta=True)
        def f(self, meta, c):
            return ("stmt", ast.Statement(OURS[kind], self._span(meta), pairs=list(c)), self._span(meta))
        return f

    settar, inctar, setscale = _pairs("settar"), _pairs("inctar"), _pairs("setscale")

    @v_args(meta=True)
    def reset(self, meta, c):
        return ("stmt", ast.Statement("reset", self._span(meta), groups=[self._name(t) for t in c]), self._span(meta))

    @v_args(meta=True)
    def wait(self, meta, c):
        return ("stmt", ast.Statement("wait", self._span(meta), value=c[0]), self._span(meta))

    @v_args(meta=True)
    def setfoot(self, meta, c):
        return ("setfoot", (self._name(c[0]), list(c[1:])), self._span(meta))

    @v_args(meta=True)
    def stabilize(self, meta, c):
        return ("stabilize", (self._name(c[0]), list(c[1:])), self._span(meta))

    @v_args(meta=True)
    def controlpoint(self, meta, c):
        return ("controlpoint", list(c), self._span(meta))


def _readable(term: str) -> str:
    return readable_terminal(term, _lark(), _READABLE)


def _syntax_error(exc: UnexpectedInput, tx: SklText, base: int, chunk: str) -> Diagnostic:
    p = parse_problem(exc, chunk)
    if p.kind == "character":
        off = base + p.offset
        sp = tx.span(off, off + 1)
        return error("X001", f"unexpected character '{tx.text[off]}'", sp,
                     "names are letters, digits and '_'; parameters start with '$'; comments with '#'",
                     tx.line(sp.line))
    if p.at_end:
        exp = p.expected_words(_readable)
        off = base + len(chunk.rstrip())
        sp = tx.span(off - 1, off)
        word = chunk.split()[0] if chunk.split() else ""
        if "'end'" in exp:
            return error("X003", f"'{word}' is missing its closing 'end'", sp,
                         "close every statement with 'end'", tx.line(sp.line))
        return error("X002", f"'{word}' ends too early: expected {', '.join(exp[:8])}", sp, None, tx.line(sp.line))
    off = base + p.offset
    sp = tx.span(off, off + len(p.found))
    if p.offset == 0 or (p.token_type == "NAME" and not chunk[:p.offset].strip()):
        hint = did_you_mean(p.found, KEYWORDS) or f"a statement starts with one of: {', '.join(STATEMENTS)}"
        return error("X004", f"unknown statement '{p.found}'", sp, hint, tx.line(sp.line))
    exp = p.expected_words(_readable) or ["?"]
    hint = None
    if p.token_type == "NAME" and p.found.lower() == "end":
        hint = "keywords are case-sensitive: write 'end'"
    elif _is_keyword(p.found):
        hint = "the statement before it is missing its 'end'?"
    return error("X002", f"unexpected '{p.found}': expected {', '.join(exp[:8])}", sp, hint, tx.line(sp.line))


# ---------------------------------------------------------------------------------------------
# The file

@dataclass
class IKStatement:
    """setfoot / stabilize / a curve: parsed and kept, not simulated."""
    kind: str                          # "setfoot" | "stabilize" | "curve"
    leg: str
    values: list[Expr]                 # setfoot: x y z roll pitch yaw; stabilize: zmp_x zmp_y
    points: list[list[Expr]] = field(default_factory=list)    # curve control points
    span: Span | None = None
    keyframe: int = 0                  # the KEYFRAME number it belongs to

    def skl_lines(self) -> list[str]:
        def vals(vs):
            return " ".join(ut_value(v) for v in vs)
        if self.kind == "curve":
            return ([f"STARTCURVE {self.leg}"] + [f"controlpoint {vals(p)} end" for p in self.points]
                    + ["ENDCURVE"])
        return [f"{self.kind} {self.leg} {vals(self.values)} end"]

    def to_json(self, env: Mapping[str, float] | None = None) -> dict:
        def ev(vs):
            return [v.eval(env) if env is not None else str(v) for v in vs]
        d = {"kind": self.kind, "leg": self.leg, "keyframe": self.keyframe}
        if self.kind == "curve":
            d["points"] = [ev(p) for p in self.points]
        else:
            d["values"] = ev(self.values)
        return d


def ut_value(e: Expr) -> str:
    """An expression as a .skl value (compound ones in parentheses)."""
    if isinstance(e, Num):
        return fmt_number(e.value)
    if isinstance(e, Var):
        return f"${e.name}"
    if isinstance(e, Neg) and isinstance(e.operand, Var):
        return f"-${e.operand.name}"
    return f"({e})"


@dataclass
class SklFile:
    """A read .skl: our syntax tree (spans in the .skl), IK statements, what to write back."""
    tree: ast.SkillFile
    ik: dict[str, list[IKStatement]] = field(default_factory=dict)     # skill -> statements
    events: list[tuple] = field(default_factory=list)                  # for the .skill writer
    diagnostics: list[Diagnostic] = field(default_factory=list)
    annotated_params: dict[str, ast.ParamDecl] = field(default_factory=dict)
    param_comments: dict[str, str] = field(default_factory=dict)       # trailing comments of PARAM annotations
    vars_used: dict[str, Span] = field(default_factory=dict)           # $name -> first use
    var_uses: list[tuple[str, Span]] = field(default_factory=list)     # every use


def parse_skl(text: str, file: str = "<skl>") -> SklFile:
    """Read a .skl text; every problem is a located Diagnostic in `SklFile.diagnostics`."""
    tx = SklText(text, file)
    sf = SklFile(ast.SkillFile(path=file, text=text))
    tree, diags, events = sf.tree, sf.diagnostics, sf.events
    items, comments = _chunks(text)
    lark = _lark()

    def err(code, msg, span, hint=None):
        diags.append(error(code, msg, span, hint, tx.line(span.line) if span else None))

    # merge comments and items by offset
    stream: list[tuple[int, str, object]] = [(c.start, "item", c) for c in items]
    stream += [(off, "comment", txt) for off, txt in comments]
    stream.sort(key=lambda t: t[0])

    skill: ast.SkillDecl | None = None
    skill_open: Span | None = None
    state: ast.KeyframeDecl | None = None
    state_annotated = False
    pending_kf: tuple[str, ast.KeyframeDecl] | None = None    # a KEYFRAME annotation for the next state
    curve: IKStatement | None = None
    last_line = 0                                              # the line of the last item's end

    def end_state(span: Span | None, why: str | None):
        nonlocal state, state_annotated
        if state is None:
            return
        if why:
            err("X011", why, state.span, "close each state with ENDSTATE")
        if curve is not None:
            close_curve(None, "STARTCURVE without ENDCURVE")
        has_wait = any(st.kind == "wait" for st in state.statements)
        if not has_wait and not state_annotated:
            w = ast.Statement("wait", span or state.span, value=Num(span or state.span, UT_CYCLE))
            state.statements.append(w)
            events.append(("synth_wait", w))
        state, state_annotated = None, False

    def end_skill(span: Span | None, why: str | None):
        nonlocal skill, skill_open
        end_state(span, "state without ENDSTATE" if state is not None else None)
        if skill is not None and why:
            err("X010", why, skill_open, "close each skill with ENDSKILL")
        skill, skill_open = None, None

    def close_curve(span, why):
        nonlocal curve
        if curve is None:
            return
        if why:
            err("X012", why, curve.span, "close the curve with ENDCURVE")
        if not curve.points:
            err("X013", "a curve needs at least one controlpoint", curve.span)
        else:
            add_ik(curve)
        curve = None

    def add_ik(st: IKStatement):
        name = skill.name.text if skill is not None else ""
        st.keyframe = state.number if state is not None else 0
        sf.ik.setdefault(name, []).append(st)
        what = {"setfoot": "setfoot (foot placement by inverse kinematics)",
                "stabilize": "stabilize (ZMP balance control)", "curve": "STARTCURVE (a foot trajectory)"}[st.kind]
        diags.append(warning("X101", f"{what} is not simulated yet: kept for export, ignored by the simulator",
                             st.span, "the keyframe's joint targets are played without it",
                             tx.line(st.span.line)))
        events.append(("ik", st))

    def check_leg(name: ast.Name) -> str:
        if name.text not in LEGS:
            err("X014", f"unknown leg '{name.text}'", name.span, did_you_mean(name.text, LEGS) or "legs: LEG_LEFT, LEG_RIGHT")
        return name.text

    def annotation(off: int, body: str):
        """'# @skilldsl <our language>'."""
        nonlocal pending_kf, state_annotated
        line, col = tx.pos(off)
        start = tx.line(line).find(ANNOTATION, col - 1) + len(ANNOTATION) + 1
        raw = " " * start + body      # parsed where it stands, so that spans point into the .skl
        try:
            parsed = line_parser().parse(raw)
            if too_deep(parsed):
                diags.append(depth_error("E005", file, line, tx.line(line), col))
                return
            item = LineBuilder(file, line).transform(parsed)
        except UnexpectedInput as exc:
            d = syntax_error(exc, file, line, raw)
            diags.append(error("X020", f"in a {ANNOTATION} comment: {d.message}", d.span, d.hint, tx.line(line)))
            return
        except VisitError as exc:
            err("X020", f"in a {ANNOTATION} comment: cannot read it: {exc.orig_exc}", Span(file, line, col))
            return
        if item is None:
            return
        note = "#" + body.split("#", 1)[1].rstrip() if "#" in body else None    # its own trailing comment
        kind, node = item
        if kind == "robot":
            if tree.skills or skill is not None:
                err("X021", f"{ANNOTATION} ROBOT belongs at the top of the file", node.span)
            else:
                tree.robot = node
                events.append(("robot", node))
        elif kind == "param":
            if skill is None:
                tree.params.append(node)
            elif state is None and not skill.keyframes:
                skill.params.append(node)
            else:
                err("X021", f"{ANNOTATION} PARAM inside a state", node.span,
                    "put parameter annotations before the skill's first STARTSTATE")
                return
            sf.annotated_params[node.name.text] = node
            if note:
                sf.param_comments[node.name.text] = note
            events.append(("param", node, skill is not None))
        elif kind == "loop":
            if skill is None:
                err("X021", f"{ANNOTATION} LOOP outside a skill", node)
            else:
                skill.loop = node
                events.append(("loop", note))
        elif kind == "keyframe":
            if node.mirror is not None:
                err("X021", f"{ANNOTATION} KEYFRAME ... MIRROR is not read from a .skl", node.mirror[1],
                    "write the mirrored state's targets out")
            if state is not None and not state.statements and not state_annotated:
                state.number, state.interp, state_annotated = node.number, node.interp, True
                if note and events and events[-1][0] == "keyframe":
                    events.append(("comment", note, True))
            else:
                pending_kf = ("kf", node)
        else:
            err("X021", f"{ANNOTATION} {kind} is not read from a .skl comment", Span(file, line, col))

    for off, what, obj in stream:
        if what == "comment":
            line, _ = tx.pos(off)
            body = obj[1:].strip()
            if body.startswith(ANNOTATION + " ") or body == ANNOTATION:
                annotation(off, body[len(ANNOTATION):].strip())
                continue
            events.append(("comment", obj, line == last_line))
            continue
        chunk: _Chunk = obj
        raw = text[chunk.start:chunk.end]
        try:
            parsed = lark.parse(raw)
            if too_deep(parsed):
                line, col = tx.pos(chunk.start)
                diags.append(depth_error("E005", file, line, tx.line(line), col))
                last_line = tx.pos(chunk.end)[0]
                continue
            kind, payload, span = SklBuilder(tx, chunk.start, raw, diags).transform(parsed)
        except UnexpectedInput as exc:
            diags.append(_syntax_error(exc, tx, chunk.start, raw))
            last_line = tx.pos(chunk.end)[0]
            continue
        except VisitError as exc:
            sp = tx.span(chunk.start, chunk.end)
            err("X005", f"cannot read this statement: {exc.orig_exc}", sp)
            continue
        last_line = tx.pos(chunk.end)[0]
        if kind == "STARTSKILL":
            if skill is not None:
                end_skill(span, f"skill {skill.name.text} has no ENDSKILL before the next STARTSKILL")
            elif state is not None:
                end_state(span, None)
            skill = ast.SkillDecl(payload, span)
            skill_open = span
            tree.skills.append(skill)
            events.append(("skill", skill))
        elif kind == "ENDSKILL":
            if skill is None:
                err("X015", "ENDSKILL without STARTSKILL", span)
            else:
                if not skill.keyframes:
                    pass  # the checker reports a skill without keyframes
                end_skill(span, None)
        elif kind == "STARTSTATE":
            if skill is None:
                err("X016", "STARTSTATE outside a skill", span, "start a skill with STARTSKILL <name>")
                continue
            if state is not None:
                end_state(span, "state without ENDSTATE before the next STARTSTATE")
            state = ast.KeyframeDecl(len(skill.keyframes) + 1, span)
            state_annotated = False
            if pending_kf is not None:
                node = pending_kf[1]
                state.number, state.interp, state_annotated = node.number, node.interp, True
                pending_kf = None
            skill.keyframes.append(state)
            events.append(("keyframe", state))
        elif kind == "ENDSTATE":
            if state is None:
                err("X017", "ENDSTATE without STARTSTATE", span)
            else:
                end_state(span, None)
        elif kind == "REFLECTSKILL":
            src, dst = payload
            if skill is not None:
                end_skill(span, f"skill {skill.name.text} has no ENDSKILL before REFLECTSKILL")
            decl = ast.SkillDecl(dst, span, mirror=src, convention=ast.Name("ut", span))
            tree.skills.append(decl)
            events.append(("reflect", decl))
        elif kind == "STARTCURVE":
            if state is None:
                err("X018", "STARTCURVE outside a state", span, "curves belong inside STARTSTATE ... ENDSTATE")
                continue
            if curve is not None:
                close_curve(span, "STARTCURVE inside a curve")
            curve = IKStatement("curve", check_leg(payload), [], [], span)
        elif kind == "ENDCURVE":
            if curve is None:
                err("X019", "ENDCURVE without STARTCURVE", span)
            else:
                close_curve(span, None)
        elif kind == "controlpoint":
            if curve is None:
                err("X019", "controlpoint outside a curve", span, "write STARTCURVE <leg> before it")
            else:
                curve.points.append(payload)
                _note_vars(sf, payload)
        elif kind in ("setfoot", "stabilize"):
            leg, values = payload
            if state is None:
                err("X018", f"{kind} outside a state", span, "statements belong inside STARTSTATE ... ENDSTATE")
                continue
            _note_vars(sf, values)
            add_ik(IKStatement(kind, check_leg(leg), values, [], span))
        else:  # statement
            if state is None:
                where = "outside a skill" if skill is None else "outside a state"
                err("X018", f"{THEIRS[payload.kind]} {where}", span,
                    "statements belong inside STARTSTATE ... ENDSTATE")
                continue
            if curve is not None:
                err("X012", f"{THEIRS[payload.kind]} inside a curve", span, "close the curve with ENDCURVE first")
            if payload.kind == "wait" and isinstance(payload.value, Num) and payload.value.value == 0:
                diags.append(warning("X140", "wait 0: UT's agent ends the state on the next cycle", payload.value.span,
                                     f"read as wait {fmt_number(UT_CYCLE)} (one cycle)", tx.line(payload.value.span.line)))
                payload = ast.Statement("wait", payload.span, value=Num(payload.value.span, UT_CYCLE))
            state.statements.append(payload)
            _note_vars(sf, [v for _, v in payload.pairs] + ([payload.value] if payload.value is not None else []))
            events.append(("stmt", payload))
    if curve is not None:
        close_curve(None, "STARTCURVE without ENDCURVE")
    if skill is not None:
        end_skill(None, f"skill {skill.name.text} has no ENDSKILL")
    elif state is not None:
        end_state(None, "state without ENDSTATE")
    return sf


def _note_vars(sf: SklFile, exprs):
    for e in exprs:
        for v in e.vars():
            sf.vars_used.setdefault(v.name, v.span)
            sf.var_uses.append((v.name, v.span))


__all__ = ["parse_skl", "SklFile", "SklText", "IKStatement", "ut_value", "ANNOTATION", "IK_COMMENT", "IK_PARAM",
           "UT_CYCLE", "KEYWORDS", "STATEMENTS"]
