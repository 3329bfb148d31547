"""fmt keeps the alignment of trailing comments and stays idempotent."""

from skilldsl.lang import load_text
from skilldsl.lang.fmt import format_text


def cols(text, start):
    return [ln.index("#") for ln in text.splitlines() if ln.startswith(start) and "#" in ln]


def test_aligned_comments_stay_aligned():
    src = ("SKILL A\n"
           "PARAM $a = 1 RANGE 0 2        # first\n"
           "PARAM $bb = 1 RANGE (-2) 2    # second: the code gets shorter\n"
           "PARAM $c = 1                  # third\n"
           "KEYFRAME 1\n"
           "setTarget llj3 $a llj4 (-2*$a)              # the code gets longer\n"
           "setTarget rlj3 $bb                           # near the column above\n"
           "wait 0.1\n"
           "KEYFRAME 2\n"
           "setTarget llj5 $c                            # two keyframes down, same column\n"
           "wait 0.1\n")
    out = format_text(src)
    assert cols(out, "PARAM") == [30, 30, 30]
    assert len(set(cols(out, "setTarget"))) == 1 and cols(out, "setTarget")[0] >= 44
    assert format_text(out) == out
    mod_a, mod_b = load_text(src), load_text(out)
    assert mod_a.skills["A"].compile().to_json() == mod_b.skills["A"].compile().to_json()


def test_a_comment_two_spaces_after_its_code_stays_so():
    src = "SKILL A  # the skill\nLOOP  # again\nKEYFRAME 1\nsetTarget llj3 (1+2)  # three\nwait 0.1\n"
    out = format_text(src)
    assert out.splitlines()[:2] == ["SKILL A  # the skill", "LOOP  # again"]
    assert "setTarget llj3 (1 + 2)  # three" in out


def test_a_lone_padded_comment_is_aligned_with_nothing():
    src = "SKILL A\nKEYFRAME 1\nsetTarget llj3 10          # ten\nwait 0.1    # short\n"
    out = format_text(src)
    assert "setTarget llj3 10  # ten" in out and "wait 0.1  # short" in out


def test_aligned_comments_keep_their_column_when_the_code_fits():
    src = "SKILL A\n\nKEYFRAME 1\nsetTarget llj3 10          # ten\nwait 0.1                   # short\n"
    assert format_text(src) == src


def test_code_longer_than_the_column_pushes_the_whole_group():
    src = ("SKILL A\nKEYFRAME 1\n"
           "setTarget llj3 (1+2+3+4+5+6)  # one\n"
           "setTarget llj4 -3             # two\n"
           "wait 0.1\n")
    out = format_text(src)
    a, b = cols(out, "setTarget")
    assert a == b == len("setTarget llj3 (1 + 2 + 3 + 4 + 5 + 6)") + 2


def test_a_padded_comment_just_past_a_block_joins_it_and_formatting_twice_changes_nothing():
    # the last comment is 5 columns past the block (NEAR is 4), padded by 4: alone it goes two
    # spaces after its code, 3 columns past the block, where the next formatting finds it in the
    # block. It must join at once (found in library/skills/stop.skill).
    src = ("SKILL A\nPARAM $a = 1 RANGE 0 2 SIGMA 1    # one\n"
           "PARAM $b = 1 RANGE 0 2 SIGMA 1    # two\n"
           "PARAM $long_n = 1 RANGE 0 2 SIGMA 1    # three\n"
           "KEYFRAME 1\nsetTarget llj3 $a\nwait 0.1\n")
    out = format_text(src)
    assert format_text(out) == out
    a, b, c = cols(out, "PARAM")
    assert a == b == c == len("PARAM $long_n = 1 RANGE 0 2 SIGMA 1") + 2


def test_the_library_is_formatted():
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    for f in sorted((root / "library" / "skills").glob("*.skill")):
        text = f.read_text()
        assert format_text(text) == text, f"{f.name}: run skilldsl fmt {f.relative_to(root)}"
