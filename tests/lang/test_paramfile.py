"""Parameter files: TOML and UT tab form, later files override, located errors."""

from skilldsl.lang import load_file
from skilldsl.lang.paramfile import parse_ut, read_many, read_params, write_params_toml, write_params_ut


def test_ut_form_with_all_comment_styles(tmp_path):
    p = tmp_path / "p.txt"
    p.write_text("# hash\nhip1\t40.5\n// slashes\n/* block\n still block */ knee1 -80\nankle1   .5  # trailing\n")
    values, diags = read_params(p)
    assert diags == []
    assert values == {"hip1": 40.5, "knee1": -80.0, "ankle1": 0.5}


def test_ut_malformed_lines_are_located():
    values, diags = parse_ut("a\t1\nb\nc\tx1\n/* open", "f.txt")
    assert values == {"a": 1.0}
    assert [(d.code, d.span.line) for d in diags] == [("P001", 2), ("P003", 3), ("P004", 4)]


def test_toml_and_override_order(tmp_path):
    a, b = tmp_path / "a.toml", tmp_path / "b.txt"
    write_params_toml(a, {"x": 1.0, "y": 2.0})
    write_params_ut(b, {"y": 3.0})
    values, diags = read_many([a, b])
    assert diags == [] and values == {"x": 1.0, "y": 3.0}


def test_broken_toml_is_an_error_not_a_traceback(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("x = = 1\n")
    values, diags = read_params(p)
    assert values == {} and diags[0].code == "P010" and diags[0].span.line == 1


def test_unknown_names_warned_and_values_applied(tmp_path):
    skill = tmp_path / "a.skill"
    skill.write_text("PARAM $x = 1 RANGE 0 50\nSKILL A\nKEYFRAME 1\nsetTarget llj3 $x\nwait 1\n")
    pf = tmp_path / "p.toml"
    pf.write_text("[params]\nx = 30\nxx = 2\n")
    mod = load_file(skill, [pf])
    assert [d.code for d in mod.diagnostics] == ["P020"]
    assert mod.skills["A"].compile().keyframes[0].targets["llj3"] == 30
