"""Reading UT Austin Villa .skl files: semantics, parameters, IK statements, located errors."""

import pytest

from skilldsl.diagnostics import Severity
from skilldsl.interop.skl import load_skl, load_skl_text, skl_to_skill
from skilldsl.interop.skl_reader import parse_skl
from skilldsl.robot import load_robot


@pytest.fixture
def kick(fixtures):
    return load_skl(fixtures / "kick_ut.skl", [fixtures / "kick_ut_params.txt"])


def codes(diags, severity=None):
    return [d.code for d in diags if severity is None or d.severity is severity]


def test_fixture_reads_cleanly(kick):
    assert kick.ok, [d.render() for d in kick.errors]
    assert set(kick.skills) == {"KICK_LEFT_LEG", "KICK_RIGHT_LEG"}


def test_statement_semantics(kick):
    robot = load_robot("nao", 0)
    d = robot.default_pose()
    k = kick.skills["KICK_LEFT_LEG"].compile().keyframes
    assert [f.index for f in k] == [1, 2, 3, 4]
    # state 1: reset, settar over two lines, parameters (kick_shift = 8)
    assert k[0].targets["laj1"] == -90 and k[0].targets["llj2"] == -8 and k[0].targets["rlj6"] == 8
    assert k[0].targets["llj3"] == d["llj3"] and k[0].wait == pytest.approx(0.3)
    # state 2: expressions, inctar from the previous target, setscale, a $wait
    assert k[1].targets["llj4"] == pytest.approx(2 * -20 - 30)
    assert k[1].targets["llj5"] == pytest.approx(0.5)
    assert k[1].targets["rlj3"] == pytest.approx(d["rlj3"] - 2)
    assert k[1].targets["rlj5"] == pytest.approx(d["rlj5"] + 0.1)
    assert k[1].scales == {"llj3": 1.5, "llj4": 2.0}
    assert k[1].wait == pytest.approx(0.12)
    # state 3: scales last until the skill ends; wait ((w) / 2)
    assert k[2].scales == {"llj3": 1.5, "llj4": 2.0}
    assert k[2].targets["llj3"] == pytest.approx(60) and k[2].wait == pytest.approx(0.06)
    # state 4 has no wait: UT's agent ends it on the next cycle
    assert k[3].wait == pytest.approx(0.02) and k[3].targets["hj1"] == 20


def test_reflectskill_uses_ut_convention(kick):
    left = kick.skills["KICK_LEFT_LEG"].compile().keyframes
    right = kick.skills["KICK_RIGHT_LEG"].compile().keyframes
    assert right[3].targets["hj1"] == left[3].targets["hj1"] == 20      # neck yaw kept
    assert right[0].targets["rlj2"] == -left[0].targets["llj2"]          # LL2 negated
    assert right[1].targets["rlj4"] == left[1].targets["llj4"]           # pitch kept
    assert right[0].targets["raj2"] == -left[0].targets["laj2"]
    assert right[1].scales == {"rlj3": 1.5, "rlj4": 2.0}


def test_later_parameter_files_override(fixtures):
    mod = load_skl(fixtures / "kick_ut.skl", [fixtures / "kick_ut_params.txt", fixtures / "kick_ut_override.txt"])
    assert mod.ok
    assert mod.skills["KICK_LEFT_LEG"].compile().keyframes[1].targets["llj3"] == -15


def test_ik_statements_kept_and_warned(kick):
    ik = kick.skills["KICK_LEFT_LEG"].extra["ik"]
    assert [(s.kind, s.leg, s.keyframe) for s in ik] == [("stabilize", "LEG_RIGHT", 2), ("setfoot", "LEG_LEFT", 3),
                                                         ("curve", "LEG_LEFT", 3)]
    assert len(ik[2].points) == 2
    assert ik[1].to_json({"kick_pitch": 5})["values"] == [0.12, 0.055, -0.18, 0, -5, 0]
    warn = [d for d in kick.diagnostics if d.code == "X101"]
    assert [d.span.line for d in warn] == [20, 25, 26]
    assert all("not simulated yet" in d.message for d in warn)


def test_undefined_parameter_is_a_located_error(fixtures):
    mod = load_skl(fixtures / "kick_ut.skl")
    missing = [d for d in mod.diagnostics if d.code == "X030"]
    assert {d.message.split("$")[1] for d in missing} == {"kick_shift", "kick_back", "kick_wait", "kick_pitch"}
    first = next(d for d in missing if "kick_shift" in d.message)
    assert (first.span.line, first.span.column) == (11, 18)
    assert "E150" not in codes(mod.diagnostics)      # not reported twice


BAD = """\
STARTSKILL Bad
STARTSTATE
settar EFF_LL3 20 EFF_LL4 end
settar EFF_LL9 20 end
setar EFF_LL3 10 end
inctar EFF_RL3 5
wait 0.1 end
reset LEG_LEFT LEG_MIDDLE end
settar EFF_LL3 % end
setscale EFF_LL3 -1 end
setfoot LEG_UP 1 2 3 4 5 6 end
setfoot LEG_LEFT 1 2 3 end
ENDSTATE
STARTSTATE
wait 0.1 end
controlpoint 1 2 3 4 5 6 end
ENDSKILL
ENDSTATE
REFLECTSKILL Bad
REFLECTSKILL Nope Bad2
STARTSKILL
"""


def test_every_malformed_line_is_reported():
    mod, _ = load_skl_text(BAD, "bad.skl", {})
    errs = {d.span.line: d.code for d in mod.errors}
    assert errs == {3: "X002", 4: "E120", 5: "X004", 6: "X003", 8: "E121", 9: "X001", 10: "E180",
                    11: "X014", 12: "X002", 14: "X011", 16: "X019", 18: "X017", 19: "X002", 20: "E124", 21: "X002"}
    by_line = {d.span.line: d for d in mod.errors}
    assert "settar" in by_line[5].hint                    # did you mean
    assert "EFF_LL6" in by_line[4].hint
    assert by_line[6].span.column == 16                   # at the last word of the statement
    assert all(d.source_line for d in mod.errors)         # each with its source line for the caret


def test_statements_after_an_error_are_still_read():
    text = "STARTSKILL A\nSTARTSTATE\nsettar EFF_LL3 oops end\nsettar EFF_LL4 -40 end\nwait 0.1 end\nENDSTATE\nENDSKILL\n"
    sf = parse_skl(text, "a.skl")
    assert [d.code for d in sf.diagnostics] == ["X002"]
    (st,) = sf.tree.skills[0].keyframes[0].statements[:1]
    assert st.pairs[0][0].text == "EFF_LL4"


def test_structure_errors():
    mod, _ = load_skl_text("STARTSKILL A\nSTARTSTATE\nwait 1 end\nSTARTSKILL B\nsettar EFF_LL3 1 end\n", "s.skl", {})
    msgs = [(d.span.line, d.code) for d in mod.errors]
    assert (2, "X011") in msgs and (1, "X010") in msgs and (5, "X018") in msgs and (4, "X010") in msgs


def test_glued_sign_warns():
    mod, _ = load_skl_text("STARTSKILL A\nSTARTSTATE\nsettar EFF_LL3 5 -3 end\nwait 1 end\nENDSTATE\nENDSKILL\n", "g.skl", {})
    (w,) = [d for d in mod.diagnostics if d.code == "X110"]
    assert w.severity is Severity.WARNING and (w.span.line, w.span.column) == (3, 18)
    assert mod.skills["A"].compile().keyframes[0].targets["llj3"] == 2


def test_c_numbers_and_case_sensitive_keywords():
    ok, _ = load_skl_text("STARTSKILL A\nSTARTSTATE\nsettar EFF_LL3 .5 EFF_LL4 -5. EFF_LL5 1e-3 end\n"
                          "wait 2.5E-1 end\nENDSTATE\nENDSKILL\n", "n.skl", {})
    k = ok.skills["A"].compile().keyframes[0]
    assert (k.targets["llj3"], k.targets["llj4"], k.targets["llj5"], k.wait) == (0.5, -5.0, 0.001, 0.25)
    bad, _ = load_skl_text("STARTSKILL A\nSTARTSTATE\nSETTAR EFF_LL3 1 end\nwait 1 end\nENDSTATE\nENDSKILL\n", "c.skl", {})
    (e,) = bad.errors
    assert e.code == "X004" and "settar" in e.hint


def test_robot_type_4_toes(fixtures, tmp_path):
    f = tmp_path / "toe.skl"
    f.write_text("STARTSKILL T\nSTARTSTATE\nsettar EFF_LL7 20 end\nwait 0.1 end\nENDSTATE\nENDSKILL\n")
    assert [d.code for d in load_skl(f).errors] == ["E120"]
    mod = load_skl(f, robot_type=4)
    assert mod.ok and mod.skills["T"].compile().keyframes[0].targets["llj7"] == 20
    assert skl_to_skill(f, robot_type=4).text.startswith("ROBOT nao TYPE 4")


def test_unreadable_file(tmp_path):
    mod = load_skl(tmp_path / "missing.skl")
    assert [d.code for d in mod.errors] == ["X000"]
    bad = tmp_path / "bin.skl"
    bad.write_bytes(b"\xff\xfe\x00")
    assert [d.code for d in load_skl(bad).errors] == ["X000"]


def test_unused_parameter_file_entries(fixtures, tmp_path):
    extra = tmp_path / "walk.txt"
    extra.write_text("walk_speed\t1\nwalk_height\t2\n")
    params = [fixtures / "kick_ut_params.txt", extra]
    assert not [d for d in load_skl(fixtures / "kick_ut.skl", params).diagnostics if d.code in ("P020", "X031")]
    imp = skl_to_skill(fixtures / "kick_ut.skl", params)
    (w,) = [d for d in imp.diagnostics if d.code == "X031"]
    assert "2 parameter(s)" in w.message and "walk_speed" in w.message and "walk_speed" not in imp.text


def test_targets_beyond_the_limits_are_clamped_with_a_warning(tmp_path):
    f = tmp_path / "lim.skl"
    f.write_text("STARTSKILL A\nSTARTSTATE\nsettar EFF_LA2 -3 EFF_LL3 20 end\nwait 0.1 end\nENDSTATE\nENDSKILL\n")
    mod = load_skl(f)
    assert mod.ok and [(d.code, d.span.column) for d in mod.diagnostics] == [("X130", 16)]
    assert mod.skills["A"].compile().keyframes[0].targets["laj2"] == -1
    imp = skl_to_skill(f)
    assert imp.ok and "setTarget laj2 -1 llj3 20  # .skl: EFF_LA2 -3, clamped to the limits" in imp.text


def test_wait_zero_is_one_cycle():
    mod, _ = load_skl_text("STARTSKILL A\nSTARTSTATE\nwait 0 end\nENDSTATE\nSTARTSTATE\nwait 0.1 end\nENDSTATE\nENDSKILL\n",
                           "w.skl", {})
    assert mod.ok and [d.code for d in mod.diagnostics] == ["X140"]
    assert [k.wait for k in mod.skills["A"].compile().keyframes] == [0.02, 0.1]
