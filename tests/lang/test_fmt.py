"""The formatter: idempotent, comments kept, same IR as its input."""

from pathlib import Path

import pytest

from skilldsl.lang import load_text
from skilldsl.lang.fmt import format_text

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted((ROOT / "library" / "skills").glob("*.skill")) + sorted((ROOT / "examples").glob("*.skill"))

MESSY = """# header comment
param $a = 10 range 0 40 sigma 2
skill A   # trailing
loop
keyframe 1
settarget llj3 $a llj4 (-2*$a) end


# before wait
wait .08
keyframe 2 mirror 1
skill B mirror A
"""


def ir(text):
    mod = load_text(text)
    assert mod.ok, mod.diagnostics
    return {n: s.compile().to_json() for n, s in mod.skills.items()}


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_fmt_is_idempotent_and_keeps_the_ir(path):
    text = path.read_text()
    once = format_text(text)
    assert format_text(once) == once
    assert ir(once) == ir(text)


def test_fmt_canonicalises_and_keeps_comments():
    out = format_text(MESSY)
    assert "setTarget llj3 $a llj4 (-2 * $a)" in out
    assert "SKILL A  # trailing" in out
    assert "# header comment" in out and "# before wait" in out
    assert "PARAM $a = 10 RANGE 0 40 SIGMA 2" in out
    assert "wait 0.08" in out and "KEYFRAME 2 MIRROR 1" in out
    assert ir(out) == ir(MESSY)
    assert format_text(out) == out
