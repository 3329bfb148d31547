"""FC Portugal slot behaviours: joint ids, the sign convention, LINEAR slots, located errors."""

import pytest

from skilldsl.interop import fcp
from skilldsl.lang import load_text
from skilldsl.robot import load_robot


def test_id_order_and_sign_convention():
    assert fcp.FCP_ORDER[:6] == ("hj1", "hj2", "llj1", "rlj1", "llj2", "rlj2")
    assert fcp.FCP_ORDER[12:16] == ("llj6", "rlj6", "laj1", "raj1")
    assert fcp.FCP_ORDER[20:] == ("laj4", "raj4", "llj7", "rlj7")
    robot = load_robot("nao", 4)
    assert sorted(fcp.FCP_ORDER) == sorted(robot.joint_names)
    # a symmetric pose (the default pose) reads the same on both sides in FC Portugal's convention
    d = robot.default_pose()
    for j in robot.joints:
        if j.name.startswith("l"):
            assert fcp.to_fcp(j.name, d[j.name]) == fcp.to_fcp(j.mirror, d[j.mirror]), j.name
    for j in fcp.FCP_ORDER:
        assert fcp.from_fcp(j, fcp.to_fcp(j, 12.5)) == 12.5
    assert {j for j in fcp.FCP_ORDER if fcp.to_fcp(j, 1.0) == -1.0} == {"rlj2", "rlj6", "raj2", "laj3", "laj4"}


def test_import_fixture_folder(fixtures):
    imp = fcp.import_behaviors([fixtures / "fcp"])
    assert imp.ok, [d.render() for d in imp.diagnostics]
    mod = load_text(imp.text)
    assert mod.ok
    assert set(mod.skills) == {"Wave_Right", "squat_2"}         # names from the file names
    wave = mod.skills["Wave_Right"].compile()
    k = wave.keyframes
    assert [f.interp for f in k] == ["linear"] * 4 and [f.wait for f in k] == [0.2, 0.12, 0.12, 0.3]
    assert k[0].targets["raj1"] == -120 and k[0].targets["raj2"] == -20 and k[0].targets["raj4"] == 30
    assert k[1].targets["raj3"] == -40 and k[2].targets["raj3"] == 40    # raj3 not negated
    assert k[3].targets == k[2].targets                                   # an empty slot holds
    squat = mod.skills["squat_2"].compile().keyframes[0].targets
    assert squat["llj2"] == 5 and squat["rlj2"] == -5 and squat["llj6"] == -5 and squat["rlj6"] == 5
    assert 'auto_head="1"' in imp.text and 'description="wave the right arm"' in imp.text
    from skilldsl.lang.fmt import format_text
    assert format_text(imp.text) == imp.text                      # written canonically
    assert format_text(fcp.import_behaviors([fixtures / "fcp"], 4).text) == fcp.import_behaviors([fixtures / "fcp"], 4).text


def test_linear_slot_semantics_in_the_player(fixtures):
    from skilldsl.runtime.player import KeyframePlayer
    mod = load_text(fcp.import_behaviors([fixtures / "fcp" / "Wave_Right.xml"]).text)
    skill = mod.skills["Wave_Right"].compile()
    robot = load_robot("nao", 0)
    start = [robot.default_pose()[j] for j in robot.joint_names]
    p = KeyframePlayer(robot.joint_names, 0.02)
    p.start(skill, start)
    i = robot.joint_names.index("raj1")
    first = [p.step()[0][i] for _ in range(10)]
    # ramps from the start pose (-50) to -120 over 0.2 s: one tenth of the way per 20 ms cycle
    assert first[0] == pytest.approx(-50 - 7) and first[-1] == pytest.approx(-120)


def errs(text, robot_type=0):
    b, diags = fcp.parse_behavior(text, "b.xml", load_robot("nao", robot_type))
    return [(d.code, d.span.line) for d in diags if d.is_error], diags


def test_malformed_xml_is_located():
    codes, diags = errs('<behavior>\n  <slot delta="0.1">\n    <move id="1" angle="3">\n  </slot>\n</behavior>\n')
    assert codes == [("X201", 4)] and "not well-formed" in diags[0].message


def test_bad_values_are_located():
    text = ('<behavior description="x">\n'
            '  <slot delta="abc"><move id="1" angle="3"/></slot>\n'
            '  <slot delta="0.1">\n'
            '    <move id="44" angle="3"/>\n'
            '    <move id="2" angle="x"/>\n'
            '    <move angle="1"/>\n'
            '    <move id="23" angle="1"/>\n'
            '  </slot>\n'
            '  <slot/>\n'
            '  <slot delta="-1"/>\n'
            '</behavior>\n')
    codes, diags = errs(text)
    assert codes == [("X204", 2), ("X206", 4), ("X204", 5), ("X203", 6), ("X206", 7), ("X203", 9), ("X205", 10)]
    toe = next(d for d in diags if d.span.line == 7)
    assert "--type 4" in toe.hint
    assert errs(text.replace('id="23"', 'id="1"'), 4)[0][:1] == [("X204", 2)]


def test_wrong_root_and_unknown_elements():
    assert errs("<behaviour/>")[0] == [("X202", 1)]
    codes, diags = errs('<behavior><slot delta="0.1"><mov id="1" angle="2"/></slot></behavior>')
    assert codes == [] and [d.code for d in diags] == ["X252"]
    assert errs('<behavior></behavior>')[0] == [("X208", 1)]
    assert errs('<!DOCTYPE x [<!ENTITY a "b">]><behavior/>')[0][0][0] == "X207"


def test_duplicate_names_and_unreadable_files(tmp_path):
    (tmp_path / "a-b.xml").write_text('<behavior><slot delta="0.1"/></behavior>')
    (tmp_path / "a_b.xml").write_text('<behavior><slot delta="0.1"/></behavior>')
    imp = fcp.import_behaviors([tmp_path])
    assert not imp.ok and [d.code for d in imp.diagnostics if d.is_error] == ["X209"] and imp.text == ""
    assert [d.code for d in fcp.import_behaviors([tmp_path / "none.xml"]).diagnostics] == ["X200"]


def test_export_lists_all_joints_first_then_changes(fixtures):
    from skilldsl.lang import load_file
    mod = load_file(fixtures / "linear_wave.skill")
    out = fcp.export_fcp(mod, ["Wave_L"])
    (xml,) = out.files.values()
    slots = xml.split("<slot ")[1:]
    assert slots[0].count("<move ") == 22
    assert slots[1].count("<move ") == 2            # laj3 and laj2 changed
    assert 'skilldsl_loop="1"' in xml and 'auto_head="0"' in xml
    assert '<move id="18" angle="40"/>' in slots[1]  # laj3 -40 in FC Portugal's convention: +40
