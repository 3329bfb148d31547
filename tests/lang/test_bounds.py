"""Bounds of target expressions over the parameters' RANGEs: exact where affine, sound always."""

import itertools
import math

from hypothesis import given, settings, strategies as st

from skilldsl.expr import BinOp, EvalError, Neg, Num, Var
from skilldsl.lang import load_text

RANGES = {"a": (-45.0, 75.0), "b": (0.5, 2.0), "c": (-10.0, -1.0)}


def codes(text):
    return [d.code for d in load_text(text, "t.skill").diagnostics]


def test_same_parameter_twice_is_not_a_false_w131():
    # the paper's form: 2 * $a - $a is $a, inside rlj5's limits over the RANGE
    text = "PARAM $a = 0 RANGE -45 75\nSKILL A\nKEYFRAME 1\nsetTarget rlj5 (2 * $a - $a)\nwait 0.1\n"
    assert "W131" not in codes(text)
    assert BinOp(None, "-", BinOp(None, "*", Num(None, 2), Var(None, "a")), Var(None, "a")).bounds(
        {"a": (-45, 75)}) == (-45, 75)


def test_a_real_excursion_still_warns_with_exact_numbers():
    text = "PARAM $a = 0 RANGE -45 75\nSKILL A\nKEYFRAME 1\nsetTarget rlj5 (3 * $a - $a)\nwait 0.1\n"
    (d,) = [d for d in load_text(text).diagnostics if d.code == "W131"]
    assert "-90..150" in d.message


def test_cancelling_terms_need_no_range():
    assert BinOp(None, "-", Var(None, "z"), Var(None, "z")).bounds({}) == (0, 0)


def test_nonlinear_parts_use_interval_arithmetic():
    e = BinOp(None, "+", BinOp(None, "*", Var(None, "a"), Var(None, "b")), Var(None, "a"))
    lo, hi = e.bounds(RANGES)
    assert lo <= -45 * 2 - 45 and hi >= 75 * 2 + 75
    assert BinOp(None, "/", Num(None, 1), Var(None, "a")).bounds(RANGES) is None   # 1/0 inside


# -- property: the span contains every sampled value; for affine expressions it equals the range --

leaves = st.one_of(st.sampled_from([Var(None, n) for n in RANGES]),
                   st.integers(-5, 5).map(lambda v: Num(None, float(v))),
                   st.sampled_from([0.5, 1.5, 0.25]).map(lambda v: Num(None, v)))


def _affine_tree():
    return st.recursive(
        leaves,
        lambda kids: st.one_of(
            st.tuples(st.sampled_from("+-"), kids, kids).map(lambda t: BinOp(None, t[0], t[1], t[2])),
            st.tuples(kids, st.integers(-4, 4)).map(lambda t: BinOp(None, "*", Num(None, float(t[1])), t[0])),
            st.tuples(kids, st.sampled_from([2.0, -4.0, 0.5])).map(lambda t: BinOp(None, "/", t[0], Num(None, t[1]))),
            kids.map(lambda k: Neg(None, k))),
        max_leaves=8)


def _any_tree():
    return st.recursive(
        leaves,
        lambda kids: st.one_of(
            st.tuples(st.sampled_from("+-*/"), kids, kids).map(lambda t: BinOp(None, t[0], t[1], t[2])),
            kids.map(lambda k: Neg(None, k))),
        max_leaves=8)


def _corners():
    names = sorted(RANGES)
    return [dict(zip(names, c)) for c in itertools.product(*(RANGES[n] for n in names))]


def _values(e, points):
    out = []
    for env in points:
        try:
            out.append(e.eval(env))
        except EvalError:
            pass
    return out


points = st.fixed_dictionaries({n: st.floats(lo, hi) for n, (lo, hi) in RANGES.items()})


@settings(max_examples=300, deadline=None)
@given(_any_tree(), st.lists(points, min_size=1, max_size=20))
def test_span_contains_every_sampled_value(e, samples):
    span = e.bounds(RANGES)
    if span is None:
        return
    lo, hi = span
    for v in _values(e, samples + _corners()):
        if math.isfinite(v):
            tol = 1e-9 * max(1.0, abs(v), abs(lo), abs(hi))
            assert lo - tol <= v <= hi + tol, (str(e), span, v)


@settings(max_examples=300, deadline=None)
@given(_affine_tree())
def test_span_of_an_affine_expression_is_exact(e):
    span = e.bounds(RANGES)
    assert span is not None
    vals = _values(e, _corners())          # an affine function takes its extremes at the corners
    tol = 1e-9 * max(1.0, *(abs(v) for v in vals))
    assert math.isclose(span[0], min(vals), abs_tol=tol) and math.isclose(span[1], max(vals), abs_tol=tol), \
        (str(e), span, (min(vals), max(vals)))
