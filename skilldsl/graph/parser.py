"""The agent language's parser: text -> the dataclasses of graph/ast.py, with source spans.

The grammar (grammar/agent.lark) describes one line; this module applies it line by line so a
syntax error on one line is reported (G001) and the other lines are still read. Nothing here
raises for a user's mistake: `parse_agent_text` returns an `AgentFile` whose `diagnostics`
list what went wrong.
"""

from __future__ import annotations

from functools import lru_cache

from lark import Transformer

from ..diagnostics import Diagnostic, error
from ..span import Span
from .ast import AgentDecl, AgentFile, Alias, BehaviourStmt, EdgeStmt, FallStmt, Initial, Name, Require, Use, UseItem


@lru_cache(maxsize=1)
def _parser():
    from lark import Lark

    from ..resources import grammar_text
    return Lark(grammar_text("agent"), parser="lalr", propagate_positions=True, maybe_placeholders=False)


def _tok_span(path: str, lineno: int, tok) -> Span:
    return Span(path, lineno, tok.column, lineno, tok.end_column)


_TOKEN_WORDS = {"NAME": "a name", "STRING": 'a quoted "path"', "ARROW": "'->' or '<->'", "COMMA": "','",
                "EQUAL": "'='", "$END": "the end of the line", "FROM": "FROM", "ONLY_VIA": "ONLY_VIA",
                "WITH": "WITH", "ANYTIME": "ANYTIME", "AT_END": "AT_END", "FALL": "FALL"}


def _expected(names) -> str:
    words = sorted({_TOKEN_WORDS.get(n, n) for n in names})
    return ", ".join(words[:-1]) + (" or " if len(words) > 1 else "") + words[-1] if words else "something else"


def _syntax_error(path: str, lineno: int, line: str, exc) -> Diagnostic:
    from lark.exceptions import UnexpectedInput

    from ..larkerrors import parse_problem

    if not isinstance(exc, UnexpectedInput):  # pragma: no cover - lark raises only these for input errors
        col = len(line.rstrip()) + 1
        return error("G001", f"syntax error: {exc}", Span(path, lineno, col, lineno, col + 1), None, line)
    p = parse_problem(exc, line)
    col = p.column if p.column is not None else len(line.rstrip()) + 1
    hint = None
    if p.kind == "token":
        found = "the end of the line" if p.token_type == "$END" else f"'{p.found}'"
        msg = f"unexpected {found}; expected {_expected(p.expected)}"
        end = col + max(len(p.found), 1) if p.token_type != "$END" else col + 1
    elif p.kind == "character":
        msg = f"unexpected character '{line[col - 1] if col - 1 < len(line) else ''}'"
        if p.expected:
            msg += f"; expected {_expected(p.expected)}"
        end = col + 1
    else:
        msg = f"the line ends too early; expected {_expected(p.expected)}"
        end = col + 1
    first = line.split("#", 1)[0].split()
    if first and first[0].upper() == "ON":
        hint = "a fall rule reads: ON FALL FRONT|BACK|LEFT|RIGHT|ANY|FIRST -> GetUpSkill"
    elif first and first[0].upper() not in {"AGENT", "USE", "INITIAL", "SKILL", "REQUIRE", "BEHAVIOUR",
                                            "BEHAVIOR"} and "->" not in line:
        hint = ("a line is one of: AGENT name, USE \"files\" | names, INITIAL skill, "
                "SKILL name = template WITH \"params\", A -> B, C, A <-> B, REQUIRE X FROM Y, REQUIRE X ONLY_VIA Y, "
                "ON FALL FRONT -> GetUp_Front, BEHAVIOUR name WITH \"file\"")
    return error("G001", f"syntax error: {msg}", Span(path, lineno, col, lineno, end), hint, line)


def parse_agent_text(text: str, path: str = "<agent>") -> AgentFile:
    """Parse an agent file's text; syntax errors become G001 diagnostics, one per bad line."""
    from lark.exceptions import LarkError

    out = AgentFile(path=path, text=text)
    parser = _parser()
    for lineno, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0]
        if not body.strip():
            continue
        try:
            tree = parser.parse(line)
        except LarkError as exc:
            out.diagnostics.append(_syntax_error(path, lineno, line, exc))
            continue
        stmt = _LineBuilder(path, lineno, line).transform(tree)
        if isinstance(stmt, tuple):       # ON FALL ... <-> X: a fall rule goes one way
            stmt, arrow = stmt
            span = _tok_span(path, lineno, arrow)
            out.diagnostics.append(error("G001", "syntax error: a fall rule takes '->', not '<->'", span,
                                         "ON FALL FRONT -> GetUp_Front; what follows the get-up is an "
                                         "ordinary line such as GetUp_Front -> Stand", line))
            continue
        if stmt is not None:
            out.statements.append(stmt)
    return out


class _LineBuilder(Transformer):
    """One line's parse tree -> its statement (None for a blank line), spans in file coordinates."""

    def __init__(self, path: str, lineno: int, line: str):
        super().__init__()
        self.path, self.lineno = path, lineno
        self.line_text = line.split("#", 1)[0]
        stripped = line.split("#", 1)[0].rstrip()
        first = len(line) - len(line.lstrip()) + 1
        self.whole = Span(path, lineno, first, lineno, len(stripped) + 1)

    def _name(self, tok) -> Name:
        return Name(str(tok), _tok_span(self.path, self.lineno, tok))

    def start(self, ch):
        return ch[0] if ch else None

    def agent(self, ch):
        return AgentDecl(self._name(ch[0]), self.whole)

    def use_path(self, ch):
        return UseItem("path", str(ch[0])[1:-1], _tok_span(self.path, self.lineno, ch[0]))

    def use_name(self, ch):
        return UseItem("name", str(ch[0]), _tok_span(self.path, self.lineno, ch[0]))

    def use(self, ch):
        return Use(tuple(ch), self.whole)

    def initial(self, ch):
        return Initial(self._name(ch[0]), self.whole)

    def alias(self, ch):
        template = params = params_span = None
        for tok in ch[1:]:
            if tok.type == "NAME":
                template = self._name(tok)
            else:
                params, params_span = str(tok)[1:-1], _tok_span(self.path, self.lineno, tok)
        return Alias(self._name(ch[0]), template, params, params_span, self.whole)

    def names(self, ch):
        return tuple(self._name(t) for t in ch)

    def anytime(self, ch):
        return True

    def at_end(self, ch):
        return False

    def edge(self, ch):
        src, arrow, targets, *options = ch
        return EdgeStmt(self._name(src), str(arrow) == "<->", targets, options[-1] if options else False, self.whole)

    def fall(self, ch):
        direction, arrow, name = ch
        # lark keeps no position for a keyword literal: find it after FALL
        stmt = FallStmt(direction, self._keyword_span(direction) or self.whole, self._name(name), self.whole)
        return (stmt, arrow) if str(arrow) == "<->" else stmt

    def fall_front(self, ch):
        return "front"

    def fall_back(self, ch):
        return "back"

    def fall_left(self, ch):
        return "left"

    def fall_right(self, ch):
        return "right"

    def fall_any(self, ch):
        return "any"

    def fall_first(self, ch):
        return "first"

    def _keyword_span(self, direction: str) -> Span | None:
        import re
        m = re.search(rf"\bFALL\s+({direction})\b", self.line_text, re.IGNORECASE)
        return Span(self.path, self.lineno, m.start(1) + 1, self.lineno, m.end(1) + 1) if m else None

    def behaviour(self, ch):
        path = span = None
        if len(ch) > 1:
            path, span = str(ch[1])[1:-1], _tok_span(self.path, self.lineno, ch[1])
        return BehaviourStmt(self._name(ch[0]), path, span, self.whole)

    def require_from(self, ch):
        return Require("from", self._name(ch[0]), ch[1], self.whole)

    def require_only_via(self, ch):
        return Require("only_via", self._name(ch[0]), (self._name(ch[1]),), self.whole)


__all__ = ["parse_agent_text"]
