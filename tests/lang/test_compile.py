"""Compiled skills: mirroring, increaseTarget semantics, the 12-parameter walk, ParamSpace."""

from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from skilldsl.lang import load_file, load_text
from skilldsl.robot import load_robot

ROOT = Path(__file__).resolve().parents[2]
ROBOT = load_robot("nao", 0)


def test_mirror_keyframes_are_swapped_and_sign_flipped():
    mod = load_text("""SKILL W
LOOP
KEYFRAME 1
setTarget llj3 40 llj4 -80 llj5 40 rlj3 20 rlj4 -40 rlj5 20
setTarget llj2 10 rlj6 -5 laj2 30 raj3 12 hj1 15 laj4 -20
wait 0.08
KEYFRAME 2 MIRROR 1
""")
    k1, k2 = mod.skills["W"].compile().keyframes
    assert k2.wait == k1.wait
    assert k2.targets["rlj3"] == 40 and k2.targets["llj3"] == 20          # pitch: swapped, kept
    assert k2.targets["rlj2"] == -10 and k2.targets["llj6"] == 5           # roll: swapped, negated
    assert k2.targets["raj2"] == -30 and k2.targets["laj3"] == -12 and k2.targets["raj4"] == 20
    assert k2.targets["hj1"] == -15
    for j in ROBOT.joints:
        src = ROBOT.joint(j.mirror)
        assert k2.targets[j.name] == (-1 if src.flip else 1) * k1.targets[src.name]


def test_ut_convention_keeps_neck_yaw():
    mod = load_text("SKILL A\nKEYFRAME 1\nsetTarget hj1 15 llj2 10\nwait 1\n"
                    "SKILL B MIRROR A CONVENTION ut\nSKILL C MIRROR A\n")
    b = mod.skills["B"].compile().keyframes[0].targets
    c = mod.skills["C"].compile().keyframes[0].targets
    assert b["hj1"] == 15 and c["hj1"] == -15 and b["rlj2"] == c["rlj2"] == -10


def test_paper_walk_exposes_exactly_twelve_parameters():
    mod = load_file(ROOT / "library" / "skills" / "walk.skill")
    walk = mod.skills["WalkFront_S"]
    assert len(walk.params) == 12
    c = walk.compile()
    assert [k.index for k in c.keyframes] == [1, 2, 3, 4]
    assert c.keyframes[2].targets["rlj3"] == c.keyframes[0].targets["llj3"]
    assert all(k.wait == 0.08 for k in c.keyframes)


def test_increase_target_adds_to_previous_target_and_clamps_each_step():
    mod = load_text("SKILL A\nKEYFRAME 1\nsetTarget llj3 90\nwait 1\nKEYFRAME 2\nincreaseTarget llj3 20\nwait 1\n"
                    "KEYFRAME 3\nincreaseTarget llj3 -30\nwait 1\n")
    ks = mod.skills["A"].compile().keyframes
    assert [k.targets["llj3"] for k in ks] == [90, 100, 70]   # clamped at 100, then -30 from 100


def test_reset_restores_profile_defaults_and_scales_last_until_the_end():
    mod = load_text("SKILL A\nKEYFRAME 1\nsetTarget laj1 10 llj3 30\nsetScale llj3 2\nwait 1\n"
                    "KEYFRAME 2\nreset ARM_LEFT end\nwait 1\n")
    k1, k2 = mod.skills["A"].compile().keyframes
    assert k2.targets["laj1"] == ROBOT.defaults["laj1"] and k2.targets["llj3"] == 30
    assert k1.scales == {"llj3": 2} and k2.scales == {"llj3": 2}
    assert set(k1.targets) == set(ROBOT.joint_names)


def test_compile_for_a_new_vector_without_reparsing():
    mod = load_text("PARAM $a = 10 RANGE 0 50\nPARAM $t = 0.1 RANGE 0.05 0.2 UNIT s\n"
                    "SKILL A\nKEYFRAME 1\nsetTarget llj3 $a llj4 (-2 * $a)\nwait $t\n")
    tpl = mod.skills["A"]
    k = tpl.compile(np.array([25.0, 0.15])).keyframes[0]
    assert (k.targets["llj3"], k.targets["llj4"], k.wait) == (25, -50, 0.15)
    space = tpl.params
    assert space.units == ("deg", "s")
    u = space.to_unit(np.array([25.0, 0.15]))
    assert np.allclose(u, [0.5, 2 / 3]) and np.allclose(space.from_unit(u), [25, 0.15])


def test_json_round_trip():
    mod = load_file(ROOT / "library" / "skills" / "side.skill")
    from skilldsl.skill import CompiledSkill
    c = mod.skills["Side_R"].compile()
    assert CompiledSkill.from_json(c.to_json()) == c


poses = st.fixed_dictionaries({j.name: st.floats(j.lo, j.hi, allow_nan=False) for j in ROBOT.joints})


@given(poses, st.booleans())
def test_mirroring_twice_is_the_identity(pose, ut):
    assert ROBOT.mirror_pose(ROBOT.mirror_pose(pose, ut), ut) == pose


@settings(max_examples=30, deadline=None)
@given(st.lists(st.sampled_from(["llj2", "llj3", "laj1", "laj3", "hj1", "rlj6"]), min_size=1, max_size=4),
       st.lists(st.integers(-20, 20), min_size=4, max_size=4))
def test_mirrored_skill_is_the_mirror_of_each_keyframe(joints, values):
    sets = " ".join(f"{j} {v}" for j, v in zip(joints, values))
    mod = load_text(f"SKILL A\nKEYFRAME 1\nsetTarget {sets}\nwait 0.1\nKEYFRAME 2\nincreaseTarget {sets}\nwait 0.1\n"
                    "SKILL B MIRROR A\nSKILL C MIRROR B\n")
    assert mod.ok, mod.diagnostics
    a, b, c = (mod.skills[n].compile() for n in "ABC")
    for ka, kb, kc in zip(a.keyframes, b.keyframes, c.keyframes):
        assert kb.targets == ROBOT.mirror_pose(ka.targets)
        assert kc.targets == ka.targets
