"""ParamSpace: names, vectors, the unit box, merging and new defaults."""

import numpy as np
import pytest

from skilldsl.params import Param, ParamSpace


def space():
    return ParamSpace([Param("a", 10.0, 0.0, 20.0, 2.0), Param("b", 0.5, 0.5, 0.5, 0.1, "s"),
                       Param("c", -5.0, -10.0, 10.0, 5.0)])


def test_basics():
    s = space()
    assert len(s) == 3 and s.names == ("a", "b", "c") and s.units == ("deg", "s", "deg")
    assert "$a" in s and "a" in s and "z" not in s
    assert s["$c"].lo == -10.0 and s.index("$b") == 1 and repr(s) == "ParamSpace(a, b, c)"
    assert [p.name for p in s] == ["a", "b", "c"]
    assert s["a"].to_dict() == {"name": "a", "default": 10.0, "lo": 0.0, "hi": 20.0, "sigma": 2.0, "unit": "deg"}
    with pytest.raises(ValueError, match="repeated in one space: a"):
        ParamSpace([Param("a", 0, 0, 1, 1), Param("a", 1, 0, 1, 1)])


def test_vectors():
    s = space()
    assert s.vector().tolist() == [10.0, 0.5, -5.0]
    assert s.vector({"$a": 1, "c": 2, "zz": 3}).tolist() == [1.0, 0.5, 2.0]
    with pytest.raises(KeyError):
        s.vector({"zz": 3}, strict=True)
    assert s.mapping([1, 2, 3]) == {"a": 1.0, "b": 2.0, "c": 3.0}
    with pytest.raises(ValueError, match="expected a vector of 3"):
        s.mapping([1, 2])
    assert s.clip(np.array([30.0, 0.0, -30.0])).tolist() == [20.0, 0.5, -10.0]


def test_unit_box():
    s = space()
    x = np.array([5.0, 0.5, 0.0])
    u = s.to_unit(x)
    assert u.tolist() == [0.25, 0.0, 0.5]                     # a fixed parameter (lo == hi) maps to 0
    assert np.allclose(s.from_unit(u), x)
    assert np.allclose(s.unit_sigma, [0.1, 0.1, 0.25])       # sigma over the range; fixed: over 1


def test_merge_and_defaults():
    s = space()
    t = ParamSpace([Param("c", 99.0, 0, 100, 1), Param("d", 1.0, 0, 2, 1)])
    m = s.merge(t)
    assert m.names == ("a", "b", "c", "d") and m["c"].default == -5.0     # the first space wins
    n = s.with_defaults({"$a": 3, "c": 4})
    assert n.defaults.tolist() == [3.0, 0.5, 4.0] and s.defaults.tolist() == [10.0, 0.5, -5.0]
    assert n["a"].lo == 0.0 and n["a"].sigma == 2.0
    assert s.to_list()[1]["unit"] == "s"
    assert len(ParamSpace()) == 0 and ParamSpace().vector().shape == (0,)
