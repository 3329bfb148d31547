"""FC Portugal slot files as shipped: targets beyond the limits are clamped (located warning), and
every joint's sign convention holds against the values that only make sense one way."""

import pytest

from skilldsl.interop import fcp
from skilldsl.lang import load_text
from skilldsl.robot import load_robot

BEYOND = """\
<behavior description="sit down as shipped" auto_head="0">
  <slot delta="0.3">
    <move id="6" angle="110"/> <move id="7" angle="110"/>
    <move id="8" angle="10"/> <move id="9" angle="-60"/>
  </slot>
  <slot delta="0.2">
    <move id="8" angle="-140"/>
    <move id="20" angle="60"/> <move id="21" angle="60"/>
  </slot>
</behavior>
"""


def test_targets_beyond_the_limits_are_clamped_with_a_located_warning():
    b, diags = fcp.parse_behavior(BEYOND, "sit.xml")
    assert not [d for d in diags if d.is_error]
    warned = sorted((d.code, d.span.line, d.span.column) for d in diags)
    assert warned == [("X255", 3, 5), ("X255", 3, 32), ("X255", 4, 5), ("X255", 7, 5)]
    knee = next(d for d in diags if d.span.line == 4)
    assert "llj4" in knee.message and "10" in knee.message and "clamped to 1" in knee.message
    s1, s2 = b.slots
    assert {m.joint: m.angle for m in s1.moves} == {"llj3": 100, "rlj3": 100, "llj4": 1, "rlj4": -60}
    assert {m.joint: m.angle for m in s2.moves} == {"llj4": -130, "laj4": -60, "raj4": 60}


def test_import_never_refuses_such_a_file_and_the_skill_lints_clean(tmp_path):
    f = tmp_path / "sit.xml"
    f.write_text(BEYOND)
    imp = fcp.import_behaviors([f])
    assert imp.ok and [d.code for d in imp.diagnostics] == ["X255"] * 4
    mod = load_text(imp.text, "sit.skill")
    assert mod.diagnostics == [], [d.render() for d in mod.diagnostics]
    k = mod.skills["sit"].compile().keyframes
    assert (k[0].targets["llj3"], k[0].targets["llj4"], k[1].targets["llj4"]) == (100, 1, -130)
    assert "llj4 10" in imp.text and "clamped" in imp.text       # the shipped value is kept as a comment
    lint = fcp.load_behavior(f)
    assert lint.ok and [d.code for d in lint.diagnostics] == ["X255"] * 4


def _pairs(robot):
    return [(j.name, j.mirror) for j in robot.joints if j.name.startswith("l") and j.mirror != j.name]


def test_every_joint_pair_has_the_same_limits_in_fc_portugals_convention():
    # FC Portugal writes a left/right symmetric pose with equal numbers on both sides, so in their
    # convention the two joints of a pair must have the same limits: a wrong sign shows as a swap.
    robot = load_robot("nao", 4)
    for left, right in _pairs(robot):
        lj, rj = robot.joint(left), robot.joint(right)
        lo_l, hi_l = sorted((fcp.to_fcp(left, lj.lo), fcp.to_fcp(left, lj.hi)))
        lo_r, hi_r = sorted((fcp.to_fcp(right, rj.lo), fcp.to_fcp(right, rj.hi)))
        assert (lo_l, hi_l) == (lo_r, hi_r), (left, right)
    assert len(_pairs(robot)) == 11


@pytest.mark.parametrize("ids,bent,what", [
    ((8, 9), -60, "knees bend negative in FC Portugal's files, as in ours"),
    ((20, 21), 60, "elbows bend positive in their convention (ours: laj4 -60, raj4 +60)"),
    ((16, 17), 30, "shoulder rolls open the arms away from the body when positive"),
    ((2, 3), -30, "hip yaw-pitch turns the legs in with negative values"),
    ((22, 23), 40, "toes bend positive"),
])
def test_one_sided_joints_read_right_only_with_the_right_sign(ids, bent, what):
    # joints that move one way only: a bent value lands inside both sides' limits, its opposite
    # outside them (so a sign convention error would turn every such pose into clamped nonsense)
    robot = load_robot("nao", 4)
    for i in ids:
        j = robot.joint(fcp.FCP_ORDER[i])
        assert j.lo <= fcp.from_fcp(j.name, bent) <= j.hi, (j.name, what)
        assert not j.lo <= fcp.from_fcp(j.name, -bent) <= j.hi, (j.name, what)
