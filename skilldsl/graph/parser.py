"""The agent language's parser: text -> plain dataclasses with source spans.

The grammar (grammar/agent.lark) describes one line; this module applies it line by line so a
syntax error on one line is reported (G001) and the other lines are still read. Nothing here
raises for a user's mistake: `parse_agent_text` returns an `AgentFile` whose `diagnostics`
list what went wrong.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

from ..diagnostics import Diagnostic, error
from ..span import Span


@dataclass(frozen=True)
class Name:
    text: str
    span: Span

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class AgentDecl:
    name: Name
    span: Span


@dataclass(frozen=True)
class UseItem:
    kind: str          # "path": a file or glob, relative to the agent file | "name": a library skill
    value: str
    span: Span


@dataclass(frozen=True)
class Use:
    items: tuple[UseItem, ...]
    span: Span


@dataclass(frozen=True)
class Initial:
    name: Name
    span: Span


@dataclass(frozen=True)
class Alias:
    """`SKILL name = template WITH "params"`, or `SKILL name WITH "params"` for a loaded skill."""
    name: Name
    template: Name | None
    params: str | None
    params_span: Span | None
    span: Span


@dataclass(frozen=True)
class EdgeStmt:
    src: Name
    both: bool                 # "<->"
    targets: tuple[Name, ...]
    anytime: bool
    span: Span


@dataclass(frozen=True)
class Require:
    kind: str                  # "from" | "only_via"
    skill: Name
    allowed: tuple[Name, ...]
    span: Span


Statement = AgentDecl | Use | Initial | Alias | EdgeStmt | Require


@dataclass
class AgentFile:
    path: str
    text: str
    statements: list = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @cached_property
    def lines(self) -> list[str]:
        return self.text.splitlines()      # once: a diagnostic per line must not split the text again

    def source_line(self, span: Span | None) -> str | None:
        if span is None:
            return None
        lines = self.lines
        return lines[span.line - 1] if 0 < span.line <= len(lines) else None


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
        if not tree.children:
            continue
        out.statements.append(_build(tree.children[0], path, lineno, line))
    return out


def _build(node, path: str, lineno: int, line: str):
    def span_of(tok) -> Span:
        return _tok_span(path, lineno, tok)

    def name(tok) -> Name:
        return Name(str(tok), span_of(tok))

    stripped = line.split("#", 1)[0].rstrip()
    first = len(line) - len(line.lstrip()) + 1
    whole = Span(path, lineno, first, lineno, len(stripped) + 1)
    kind = node.data
    ch = node.children
    if kind == "agent":
        return AgentDecl(name(ch[0]), whole)
    if kind == "use":
        items = []
        for it in ch:
            tok = it.children[0]
            if it.data == "use_path":
                items.append(UseItem("path", str(tok)[1:-1], span_of(tok)))
            else:
                items.append(UseItem("name", str(tok), span_of(tok)))
        return Use(tuple(items), whole)
    if kind == "initial":
        return Initial(name(ch[0]), whole)
    if kind == "alias":
        nm = name(ch[0])
        template = None
        params = params_span = None
        for tok in ch[1:]:
            if tok.type == "NAME":
                template = name(tok)
            else:
                params, params_span = str(tok)[1:-1], span_of(tok)
        return Alias(nm, template, params, params_span, whole)
    if kind == "edge":
        src = name(ch[0])
        both = str(ch[1]) == "<->"
        targets = tuple(name(t) for t in ch[2].children)
        anytime = False
        for opt in ch[3:]:
            anytime = opt.data == "anytime"
        return EdgeStmt(src, both, targets, anytime, whole)
    if kind == "require_from":
        return Require("from", name(ch[0]), tuple(name(t) for t in ch[1].children), whole)
    if kind == "require_only_via":
        return Require("only_via", name(ch[0]), (name(ch[1]),), whole)
    raise AssertionError(f"unhandled statement {kind}")  # pragma: no cover - grammar and builder agree
