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
from .ast import AgentDecl, AgentFile, Alias, EdgeStmt, Initial, Name, Require, Use, UseItem


@lru_cache(maxsize=1)
def _parser():
    from lark import Lark

    from ..resources import grammar_text
    return Lark(grammar_text("agent"), parser="lalr", propagate_positions=True, maybe_placeholders=False)


def _tok_span(path: str, lineno: int, tok) -> Span:
    return Span(path, lineno, tok.column, lineno, tok.end_column)


_TOKEN_WORDS = {"NAME": "a name", "STRING": 'a quoted "path"', "ARROW": "'->' or '<->'", "COMMA": "','",
                "EQUAL": "'='", "$END": "the end of the line", "FROM": "FROM", "ONLY_VIA": "ONLY_VIA",
                "WITH": "WITH", "ANYTIME": "ANYTIME", "AT_END": "AT_END"}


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
    if first and first[0].upper() not in {"AGENT", "USE", "INITIAL", "SKILL", "REQUIRE"} and "->" not in line:
        hint = ("a line is one of: AGENT name, USE \"files\" | names, INITIAL skill, "
                "SKILL name = template WITH \"params\", A -> B, C, A <-> B, REQUIRE X FROM Y, REQUIRE X ONLY_VIA Y")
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
        if stmt is not None:
            out.statements.append(stmt)
    return out


class _LineBuilder(Transformer):
    """One line's parse tree -> its statement (None for a blank line), spans in file coordinates."""

    def __init__(self, path: str, lineno: int, line: str):
        super().__init__()
        self.path, self.lineno = path, lineno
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

    def require_from(self, ch):
        return Require("from", self._name(ch[0]), ch[1], self.whole)

    def require_only_via(self, ch):
        return Require("only_via", self._name(ch[0]), (self._name(ch[1]),), self.whole)


__all__ = ["parse_agent_text"]
