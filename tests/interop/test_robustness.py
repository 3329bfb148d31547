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
def test_mangled_skl_never_raises(ops):
    words = list(SKL_WORDS)
    for op, k, tok in ops:
        k %= len(words)
        if op == "del" and len(words) > 1:
            del words[k]
        elif op == "ins":
            words.insert(k, tok)
        else:
            words[k] = tok
    mod, sf = load_skl_text(" ".join(words), "m.skl", VALUES)
    assert all(d.span is None or d.span.line >= 1 for d in mod.diagnostics)
    if mod.ok:
        write_skill(sf, mod, VALUES)
        for s in mod.skills.values():
            s.compile()


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 10_000), st.sampled_from(list("<>/=\"' a1-.&;") + [""])),
                min_size=1, max_size=4))
def test_mangled_xml_never_raises(ops):
    text = list(XML)
    for k, ch in ops:
        k %= len(text)
        if ch:
            text.insert(k, ch)
        else:
            del text[k]
    b, diags = fcp.parse_behavior("".join(text), "m.xml", load_robot("nao", 0))
    assert all(d.span is not None for d in diags)
