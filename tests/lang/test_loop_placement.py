"""LOOP is a property of the skill: accepted anywhere in it outside a keyframe's statements."""

import pytest

from skilldsl.lang import load_text

WALK = """\
PARAM $h = 30 RANGE 10 50
SKILL W
{under}
KEYFRAME 1
setTarget llj3 $h llj4 (-2 * $h) llj5 $h
wait 0.08
{between}
KEYFRAME 2
setTarget rlj3 $h rlj4 (-2 * $h) rlj5 $h
wait 0.08

KEYFRAME 3 MIRROR 1
{after_bodyless}
KEYFRAME 4 MIRROR 2
{last}
"""


@pytest.mark.parametrize("slot", ["under", "between", "after_bodyless", "last"])
def test_loop_outside_statements_is_accepted(slot):
    text = WALK.format(**{k: ("LOOP" if k == slot else "") for k in ("under", "between", "after_bodyless", "last")})
    mod = load_text(text, "w.skill")
    assert mod.diagnostics == [], [(d.code, d.message) for d in mod.diagnostics]
    assert mod.skills["W"].compile().loop


def test_loop_as_the_last_line_after_a_bodyless_mirror_keyframe():
    mod = load_text("SKILL W\nKEYFRAME 1\nsetTarget llj3 10\nwait 0.08\nKEYFRAME 2 MIRROR 1\nLOOP  # again\n")
    assert mod.ok and mod.skills["W"].compile().loop


def test_without_loop_the_skill_is_one_shot():
    mod = load_text(WALK.format(under="", between="", after_bodyless="", last=""))
    assert mod.ok and not mod.skills["W"].compile().loop


@pytest.mark.parametrize("text,line", [
    ("SKILL W\nKEYFRAME 1\nsetTarget llj3 10\nLOOP\nwait 0.08\n", 4),
    ("SKILL W\nKEYFRAME 1\nLOOP\nsetTarget llj3 10\nwait 0.08\n", 3),
])
def test_loop_among_a_keyframes_statements_is_e014(text, line):
    mod = load_text(text, "w.skill")
    (d,) = [d for d in mod.diagnostics if d.code == "E014"]
    assert d.span.line == line and d.source_line.strip() == "LOOP"
    assert not mod.skills["W"].compile().loop


def test_loop_belongs_to_its_own_skill():
    mod = load_text("SKILL A\nKEYFRAME 1\nwait 0.1\nLOOP\nSKILL B\nKEYFRAME 1\nwait 0.1\n")
    assert mod.ok
    assert mod.skills["A"].compile().loop and not mod.skills["B"].compile().loop
