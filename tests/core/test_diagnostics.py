"""Diagnostics as the user sees them: golden renderings (location, caret, window, hint), JSON,
ordering and the per-file cap."""

import json

from skilldsl.diagnostics import (Severity, cap_per_file, did_you_mean, error, has_errors, render_all,
                                  source_window, warning)
from skilldsl.lang import load_text
from skilldsl.span import Span


def test_golden_from_the_checker():
    mod = load_text("SKILL A\nKEYFRAME 1\nsetTarget llj3 $missing + 1\nwait 1\n", "a.skill")
    d = next(d for d in mod.diagnostics if d.code == "E150")
    assert d.render() == (
        "a.skill:3:16: error[E150]: parameter $missing is not declared\n"
        "   |\n"
        " 3 | setTarget llj3 $missing + 1\n"
        "   |                ^^^^^^^^\n"
        "  = hint: declare it: PARAM $missing = <default> [RANGE lo hi], or give it in a parameter file")


def test_golden_parse_error_caret_under_the_token():
    mod = load_text("SKILL A\nKEYFRAME 1\nsetTarget llj3 __import__('os')\nwait 1\n", "b.skill")
    assert mod.diagnostics[0].render() == (
        "b.skill:3:16: error[E002]: unexpected '__import__': expected '(', '+', '-', a $parameter, a number\n"
        "   |\n"
        " 3 | setTarget llj3 __import__('os')\n"
        "   |                ^^^^^^^^^^")


def test_golden_long_line_is_windowed_around_the_caret():
    line = "x" * 150 + " BAD " + "y" * 150
    d = error("E120", "unknown joint", Span("f.skill", 7, 152, 7, 155), "did you mean 'A'?", line)
    shown = "..." + "x" * 29 + " BAD " + "y" * 60 + "..."
    assert len(shown) == 100
    assert d.render() == (
        "f.skill:7:152: error[E120]: unknown joint\n"
        "   |\n"
        f" 7 | {shown}\n"
        f"   | {' ' * 33}^^^\n"
        "  = hint: did you mean 'A'?")
    assert source_window(line, 152, 3) == (shown, 34, 3)


def test_golden_tabs_and_wide_line_numbers_and_no_span():
    d = warning("W131", "w", Span("f.skill", 12, 3), None, "\tab cd")
    assert d.render() == "f.skill:12:3: warning[W131]: w\n    |\n 12 |  ab cd\n    |   ^"
    assert error("G104", "no INITIAL", hint="add INITIAL <skill>").render() == \
        "error[G104]: no INITIAL\n  = hint: add INITIAL <skill>"


def test_color_only_on_the_severity():
    d = error("E001", "m", Span("f", 1, 1))
    assert d.render(color=True) == "f:1:1: \x1b[1;31merror\x1b[0m[E001]: m"
    assert "\x1b" not in d.render()


def test_caret_never_runs_past_the_line():
    assert source_window("abc", 3, 10) == ("abc", 3, 2)     # up to one column past the end
    assert source_window("abc", 1, 0) == ("abc", 1, 1)      # at least one caret


def test_render_all_sorts_caps_and_counts():
    ds = [error("E002", "b", Span("f", 2, 1)), error("E001", "a", Span("f", 1, 1)),
          warning("W131", "c", Span("f", 3, 1)), error("E003", "other file", Span("g", 9, 1))]
    assert render_all(ds, limit=2) == ("f:1:1: error[E001]: a\n\nf:2:1: error[E002]: b\n\n"
                                       "g:9:1: error[E003]: other file\n\n"
                                       "f: note: 1 more diagnostic(s) not shown (the first 2 are)")
    kept, left = cap_per_file(ds, 2)
    assert [d.code for d in kept] == ["E001", "E002", "E003"] and left == {"f": 1}
    out = json.loads(render_all(ds, fmt="json", limit=2))
    assert (out["errors"], out["warnings"], out["omitted"]) == (3, 1, 1)
    assert out["diagnostics"][0] == {"severity": "error", "code": "E001", "message": "a", "file": "f",
                                     "line": 1, "column": 1, "end_line": 1, "end_column": 1}


def test_helpers():
    assert error("E001", "m").severity is Severity.ERROR and error("E001", "m").is_error
    assert not warning("W131", "m").is_error
    assert has_errors([warning("W131", "m"), error("E001", "m")]) and not has_errors([warning("W131", "m")])
    assert did_you_mean("lhipPich", ["LHipPitch", "RHipPitch", "HeadYaw"]) == "did you mean 'LHipPitch' or 'RHipPitch'?"
    assert did_you_mean("zzz", ["LHipPitch"]) is None
    assert warning("W1", "m", hint="h").to_json() == {"severity": "warning", "code": "W1", "message": "m", "hint": "h"}
