"""Parse skill files (grammar/skill.lark) into a SkillFile syntax tree with spans.

Each line is parsed on its own, so one syntax error does not hide the next; the block
structure (file header, SKILL, KEYFRAME, statements) is then built from the items in order.
Returns diagnostics, never raises for a mistake in the text.
"""

from __future__ import annotations

import math
from functools import lru_cache

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedInput, VisitError

from ..diagnostics import Diagnostic, did_you_mean, error
from ..expr import BinOp, Neg, Num, Var
from ..larkerrors import parse_problem
from ..larkerrors import readable_terminal as _readable_terminal
from ..resources import grammar_text
from ..span import Span
from . import ast

KEYWORDS = ("SKILL", "KEYFRAME", "LOOP", "PARAM", "ROBOT", "reset", "setTarget", "increaseTarget",
            "setScale", "wait")
STATEMENTS = {"reset": "reset", "set_target": "setTarget", "increase_target": "increaseTarget",
              "set_scale": "setScale", "wait": "wait"}

_READABLE = {"NAME": "a name", "VAR": "a $parameter", "NUMBER": "a number", "INT": "a whole number",
             "_END": "'end'", "$END": "the end of the line"}


@lru_cache(maxsize=1)
def line_parser() -> Lark:
    """The parser of one line of a skill file (also used for .skl annotation comments)."""
    return Lark(grammar_text("skill"), parser="lalr", propagate_positions=True, maybe_placeholders=True)


def readable_terminal(term: str) -> str:
    """How a terminal of the skill grammar reads in a message ("a name", "'end'")."""
    return _readable_terminal(term, line_parser(), _READABLE)


MAX_DEPTH = 100    # levels of nesting in one line's parse tree (an expression): deeper is E005


def too_deep(tree, limit: int = MAX_DEPTH) -> bool:
    """True where a parse tree nests deeper than `limit` (measured without recursion), so that
    building, checking and evaluating its expression cannot exhaust Python's stack."""
    stack = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > limit:
            return True
        for c in getattr(node, "children", ()):
            if hasattr(c, "children"):
                stack.append((c, depth + 1))
    return False


def depth_error(code: str, file: str, lineno: int, text: str, col: int = 1) -> Diagnostic:
    return error(code, f"expression too deep: more than {MAX_DEPTH} levels of nesting", Span(file, lineno, col),
                 "split it with parameters, or write the value out", text)


class ExprBuilder(Transformer):
    """Expression trees from parse trees; subclasses give `_span(token_or_meta)`."""

    @staticmethod
    def _number(tok: Token) -> float:
        value = float(tok)
        if not math.isfinite(value):
            raise ValueError(f"the number {tok} is too large")
        return value

    @v_args(meta=True)
    def num(self, meta, children):
        return Num(self._span(meta), self._number(children[0]))

    @v_args(meta=True)
    def negnum(self, meta, children):
        return Num(self._span(meta), -self._number(children[0]))

    @v_args(meta=True)
    def var(self, meta, children):
        return Var(self._span(meta), str(children[0])[1:])

    @v_args(meta=True)
    def neg(self, meta, children):
        (x,) = children
        if isinstance(x, Num):
            return Num(self._span(meta), -x.value)
        return Neg(self._span(meta), x)

    def _bin(op):  # noqa: N805 - helper building methods
        @v_args(meta=True)
        def f(self, meta, children):
            return BinOp(self._span(meta), op, children[0], children[1])
        return f

    add, sub, mul, div = _bin("+"), _bin("-"), _bin("*"), _bin("/")


class LineBuilder(ExprBuilder):
    """Parse tree of one line -> (kind, payload) item with spans in file coordinates."""

    def __init__(self, file: str, line: int):
        super().__init__()
        self.file = file
        self.line = line

    def _span(self, tok_or_meta) -> Span:
        if isinstance(tok_or_meta, Token):
            return Span(self.file, self.line, tok_or_meta.column, self.line, tok_or_meta.end_column)
        m = tok_or_meta
        if getattr(m, "empty", True):
            return Span(self.file, self.line, 1)
        return Span(self.file, self.line, m.column, self.line, m.end_column)

    def _name(self, tok: Token) -> ast.Name:
        return ast.Name(str(tok), self._span(tok))

    # items
    def start(self, children):
        return children[0] if children else None

    @v_args(meta=True)
    def robot(self, meta, children):
        name, typ = children
        return ("robot", ast.RobotDecl(self._name(name), int(typ) if typ is not None else 0, self._span(meta)))

    @v_args(meta=True)
    def param(self, meta, children):
        var, default, *opts = children
        decl = ast.ParamDecl(ast.Name(str(var)[1:], self._span(var)), default, span=self._span(meta))
        for kind, value in opts:
            setattr(decl, kind, value)
        return ("param", decl)

    def range(self, children):
        return ("range", (children[0], children[1]))

    def sigma(self, children):
        return ("sigma", children[0])

    def unit(self, children):
        return ("unit", self._name(children[0]))

    @v_args(meta=True)
    def skill_head(self, meta, children):
        name, mirror, convention = children
        return ("skill", ast.SkillDecl(self._name(name), self._span(meta),
                                       self._name(mirror) if mirror is not None else None,
                                       convention=self._name(convention) if convention is not None else None))

    @v_args(meta=True)
    def loop(self, meta, children):
        return ("loop", self._span(meta))

    @v_args(meta=True)
    def keyframe_head(self, meta, children):
        num, *opts = children
        kf = ast.KeyframeDecl(int(num), self._span(meta))
        for kind, value in opts:
            if kind == "mirror":
                kf.mirror = value
            else:
                kf.interp = value
        return ("keyframe", kf)

    def kf_mirror(self, children):
        return ("mirror", (int(children[0]), self._span(children[0])))

    def kf_linear(self, children):
        return ("interp", "linear")

    def kf_step(self, children):
        return ("interp", "step")

    def pair(self, children):
        return (self._name(children[0]), children[1])

    @v_args(meta=True)
    def reset(self, meta, children):
        return ("stmt", ast.Statement("reset", self._span(meta), groups=[self._name(t) for t in children]))

    def _pairs(kind):  # noqa: N805
        @v_args(meta=True)
        def f(self, meta, children):
            return ("stmt", ast.Statement(kind, self._span(meta), pairs=list(children)))
        return f

    set_target = _pairs("setTarget")
    increase_target = _pairs("increaseTarget")
    set_scale = _pairs("setScale")

    @v_args(meta=True)
    def wait(self, meta, children):
        return ("stmt", ast.Statement("wait", self._span(meta), value=children[0]))


def syntax_error(exc: UnexpectedInput, file: str, lineno: int, text: str) -> Diagnostic:
    """The E001/E002/E003 diagnostic for a lark error on line `lineno` (its text `text`)."""
    p = parse_problem(exc, text)
    col = p.column or 1
    if p.kind == "character":
        ch = text[col - 1] if 0 < col <= len(text) else "?"
        return error("E001", f"unexpected character '{ch}'", Span(file, lineno, col, lineno, col + 1),
                     "names are letters, digits and '_'; parameters start with '$'; comments with '#'", text)
    if p.kind == "eof":
        exp = p.expected_words(readable_terminal, anonymous=True)
        end = len(text.rstrip()) + 1
        return error("E002", "this line ends too early", Span(file, lineno, end),
                     f"expected {', '.join(exp[:6])}", text)
    if p.at_end:
        col = len(text.split("#", 1)[0].rstrip()) + 1
    exp = p.expected_words(readable_terminal) or ["?"]
    first = text.split("#", 1)[0].split()
    if p.token_type == "NAME" and first and col == text.index(first[0]) + 1:
        hint = did_you_mean(p.found, KEYWORDS) or f"a line starts with one of: {', '.join(KEYWORDS)}"
        return error("E003", f"unknown statement '{p.found}'", Span(file, lineno, col, lineno, col + len(p.found)),
                     hint, text)
    width = len(p.found) if not p.at_end else 1
    what = "the line ends too early" if p.at_end else f"unexpected '{p.found}'"
    return error("E002", f"{what}: expected {', '.join(exp[:8])}",
                 Span(file, lineno, col, lineno, col + width), None, text)


def parse_text(text: str, file: str = "<text>") -> tuple[ast.SkillFile, list[Diagnostic]]:
    """The syntax tree of a skill file and the syntax/structure diagnostics found."""
    tree = ast.SkillFile(path=file, text=text)
    diags: list[Diagnostic] = []
    lark = line_parser()
    skill: ast.SkillDecl | None = None
    frame: ast.KeyframeDecl | None = None
    loop_in_frame = None   # (span, line) of a LOOP after the current keyframe's head
    for lineno, raw in enumerate(text.splitlines(), start=1):
        code, _, comment = raw.partition("#")
        comment = ("#" + comment) if _ else None
        item = None
        if code.strip():
            try:
                parsed = lark.parse(raw)
                if too_deep(parsed):
                    col = len(raw) - len(raw.lstrip()) + 1
                    diags.append(depth_error("E005", file, lineno, raw, col))
                    tree.lines.append(ast.Line(lineno, ("error", raw.rstrip()), None))
                    continue
                item = LineBuilder(file, lineno).transform(parsed)
            except UnexpectedInput as exc:
                diags.append(syntax_error(exc, file, lineno, raw))
                tree.lines.append(ast.Line(lineno, ("error", raw.rstrip()), None))
                continue
            except VisitError as exc:  # a number too large for a float, say
                diags.append(error("E004", f"cannot read this line: {exc.orig_exc}", Span(file, lineno, 1), None, raw))
                tree.lines.append(ast.Line(lineno, ("error", raw.rstrip()), None))
                continue
        tree.lines.append(ast.Line(lineno, item, comment.rstrip() if comment else None))
        if item is None:
            continue
        kind, node = item
        if kind == "robot":
            if skill is not None or tree.skills:
                diags.append(error("E010", "ROBOT belongs at the top of the file, before the first SKILL",
                                   node.span, "move this line above the first SKILL", raw))
            elif tree.robot is not None:
                diags.append(error("E011", "a second ROBOT line", node.span, "one ROBOT line per file", raw))
            else:
                tree.robot = node
        elif kind == "param":
            if skill is None:
                tree.params.append(node)
            elif frame is None:
                skill.params.append(node)
            else:
                diags.append(error("E012", "PARAM inside a keyframe", node.span,
                                   "declare parameters before the skill's first KEYFRAME (or at file level)", raw))
        elif kind == "skill":
            skill, frame, loop_in_frame = node, None, None
            tree.skills.append(node)
        elif kind == "loop":
            if skill is None:
                diags.append(error("E013", "LOOP outside a skill", node, "put LOOP under a SKILL line", raw))
            else:
                # LOOP is a property of the skill, accepted anywhere in it outside a keyframe's
                # statements; one followed by a statement of the same keyframe is E014 (below).
                skill.loop = skill.loop or node
                if frame is not None:
                    loop_in_frame = (node, raw)
        elif kind == "keyframe":
            if skill is None:
                diags.append(error("E015", "KEYFRAME outside a skill", node.span, "start a skill with SKILL <name>", raw))
                continue
            frame, loop_in_frame = node, None
            skill.keyframes.append(node)
        elif kind == "stmt":
            if frame is None:
                where = "outside a skill" if skill is None else "before the skill's first KEYFRAME"
                diags.append(error("E016", f"{node.kind} {where}", node.span,
                                   "statements belong to a keyframe: add a KEYFRAME <n> line above", raw))
                continue
            if loop_in_frame is not None:
                span, line = loop_in_frame
                diags.append(error("E014", "LOOP among a keyframe's statements", span,
                                   "LOOP belongs to the skill: put it under the SKILL line or after the "
                                   "keyframe's last statement", line))
                if skill.loop is span:
                    skill.loop = None
                loop_in_frame = None
            frame.statements.append(node)
    return tree, diags
