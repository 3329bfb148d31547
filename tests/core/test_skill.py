"""The skill IR: templates compile to plain keyframes (poses carried forward, scales, waits from
expressions, clamping, mirrors), and compiled skills round-trip through JSON and arrays."""

import numpy as np
import pytest

from skilldsl.lang import load_text
from skilldsl.skill import CompiledSkill, Keyframe, SkillTemplate

SRC = """PARAM $q = 10 RANGE -20 20
SKILL A
KEYFRAME 1
setTarget llj3 $q
setScale llj3 2
wait 0.5
KEYFRAME 2 LINEAR
increaseTarget llj3 5
wait $q / 20
KEYFRAME 3
reset LEG_LEFT end
wait 0.1
SKILL B MIRROR A
"""


@pytest.fixture(scope="module")
def mod():
    m = load_text(SRC, "s.skill")
    assert m.ok, [d.render() for d in m.diagnostics]
    return m


def test_compile_defaults(mod):
    a = mod.skills["A"]
    assert isinstance(a, SkillTemplate) and a.params.names == ("q",)
    c = a.compile()
    assert (c.name, c.loop, c.robot, c.robot_type) == ("A", False, "nao", 0)
    default = a.robot.default_pose()["llj3"]
    assert [(k.index, k.targets["llj3"], k.wait, k.interp) for k in c.keyframes] == [
        (1, 10.0, 0.5, "step"), (2, 15.0, 0.5, "linear"), (3, default, 0.1, "step")]
    assert all(k.scales == {"llj3": 2.0} for k in c.keyframes)       # a scale stays in force
    assert set(c.joints) == set(a.robot.default_pose()) and c.duration == pytest.approx(1.1)


def test_compile_values_vector_and_clamp(mod):
    a = mod.skills["A"]
    assert a.compile({"$q": 4}).keyframes[1].wait == pytest.approx(0.2)
    assert a.compile(np.array([4.0])).keyframes[1].wait == pytest.approx(0.2)
    hi = a.robot.joint("llj3").hi
    assert a.compile({"q": hi + 50}).keyframes[0].targets["llj3"] == hi
    assert a.compile({"q": hi + 50}, clamp=False).keyframes[0].targets["llj3"] == hi + 50
    with pytest.raises(ValueError):
        a.compile(np.array([1.0, 2.0]))


def test_mirror(mod):
    a, b = mod.skills["A"].compile(), mod.skills["B"].compile()
    assert [k.targets["rlj3"] for k in b.keyframes] == [k.targets["llj3"] for k in a.keyframes]
    assert all(k.scales == {"rlj3": 2.0} for k in b.keyframes)
    assert [k.wait for k in b.keyframes] == [k.wait for k in a.keyframes]


def test_json_and_arrays(mod):
    c = mod.skills["A"].compile()
    assert CompiledSkill.from_json(c.to_json()) == c
    t, s, w, lin = c.arrays(["llj3", "nope"])
    assert t[:, 0].tolist() == [k.targets["llj3"] for k in c.keyframes] and t[:, 1].tolist() == [0, 0, 0]
    assert s.tolist() == [[2.0, 1.0]] * 3 and w.tolist() == [0.5, 0.5, 0.1] and lin.tolist() == [False, True, False]
    k = Keyframe(1, {"a": 1.0}, {}, 0.25)
    assert CompiledSkill.from_json({"name": "X", "loop": True, "keyframes": [k.to_json()]}) == \
        CompiledSkill("X", True, (k,))
    assert CompiledSkill("E", False, ()).joints == () and CompiledSkill("E", False, ()).duration == 0.0


def test_one_traversal_of_an_expression():
    from skilldsl.expr import BinOp, Neg, Num, Var
    e = BinOp(None, "*", Neg(None, Var(None, "b")), BinOp(None, "+", Var(None, "a"), BinOp(None, "-", Num(None, 1),
                                                                                          Var(None, "b"))))
    assert [v.name for v in e.vars()] == ["b", "a", "b"]               # every occurrence, left to right
    assert e.params() == {"a", "b"} and not e.is_literal and Num(None, 2).is_literal
    assert Num(None, 1).children() == () and Neg(None, Num(None, 1)).children() == (Num(None, 1),)
    assert e.bounds({"a": (0, 1), "b": (2, 3)}) is not None and e.bounds({"a": (0, 1)}) is None
