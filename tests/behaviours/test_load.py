"""Behaviour files: the library's file loads; every mistake is a located diagnostic."""

import pytest

from skilldsl.behaviours import SPACE, BehaviourSpec, DriveBallToGoal, load_behaviour, parse_behaviour

A0 = ["Stand", "WalkFront_S", "WalkBack_S", "Turn_L", "Turn_R", "Side_L", "Side_R", "Kick_L", "Kick_R"]
SKILLS = """
[skills]
stand = "Stand"
walk_front = "WalkFront_S"
walk_back = "WalkBack_S"
turn_left = "Turn_L"
turn_right = "Turn_R"
side_left = "Side_L"
side_right = "Side_R"
kick_left = "Kick_L"
kick_right = "Kick_R"
"""


def parse(text, names=A0):
    return parse_behaviour(text, "b.toml", names)


def codes(diags):
    return [d.code for d in diags]


def test_library_file_loads_for_A0():
    spec, diags = load_behaviour(None, A0)
    assert isinstance(spec, BehaviourSpec) and not diags
    assert set(spec.values) == set(SPACE.names)
    assert spec.skills["walk_front"] == "WalkFront_S" and "walk_front_fast" not in spec.skills
    assert spec.roles is spec.skills
    assert list(spec.space.defaults) == [spec.values[n] for n in SPACE.names]
    assert isinstance(spec.build(None), DriveBallToGoal)


def test_library_file_defaults_match_the_space():
    spec, _ = load_behaviour(None, A0)
    assert spec.values == SPACE.mapping(SPACE.defaults)


def test_only_some_thresholds_others_default():
    spec, diags = parse("[params]\napproach_dist = 0.8\nthreshold_2 = 10\n" + SKILLS)
    assert not diags
    assert spec.values["approach_dist"] == 0.8 and spec.values["align_deg"] == 10
    assert spec.values["pos_dist"] == SPACE["pos_dist"].default
    assert spec.space["approach_dist"].default == 0.8
    assert spec.build(None, {"lateral_m": 0.05}).p["lateral_m"] == 0.05


def test_unknown_threshold_is_located_with_did_you_mean():
    spec, diags = parse("[params]\napproach_dist = 0.6\naproach_dist = 0.7\n" + SKILLS)
    assert spec is None and codes(diags) == ["B003"]
    d = diags[0]
    assert d.span.line == 3 and d.span.column == 1 and "approach_dist" in d.hint
    assert "b.toml:3:1" in d.render()


@pytest.mark.parametrize("value,code", [("5.0", "B005"), ("-1", "B005"), ("nan", "B004"), ("inf", "B004"),
                                        ('"far"', "B004"), ("true", "B004")])
def test_bad_values(value, code):
    spec, diags = parse(f"[params]\napproach_dist = {value}\n" + SKILLS)
    assert spec is None and codes(diags) == [code]
    assert diags[0].span.line == 2 and diags[0].span.column == len("approach_dist = ") + 1


def test_alias_and_name_twice():
    spec, diags = parse("[params]\napproach_dist = 0.6\nthreshold_0 = 0.7\n" + SKILLS)
    assert spec is None and codes(diags) == ["B003"] and diags[0].span.line == 3


def test_inconsistent_thresholds():
    spec, diags = parse("[params]\napproach_dist = 0.4\nbehind_dist = 0.5\n" + SKILLS)
    assert spec is None and codes(diags) == ["B010"] and diags[0].span.line == 1
    spec, diags = parse("[params]\nturn_on_deg = 10\nturn_off_deg = 20\n" + SKILLS)
    assert codes(diags) == ["B010"]


def test_unknown_role_and_skill_not_in_agent():
    text = "[params]\n" + SKILLS.replace('kick_right = "Kick_R"', 'kick_right = "Kick_RR"') + 'dribble = "WalkFront_S"\n'
    spec, diags = parse(text)
    assert spec is None and sorted(codes(diags)) == ["B006", "B008"]
    b8 = next(d for d in diags if d.code == "B008")
    assert "Kick_R" in b8.hint and b8.span.line == text.splitlines().index('kick_right = "Kick_RR"') + 1
    assert b8.span.column == len("kick_right = ") + 1


def test_optional_role_with_a_skill_the_agent_lacks_is_an_error():
    spec, diags = parse(SKILLS + 'walk_front_fast = "WalkFront_F"\n')
    assert spec is None and codes(diags) == ["B008"]
    spec, diags = parse(SKILLS + 'walk_front_fast = "WalkFront_F"\n', A0 + ["WalkFront_F"])
    assert spec and spec.skills["walk_front_fast"] == "WalkFront_F"


def test_no_agent_names_no_skill_check():
    spec, diags = parse(SKILLS.replace("Kick_R", "Anything"), None)
    assert spec and not diags


def test_missing_roles():
    spec, diags = parse(SKILLS.replace('side_left = "Side_L"\n', "").replace('stand = "Stand"\n', ""))
    assert spec is None and codes(diags) == ["B007"]
    assert "side_left" in diags[0].message and "stand" in diags[0].message and diags[0].span.line == 2
    spec, diags = parse("[params]\n")
    assert codes(diags) == ["B007"]
    spec, diags = parse(SKILLS.replace('walk_back = "WalkBack_S"\n', ""))   # optional
    assert spec and "walk_back" not in spec.skills


def test_role_value_not_a_string():
    spec, diags = parse(SKILLS.replace('"Stand"', "3"))
    assert codes(diags) == ["B009"]


def test_bad_toml_is_located():
    spec, diags = parse("[params]\napproach_dist = = 1\n" + SKILLS)
    assert spec is None and codes(diags) == ["B001"] and diags[0].span.line == 2
    spec, diags = parse("[params]\napproach_dist = 0.6\napproach_dist = 0.7\n" + SKILLS)
    assert codes(diags) == ["B001"] and diags[0].span.line == 3


def test_unknown_table_and_top_level_threshold():
    spec, diags = parse("approach_dist = 0.6\n[parms]\nx = 1\n" + SKILLS)
    assert spec is None and codes(diags) == ["B002", "B002"]
    assert "[params]" in diags[0].hint and "'params'" in diags[1].hint and diags[1].span.line == 2


def test_unreadable_file(tmp_path):
    spec, diags = load_behaviour(tmp_path / "none.toml", A0)
    assert spec is None and codes(diags) == ["B000"]


def test_kick_in_a_moving_role_warns():
    spec, diags = parse(SKILLS.replace('walk_back = "WalkBack_S"', 'walk_back = "Kick_L"'))
    assert spec and codes(diags) == ["B011"]


def test_one_curving_walk_without_the_other_warns():
    spec, diags = parse(SKILLS + 'walk_curve_left = "WalkFront_S"\n')
    assert spec and codes(diags) == ["B012"] and "walk_curve_right" in diags[0].message
    assert diags[0].span.line == SKILLS.count("\n") + 1 and "WalkCurve_R" in diags[0].hint
    spec, diags = parse(SKILLS + 'walk_sidle_right = "WalkFront_S"\n')
    assert spec and codes(diags) == ["B012"] and "walk_sidle_left" in diags[0].message and "sidling" in diags[0].message
    spec, diags = parse(SKILLS + 'walk_curve_left = "WalkFront_S"\nwalk_curve_right = "WalkFront_S"\n')
    assert spec and diags == []


def test_space_is_well_formed():
    for p in SPACE:
        assert p.lo <= p.default <= p.hi and p.sigma > 0 and p.unit in ("m", "deg", "s")


def test_docs_table_matches_the_space():
    import re
    from pathlib import Path
    from skilldsl.behaviours import MEANING
    text = (Path(__file__).resolve().parents[2] / "docs" / "behaviours.md").read_text()
    rows = {m.group(1): m.groups() for m in re.finditer(
        r"^\| `(\w+)` \| ([-\d.]+) \| ([-\d.]+)\.\.([-\d.]+) \| (\w*) \| ([^|]+) \|", text, re.M)}
    assert set(rows) == set(SPACE.names)
    for p in SPACE:
        _, d, lo, hi, unit, meaning = rows[p.name]
        assert (float(d), float(lo), float(hi), unit) == (p.default, p.lo, p.hi, p.unit), p.name
        assert meaning.strip() == MEANING[p.name]
    for code in ["B000", "B001", "B002", "B003", "B004", "B005", "B006", "B007", "B008", "B009", "B010", "B011", "B012"]:
        assert f"| {code} |" in text


def test_meta_key_must_be_a_string():
    spec, diags = parse('behaviour = 3\n' + SKILLS)
    assert spec is None and codes(diags) == ["B002"] and "string" in diags[0].message


from hypothesis import HealthCheck, given, settings, strategies as st   # noqa: E402

_PIECES = ["[params]\n", "[skills]\n", "[params.x]\n", "approach_dist = 0.6\n", "align_deg = 1e9\n",
           'stand = "Stand"\n', 'walk_front = "WalkFront_S"\n', "x = [1, 2]\n", "y = {a = 1}\n",
           '"quoted key" = 1\n', "threshold_0 = 0.5\n", "= 3\n", "[[skills]]\n", "lateral_m = -inf\n",
           'kick_left = "Kick_L"\n', "behaviour = true\n", "\x00\n", "a.b.c = 1\n", "# c\n"]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_PIECES), max_size=12), st.text(max_size=20))
def test_fuzzed_files_never_raise(pieces, junk):
    text = "".join(pieces) + junk
    spec, diags = parse(text)
    assert (spec is None) == any(d.is_error for d in diags)
    for d in diags:
        assert d.span is not None and d.span.line >= 1 and d.code.startswith("B")
        d.render()
