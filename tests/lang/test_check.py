"""The checker: each diagnostic has a file that triggers it and the clean files do not."""

import pytest

from skilldsl.diagnostics import Severity
from skilldsl.lang import load_text

HEAD = "SKILL A\nKEYFRAME 1\n"


def diag(text, code):
    mod = load_text(text, "t.skill")
    hits = [d for d in mod.diagnostics if d.code == code]
    assert hits, f"expected {code}, got {[(d.code, d.message) for d in mod.diagnostics]}"
    return hits[0]


CASES = [
    ("ROBOT naoo\n" + HEAD + "wait 1\n", "E101", "nao"),
    ("ROBOT nao TYPE 7\n" + HEAD + "wait 1\n", "E102", None),
    (HEAD + "wait 1\nSKILL A\nKEYFRAME 1\nwait 1\n", "E110", None),
    (HEAD + "wait 1\nKEYFRAME 1\nwait 1\n", "E111", None),
    ("PARAM $x = 1\nPARAM $x = 2\n" + HEAD + "setTarget llj3 $x\nwait 1\n", "E112", None),
    (HEAD + "setTarget LHipPich 3\nwait 1\n", "E120", "LHipPitch"),
    (HEAD + "reset LEG_LFT end\nwait 1\n", "E121", "LEG_LEFT"),
    (HEAD + "wait 1\nKEYFRAME 2 MIRROR 5\n", "E122", None),
    (HEAD + "wait 1\nKEYFRAME 2 MIRROR 3\nKEYFRAME 3\nwait 1\n", "E123", None),
    (HEAD + "wait 1\nSKILL B MIRROR Aa\n", "E124", "'A'"),
    ("SKILL A MIRROR B\nSKILL B MIRROR A\n", "E125", None),
    ("SKILL A\n", "E127", None),
    (HEAD + "setTarget llj3 120\nwait 1\n", "E130", None),
    (HEAD + "wait -1\n", "E140", None),
    ("PARAM $t = 0\n" + HEAD + "wait (2 * $t)\n", "E140", None),
    (HEAD + "setTarget llj3 $nope\nwait 1\n", "E150", None),
    ("PARAM $x = 50 RANGE 0 10\n" + HEAD + "setTarget llj3 $x\nwait 1\n", "E152", None),
    ("PARAM $x = 5 RANGE 10 0\n" + HEAD + "setTarget llj3 $x\nwait 1\n", "E153", None),
    ("PARAM $x = 0\n" + HEAD + "setTarget llj3 (10 / $x)\nwait 1\n", "E160", None),
    (HEAD + "setScale llj3 -1\nwait 1\n", "E180", None),
]


@pytest.mark.parametrize("text,code,hint", CASES)
def test_errors(text, code, hint):
    d = diag(text, code)
    assert d.severity is Severity.ERROR
    assert d.span is not None and d.span.file == "t.skill"
    if hint:
        assert hint in (d.hint or "")


WARNINGS = [
    ("PARAM $x = 50 RANGE 0 120\n" + HEAD + "setTarget llj3 $x\nwait 1\n", "W131", "120"),
    (HEAD + "setTarget llj3 90\nincreaseTarget llj3 20\nwait 1\n", "W132", "110"),
    (HEAD + "setTarget llj3 1\n", "W141", None),
    ("PARAM $x = 1\n" + HEAD + "wait 1\n", "W151", None),
    (HEAD + "setTarget llj3 1 llj3 2\nwait 1\n", "W170", None),
]


@pytest.mark.parametrize("text,code,number", WARNINGS)
def test_warnings(text, code, number):
    d = diag(text, code)
    assert d.severity is Severity.WARNING
    if number:
        assert number in d.message


def test_clean_file_has_no_diagnostics():
    mod = load_text("PARAM $x = 20 RANGE 0 40\nSKILL A\nLOOP\nKEYFRAME 1\nsetTarget llj3 $x llj4 (-2 * $x)\nwait 0.1\n")
    assert mod.diagnostics == []


def test_param_file_values_satisfy_undeclared_parameters():
    mod = load_text(HEAD + "setTarget llj3 $x\nwait 1\n", values={"x": 12})
    assert mod.ok
    assert mod.skills["A"].compile().keyframes[0].targets["llj3"] == 12
    p = mod.params["x"]
    assert not p.declared and p.lo <= 12 <= p.hi


def test_no_eval_of_user_text(monkeypatch):
    import builtins

    def refuse(*a, **k):
        raise AssertionError("the front end called eval/exec")
    load_text(HEAD + "setTarget llj3 1\nwait 1\n").skills["A"].compile()   # imports done (they exec)
    for name in ("eval", "exec"):
        monkeypatch.setattr(builtins, name, refuse)
    mod = load_text(HEAD + "setTarget llj3 __import__('os')\nwait 1\n")
    assert [(d.code, d.span.line, d.span.column) for d in mod.diagnostics] == [("E002", 3, 16)]
    # names that mean something to Python are plain parameters here: evaluated by the tree walker
    mod = load_text("PARAM $__import__ = 7\n" + HEAD + "setTarget llj3 $__import__ * 2\nwait 1\n")
    assert mod.ok and mod.skills["A"].compile().keyframes[0].targets["llj3"] == 14.0
    assert diag(HEAD + "setTarget llj3 $__class__\nwait 1\n", "E150").span.column == 16
