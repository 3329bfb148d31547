"""The one translator from lark's parse errors to a typed value.

lark reports a line it cannot parse as one of three exceptions with different attributes
(UnexpectedCharacters, UnexpectedToken, UnexpectedEOF). `parse_problem` turns any of them into
a `ParseProblem`; each front end (skill files, agent files, .skl files) turns that value into its
own located Diagnostic (E00x, G001, X00x) and never looks at lark's exceptions itself.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from lark import Lark
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken


@dataclass(frozen=True)
class ParseProblem:
    kind: str                   # "character" (no token starts here), "token" (not allowed here), "eof"
    offset: int                 # 0-based, in the parsed text: the character, the token; len(text) at "eof"
    column: int | None          # lark's 1-based column of it; None where lark gives none
    found: str                  # the character or the token's text ("" at the end)
    token_type: str | None      # the token's terminal; "$END" where the text ended
    expected: frozenset[str]    # the terminals the grammar allowed there

    @property
    def at_end(self) -> bool:
        """The text ended before the statement did."""
        return self.kind == "eof" or self.token_type == "$END"

    def expected_words(self, readable: Callable[[str], str], *, anonymous: bool = False) -> list[str]:
        """The expected terminals as words, sorted; lark's anonymous ones (`__...`) left out
        unless `anonymous`."""
        return sorted({readable(t) for t in self.expected if anonymous or not t.startswith("__")})


def parse_problem(exc: UnexpectedInput, text: str) -> ParseProblem:
    """What went wrong where, for a lark error raised while parsing `text`."""
    column = exc.column if isinstance(getattr(exc, "column", None), int) and exc.column >= 1 else None
    if isinstance(exc, UnexpectedCharacters):
        off = exc.pos_in_stream
        found = text[off] if 0 <= off < len(text) else ""
        return ParseProblem("character", off, column, found, None, frozenset(exc.allowed or ()))
    if isinstance(exc, UnexpectedEOF):
        return ParseProblem("eof", len(text), None, "", "$END", frozenset(exc.expected))
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        off = tok.start_pos if isinstance(tok.start_pos, int) else len(text)
        return ParseProblem("token", off, column, str(tok), tok.type, frozenset(exc.expected))
    raise TypeError(f"not a lark parse error: {type(exc).__name__}")   # lark raises only the above


def readable_terminal(term: str, lark: Lark, names: Mapping[str, str]) -> str:
    """How a grammar terminal reads in a message: `names[term]`, else a literal's text in quotes
    ("'end'"), else the terminal's name in lower case."""
    if term in names:
        return names[term]
    try:
        pat = lark.get_terminal(term).pattern
    except KeyError:
        return term
    if pat.type == "str":
        return f"'{pat.value}'"
    return term.lower()
