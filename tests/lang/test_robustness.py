"""Arbitrary text and mutations of valid files give diagnostics, never a traceback."""

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skilldsl.lang import load_text
from skilldsl.lang.fmt import format_text

ROOT = Path(__file__).resolve().parents[2]
SEEDS = [p.read_text() for p in sorted((ROOT / "library" / "skills").glob("*.skill"))]
ALPHABET = st.sampled_from(list("abcdefghijklmnopqrstuvwxyzLJ0123456789$#()+-*/. \n\t=_") +
                           ["SKILL ", "KEYFRAME ", "MIRROR ", "setTarget ", "wait ", "LOOP\n", "end", "reset ",
                            "PARAM ", "RANGE ", "increaseTarget ", "setScale ", "LINEAR", "llj3 ", "$x "])


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(ALPHABET, max_size=60).map("".join))
def test_arbitrary_text_gives_diagnostics_not_tracebacks(text):
    mod = load_text(text, "fuzz.skill")
    for d in mod.diagnostics:
        assert d.code and d.message
    if mod.ok:
        for s in mod.skills.values():
            s.compile()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(SEEDS), st.data())
def test_mutated_library_files_give_diagnostics(seed, data):
    text = seed
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text)))
        op = data.draw(st.sampled_from(["delete", "insert", "dup_line"]))
        if op == "delete":
            j = data.draw(st.integers(i, min(len(text), i + 12)))
            text = text[:i] + text[j:]
        elif op == "insert":
            text = text[:i] + data.draw(ALPHABET) + text[i:]
        else:
            lines = text.splitlines(keepends=True)
            if lines:
                k = data.draw(st.integers(0, len(lines) - 1))
                lines.insert(k, lines[k])
                text = "".join(lines)
    mod = load_text(text, "mut.skill")
    if mod.ok:
        for s in mod.skills.values():
            s.compile()
    format_text(text)
