"""Mangled .skl and XML input gives diagnostics, never an exception."""

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from skilldsl.interop import fcp
from skilldsl.interop.skl import load_skl_text, write_skill
from skilldsl.robot import load_robot

FIX = Path(__file__).parent / "fixtures"
SKL_WORDS = (FIX / "kick_ut.skl").read_text().split(" ")
XML = (FIX / "fcp" / "Wave_Right.xml").read_text()
VALUES = {"kick_shift": 8, "kick_back": -20, "kick_wait": 0.12, "kick_pitch": 5}
TOKENS = ["STARTSKILL", "ENDSKILL", "STARTSTATE", "ENDSTATE", "STARTCURVE", "ENDCURVE", "REFLECTSKILL", "end",
          "settar", "inctar", "controlpoint", "(", ")", "$", "#", "\n", "1e999", "/0", "-", "EFF_LL3", "LEG_LEFT",
          "# @skilldsl KEYFRAME 3 LINEAR\n", "# @skilldsl PARAM $q = 1 RANGE 2 1\n", "# @skilldsl LOOP\n",
          "# @skilldsl ROBOT nao TYPE 9\n", "# @skilldsl SKILL X\n", "\u00e9"]

edits = st.lists(st.tuples(st.sampled_from(["del", "ins", "set"]), st.integers(0, 10_000), st.sampled_from(TOKENS)),
                 min_size=1, max_size=5)


@settings(max_examples=100, deadline=None)
@given(edits)
def test_mangled_skl_never_raises(well_formed, ops):
    words = list(SKL_WORDS)
    for op, k, tok in ops:
        k %= len(words)
        if op == "del" and len(words) > 1:
            del words[k]
        elif op == "ins":
            words.insert(k, tok)
        else:
            words[k] = tok
    text = " ".join(words)
    mod, sf = load_skl_text(text, "m.skl", VALUES)
    well_formed(mod.diagnostics, text, "m.skl", "EPWX")
    assert mod.ok == (not any(d.is_error for d in mod.diagnostics))
    if mod.ok:
        write_skill(sf, mod, VALUES)
        for s in mod.skills.values():
            s.compile()


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 10_000), st.sampled_from(list("<>/=\"' a1-.&;") + [""])),
                min_size=1, max_size=4))
def test_mangled_xml_never_raises(well_formed, ops):
    text = list(XML)
    for k, ch in ops:
        k %= len(text)
        if ch:
            text.insert(k, ch)
        else:
            del text[k]
    src = "".join(text)
    b, diags = fcp.parse_behavior(src, "m.xml", load_robot("nao", 0))
    assert all(d.span is not None for d in diags)
    well_formed(diags, src, "m.xml", "EPWX")


OURS = [(FIX / n).read_text().splitlines() for n in ("every_statement.skill", "linear_wave.skill")]
OUR_LINES = ["KEYFRAME 9 MIRROR 1", "KEYFRAME 8 LINEAR", "LOOP", "reset HEAD end", "setTarget hj1 30",
             "increaseTarget llj3 -7", "setScale llj3 2", "wait 0.1", "SKILL Z MIRROR Sway_L", "SKILL Y MIRROR Wave_L",
             "SKILL X MIRROR Sway_L CONVENTION ut", "# @skl setfoot LEG_LEFT 1 2 3 4 5 6 end", "# @skl-param q 3",
             "# a comment", "", "PARAM $n = -5 RANGE -10 (-1)", "setTarget llj2 $n"]


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 1), st.lists(st.tuples(st.booleans(), st.integers(0, 10_000), st.sampled_from(OUR_LINES)),
                                   min_size=1, max_size=3))
def test_exports_of_valid_skills_read_back(which, ops):
    from skilldsl.interop.skl_writer import export_skl
    from skilldsl.lang import load_text
    lines = list(OURS[which])
    for insert, k, line in ops:
        k %= len(lines) + 1
        if insert:
            lines.insert(k, line)
        elif lines:
            del lines[min(k, len(lines) - 1)]
    mod = load_text("\n".join(lines) + "\n", "m.skill")
    if not mod.ok:
        return
    out = export_skl(mod)
    assert not [d for d in out.diagnostics if d.code == "X301"], [d.message for d in out.diagnostics]
    back, sf = load_skl_text(out.text, "m.skl", out.values)
    assert back.ok
    assert load_text(write_skill(sf, back, out.values)).ok
    fcp.export_fcp(mod)
