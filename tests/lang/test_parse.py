"""The parser: the paper's example, located syntax errors, block structure."""

from pathlib import Path

import pytest

from skilldsl.lang import load_file, load_text
from skilldsl.lang.parser import parse_text

ROOT = Path(__file__).resolve().parents[2]

PAPER = """\
SKILL WALK_FRONT

KEYFRAME 1
reset ARM_LEFT ARM_RIGHT LEG_LEFT LEG_RIGHT end
setTarget JOINT1 $jointvalue1 JOINT2 $jointvalue2
setTarget JOINT3 4.3 JOINT4 52.5
wait 0.08

KEYFRAME 2
increaseTarget JOINT1 -2 JOINT2 7
setTarget JOINT3 $jointvalue3 JOINT4 (2 * $jointvalue3)
wait 0.08
"""


def codes(mod):
    return sorted(d.code for d in mod.diagnostics)


def test_paper_text_parses_as_written():
    tree, diags = parse_text(PAPER, "paper.skill")
    assert diags == []
    (skill,) = tree.skills
    assert skill.name.text == "WALK_FRONT"
    assert [k.number for k in skill.keyframes] == [1, 2]
    k1, k2 = skill.keyframes
    assert [s.kind for s in k1.statements] == ["reset", "setTarget", "setTarget", "wait"]
    assert [g.text for g in k1.statements[0].groups] == ["ARM_LEFT", "ARM_RIGHT", "LEG_LEFT", "LEG_RIGHT"]
    assert str(k2.statements[1].pairs[1][1]) == "2 * $jointvalue3"


def test_paper_example_with_real_joints_lints_clean():
    mod = load_file(ROOT / "examples" / "paper_walk.skill")
    assert mod.diagnostics == []
    assert len(mod.params) == 12


def test_syntax_errors_are_located_and_every_bad_line_reported():
    mod = load_text("SKILL A\nKEYFRAME 1\nsetTarget llj3 (4 *\nsetTarge llj3 4\nsetTarget llj3 @\nwait 0.1\n", "x.skill")
    by_line = {d.span.line: d for d in mod.diagnostics}
    assert by_line[3].code == "E002" and "expected" in by_line[3].message
    assert by_line[4].code == "E003" and "setTarget" in by_line[4].hint
    assert by_line[5].code == "E001" and by_line[5].span.column == 16
    assert all(d.source_line for d in mod.diagnostics)


@pytest.mark.parametrize("text,code", [
    ("LOOP\n", "E013"),
    ("KEYFRAME 1\n", "E015"),
    ("SKILL A\nwait 1\n", "E016"),
    ("SKILL A\nKEYFRAME 1\nPARAM $x = 1\nwait 1\n", "E012"),
    ("SKILL A\nKEYFRAME 1\nwait 1\nROBOT nao\n", "E010"),
])
def test_structure_errors(text, code):
    assert code in codes(load_text(text))


def test_keywords_case_insensitive_and_trailing_end():
    mod = load_text("skill A\nloop\nkeyframe 1\nsettarget llj3 10 end\nWAIT 0.1 end\n")
    assert mod.ok, mod.diagnostics
    c = mod.skills["A"].compile()
    assert c.loop and c.keyframes[0].targets["llj3"] == 10


def test_numbers_as_c_reads_them():
    mod = load_text("SKILL A\nKEYFRAME 1\nsetTarget llj3 .5 llj4 -5. llj5 1e1\nwait 2e-2\n")
    k = mod.skills["A"].compile().keyframes[0]
    assert (k.targets["llj3"], k.targets["llj4"], k.targets["llj5"], k.wait) == (0.5, -5.0, 10.0, 0.02)


def test_range_bounds_stand_side_by_side():
    mod = load_text("PARAM $x = -80 RANGE -120 -60\nPARAM $y = 2 RANGE (-2 * 3) +5\n"
                    "SKILL A\nKEYFRAME 1\nsetTarget llj4 $x llj3 $y\nwait 1\n")
    assert mod.ok, mod.diagnostics
    assert (mod.params["x"].lo, mod.params["x"].hi) == (-120, -60)
    assert (mod.params["y"].lo, mod.params["y"].hi) == (-6, 5)


def test_a_number_too_large_is_a_located_error():
    from skilldsl.lang.fmt import format_text
    text = "SKILL A\nKEYFRAME 1\nsetTarget llj3 1e999\nwait 1\n"
    (d,) = load_text(text).diagnostics
    assert d.code == "E004" and d.span.line == 3
    assert "1e999" in format_text(text)
