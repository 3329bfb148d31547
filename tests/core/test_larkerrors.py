"""The one translator from lark errors: each of lark's three exceptions as a ParseProblem."""

import pytest
from lark import Lark
from lark.exceptions import UnexpectedInput

from skilldsl.larkerrors import ParseProblem, parse_problem, readable_terminal

G = Lark('start: "go" NAME ";"\nNAME: /[a-z]+/\n%ignore " "', parser="lalr")


def problem(text):
    with pytest.raises(UnexpectedInput) as exc:
        G.parse(text)
    return parse_problem(exc.value, text)


def test_character_token_and_end():
    p = problem("go ab?")
    assert (p.kind, p.offset, p.column, p.found, p.token_type, p.at_end) == ("character", 5, 6, "?", None, False)
    p = problem("go ab cd")
    assert (p.kind, p.offset, p.column, p.found, p.token_type, p.at_end) == ("token", 6, 7, "cd", "NAME", False)
    assert p.expected == {"SEMICOLON"}
    p = problem("go ab")
    assert p.at_end and p.token_type == "$END"


def test_expected_words():
    p = ParseProblem("token", 0, 1, "x", "NAME", frozenset({"NAME", "__ANON_0", "SEMICOLON"}))
    words = {"NAME": "a name"}
    assert p.expected_words(lambda t: readable_terminal(t, G, words)) == ["';'", "a name"]
    assert len(p.expected_words(lambda t: t, anonymous=True)) == 3


def test_only_lark_errors():
    with pytest.raises(TypeError):
        parse_problem(UnexpectedInput(), "")
