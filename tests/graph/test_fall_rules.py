"""Falls, get-ups and the behaviour in the agent language (issue 10): ON FALL rules, the
BEHAVIOUR line, their checks (G190-G196), the run-time pre-flight, decoupling, drawings, stats."""

import json
import xml.dom.minidom
from pathlib import Path

import pytest

from skilldsl.cli import main
from skilldsl.graph import (NoRoute, check, find_route, load_agent, load_agent_text, parse_agent_text, route,
                            route_table, runnable_diagnostics)
from skilldsl.graph.ast import BehaviourStmt, FallStmt
from skilldsl.graph.decouple import decouple, decouple_text
from skilldsl.graph.model import BehaviourRef, FallRule
from skilldsl.graph.render import FORMATS, Stats, fallback_svg, load_stats, render
from skilldsl.resources import library_path

HEAD = 'AGENT T\nUSE "skills.skill", "getups.skill"\nINITIAL Stand\nStand <-> Walk\n'
FALLS = "ON FALL FRONT -> GetUp_F\nON FALL BACK -> GetUp_B\nGetUp_F -> Stand\nGetUp_B -> Stand\n"
GOOD = HEAD + FALLS          # clean but for Turn_L, Turn_R, Kick unused (G130)


def codes(diags):
    return [d.code for d in diags]


def agent(write_agent, text, name="t.agent"):
    return load_agent(write_agent(text, name))


# -- syntax -------------------------------------------------------------------------------------

def test_fall_and_behaviour_lines_parse_in_any_case():
    af = parse_agent_text('on fall Front -> GetUp_F\nON FALL back -> GetUp_B\nOn Fall LEFT -> X\n'
                          'ON FALL right -> Y  # comment\nON FALL any -> Z\n'
                          'behavior Drive with "d.toml"\nBEHAVIOUR Drive2 "e.toml"\nBehaviour Drive3\n')
    assert af.diagnostics == []
    falls = [s for s in af.statements if isinstance(s, FallStmt)]
    assert [(s.direction, s.skill.text) for s in falls] == [
        ("front", "GetUp_F"), ("back", "GetUp_B"), ("left", "X"), ("right", "Y"), ("any", "Z")]
    assert (falls[0].direction_span.column, falls[0].direction_span.end_column) == (9, 14)
    assert (falls[0].skill.span.line, falls[0].skill.span.column) == (1, 18)
    bs = [s for s in af.statements if isinstance(s, BehaviourStmt)]
    assert [(b.name.text, b.path) for b in bs] == [("Drive", "d.toml"), ("Drive2", "e.toml"), ("Drive3", None)]
    assert bs[0].path_span.column == 21 and bs[2].path_span is None


def test_direction_words_stay_usable_as_skill_names():
    af = parse_agent_text("Front -> Back, Any\nLeft <-> Right\n")
    assert af.diagnostics == [] and len(af.statements) == 2


@pytest.mark.parametrize("line,expect", [
    ("ON FALL UP -> GetUp_F", "expected"),
    ("ON FALL FRONT GetUp_F", "expected"),
    ("ON FALL FRONT -> GetUp_F, GetUp_B", "unexpected ','"),
    ("ON FALL FRONT <-> GetUp_F", "a fall rule takes '->', not '<->'"),
    ("BEHAVIOUR", "expected a name"),
    ('BEHAVIOUR "drive.toml"', "expected"),
])
def test_bad_fall_and_behaviour_lines_are_g001(line, expect):
    af = parse_agent_text("AGENT T\n" + line + "\n")
    [d] = af.diagnostics
    assert d.code == "G001" and d.span.line == 2 and expect in d.message, d.message
    assert not any(isinstance(s, (FallStmt, BehaviourStmt)) for s in af.statements)


def test_bad_direction_lists_the_directions():
    [d] = parse_agent_text("ON FALL UP -> GetUp_F\n").diagnostics
    for word in ("FRONT", "BACK", "LEFT", "RIGHT", "ANY"):
        assert word in d.message
    assert d.span.column == 9
    assert "ON FALL FRONT|BACK|LEFT|RIGHT|ANY" in d.hint


# -- model --------------------------------------------------------------------------------------

def test_fall_rules_model(write_agent):
    g = agent(write_agent, HEAD + "ON FALL BACK -> GetUp_B\nON FALL FRONT -> GetUp_F\nON FALL LEFT -> GetUp_F\n"
              "GetUp_F -> Stand\nGetUp_B -> Stand\n")
    assert list(g.fall_rules) == ["back", "front", "left"]          # file order
    rule = g.fall_rules["front"]
    assert isinstance(rule, FallRule) and rule.skill == "GetUp_F" and rule.span.line == 6
    assert rule.skill_span.column == 18
    assert g.getup_for("front") == "GetUp_F" and g.getup_for("BACK") == "GetUp_B"
    assert g.getup_for("left") == "GetUp_F" and g.getup_for("right") is None
    assert g.getups == ["GetUp_B", "GetUp_F"]                      # distinct, file order
    assert g.fall_directions("GetUp_F") == ["front", "left"] and g.fall_directions("Walk") == []
    # a get-up is a node; a fall rule is no edge
    assert {"GetUp_F", "GetUp_B"} <= set(g.nodes) and g.nodes["GetUp_F"].loaded is not None
    assert not any(b in ("GetUp_F", "GetUp_B") for _, b in g.edges)
    assert set(g.graph.predecessors("GetUp_F")) == set()
    assert g.behaviour is None


def test_first_rule_is_played_first_and_covers_no_direction(write_agent):
    g = agent(write_agent, HEAD + "on fall first -> GetUp_B\n" + FALLS)
    assert g.first_on_fall == "GetUp_B" and g.fall_rules["first"].span.line == 5
    assert g.getup_for("left") is None and g.getup_for("back") == "GetUp_B"
    assert "first" in g.fall_directions("GetUp_B")
    only = agent(write_agent, HEAD + "ON FALL FIRST -> GetUp_F\nGetUp_F -> Stand\n", "only.agent")
    assert only.getup_for("front") is None
    assert "G194" in codes(check(only))          # a FIRST rule alone does not cover a fall
    assert agent(write_agent, GOOD).first_on_fall is None


def test_any_rule_covers_every_direction(write_agent):
    g = agent(write_agent, HEAD + "ON FALL ANY -> GetUp_B\nON FALL FRONT -> GetUp_F\nGetUp_F -> Stand\n"
              "GetUp_B -> Stand\n")
    assert g.getup_for("front") == "GetUp_F"
    assert [g.getup_for(d) for d in ("back", "left", "right")] == ["GetUp_B"] * 3
    assert "G194" not in codes(check(g))


def test_behaviour_ref_resolves_like_a_with_file(write_agent, agent_dir):
    (agent_dir / "beh").mkdir()
    (agent_dir / "beh" / "drive.toml").write_text("# placeholder\n")
    g = agent(write_agent, GOOD + 'BEHAVIOR DriveBallToGoal WITH "beh/drive.toml"\n')
    assert isinstance(g.behaviour, BehaviourRef) and g.behaviour.name == "DriveBallToGoal"
    assert g.behaviour.path == agent_dir / "beh" / "drive.toml" and g.behaviour.span.line == 9
    assert not [d for d in check(g) if d.is_error]
    data = g.to_json()
    assert data["behaviour"] == {"name": "DriveBallToGoal", "file": str(agent_dir / "beh" / "drive.toml"), "line": 9}
    assert data["fall_rules"] == [{"direction": "front", "skill": "GetUp_F", "line": 5},
                                  {"direction": "back", "skill": "GetUp_B", "line": 6}]
    assert load_agent(write_agent(GOOD, "n.agent")).to_json()["behaviour"] is None


def test_behaviour_without_a_file(write_agent):
    g = agent(write_agent, GOOD + "BEHAVIOUR DriveBallToGoal\n")
    assert g.behaviour.name == "DriveBallToGoal" and g.behaviour.path is None
    assert g.to_json()["behaviour"]["file"] is None and not [d for d in check(g) if d.is_error]


def test_behaviour_file_missing_or_outside_is_located(write_agent, tmp_path):
    g = agent(write_agent, GOOD + 'BEHAVIOUR Drive WITH "nope.toml"\n')
    [d] = [d for d in check(g) if d.is_error]
    assert d.code == "G004" and (d.span.line, d.span.column) == (9, 22) and "behaviour file" in d.message
    outside = tmp_path.parent / "elsewhere.toml"
    outside.write_text("# x\n")
    g = agent(write_agent, GOOD + f'BEHAVIOUR Drive WITH "../{outside.name}"\n', "o.agent")
    [d] = [d for d in check(g) if d.is_error]
    assert d.code == "G005" and d.span.line == 9 and "leaves the agent's folder" in d.message
    allowed = load_agent(write_agent(GOOD + f'BEHAVIOUR Drive WITH "../{outside.name}"\n', "o.agent"),
                         allow=[tmp_path.parent])
    assert not [d for d in check(allowed) if d.is_error]


def test_behaviour_twice_is_g102(write_agent):
    g = agent(write_agent, GOOD + "BEHAVIOUR A\nBEHAVIOUR B\n")
    [d] = [d for d in check(g) if d.code == "G102"]
    assert d.span.line == 10 and "first 'A' on line 9" in d.message and g.behaviour.name == "A"


# -- checks -------------------------------------------------------------------------------------

# (code, text that triggers it, a close variant that does not)
CASES = {
    "G190": (HEAD + "ON FALL FRONT -> GetUp_X\nON FALL BACK -> GetUp_B\nGetUp_B -> Stand\n",
             HEAD + "ON FALL FRONT -> GetUp_F\nON FALL BACK -> GetUp_B\nGetUp_F -> Stand\nGetUp_B -> Stand\n"),
    "G191": (HEAD + "ON FALL FRONT -> GetUp_F\nON FALL FRONT -> GetUp_B\nGetUp_F -> Stand\nGetUp_B -> Stand\n",
             HEAD + "ON FALL FRONT -> GetUp_F\nON FALL BACK -> GetUp_B\nGetUp_F -> Stand\nGetUp_B -> Stand\n"),
    "G192": (HEAD + "ON FALL FRONT -> GetUp_F\nON FALL BACK -> GetUp_B\nGetUp_F -> Walk\nGetUp_B -> Kick\n",
             HEAD + "ON FALL FRONT -> GetUp_F\nON FALL BACK -> GetUp_B\nGetUp_F -> Walk\nGetUp_B -> Stand\n"),
    "G193": (HEAD + "ON FALL FRONT -> Turn_L\nON FALL BACK -> GetUp_B\nTurn_L -> Stand\nGetUp_B -> Stand\n",
             HEAD + "ON FALL FRONT -> Kick\nON FALL BACK -> GetUp_B\nKick -> Stand\nGetUp_B -> Stand\n"),
    "G194": (HEAD + "ON FALL FRONT -> GetUp_F\nGetUp_F -> Stand\n",
             HEAD + "ON FALL FRONT -> GetUp_F\nON FALL ANY -> GetUp_B\nGetUp_F -> Stand\nGetUp_B -> Stand\n"),
}


@pytest.mark.parametrize("code", sorted(CASES))
def test_fall_checks_trigger_and_pass(write_agent, code):
    bad, good = CASES[code]
    assert code in codes(check(agent(write_agent, bad, "bad.agent")))
    assert code not in codes(check(agent(write_agent, good, "good.agent")))


def test_unknown_getup_is_located_with_a_suggestion(write_agent):
    g = agent(write_agent, CASES["G190"][0])
    [d] = [d for d in check(g) if d.code == "G190"]
    assert d.is_error and (d.span.line, d.span.column) == (5, 18) and "'GetUp_X'" in d.message
    assert "did you mean" in d.hint and "GetUp_F" in d.hint
    assert "G101" not in codes(check(g))          # reported once, as G190


def test_unknown_getup_that_is_a_library_skill_hints_use(write_agent):
    g = agent(write_agent, "AGENT T\nUSE Stand\nINITIAL Stand\nStand -> Stand\nON FALL FRONT -> GetUp_Front\n")
    [d] = [d for d in check(g) if d.code == "G190"]
    assert "USE GetUp_Front" in d.hint


def test_direction_twice_keeps_the_first(write_agent):
    g = agent(write_agent, CASES["G191"][0])
    [d] = [d for d in check(g) if d.code == "G191"]
    assert d.is_error and (d.span.line, d.span.column) == (6, 9) and "first -> GetUp_F on line 5" in d.message
    assert g.getup_for("front") == "GetUp_F"


def test_getup_without_a_way_back_is_g192_not_g110_g111_g112(write_agent):
    g = agent(write_agent, HEAD + "ON FALL FRONT -> GetUp_F\nON FALL BACK -> GetUp_B\nGetUp_B -> Stand\n")
    found = check(g)
    [d] = [d for d in found if d.code == "G192"]
    assert d.is_error and "'GetUp_F'" in d.message and "INITIAL Stand" in d.message
    assert (d.span.line, d.span.column) == (5, 18) and "GetUp_F -> Stand" in d.hint
    assert not {"G110", "G111", "G112"} & set(codes(found))      # reached by a fall: not unreachable either


def test_skills_reached_only_through_a_getup_are_reachable(write_agent):
    # GetUp_F -> Kick -> Stand: Kick is entered only after a get-up, and that is reachable
    g = agent(write_agent, HEAD + "ON FALL FRONT -> GetUp_F\nON FALL BACK -> GetUp_B\nGetUp_F -> Kick\n"
              "Kick -> Stand\nGetUp_B -> Stand\n")
    assert not [d for d in check(g) if d.is_error]
    g = agent(write_agent, HEAD + "Kick -> Stand\n" + FALLS, "u.agent")     # Kick entered from nowhere
    assert "G110" in codes(check(g))


def test_loop_getup_warns(write_agent):
    g = agent(write_agent, CASES["G193"][0])
    [d] = [d for d in check(g) if d.code == "G193"]
    assert not d.is_error and "'Turn_L'" in d.message and "must finish" in d.message and d.span.line == 5


def test_missing_front_or_back_rule_warns_at_the_agent_line(write_agent):
    g = agent(write_agent, "# a comment\n" + HEAD + "ON FALL FRONT -> GetUp_F\nGetUp_F -> Stand\n")
    [d] = [d for d in check(g) if d.code == "G194"]
    assert not d.is_error and "to the back" in d.message and d.span.line == 2 and d.source_line == "AGENT T"
    assert "ON FALL BACK -> GetUp_Back" in d.hint
    both = [d for d in check(agent(write_agent, HEAD, "none.agent")) if d.code == "G194"]
    assert sorted(d.message.split("to the ")[1].split(":")[0] for d in both) == ["back", "front"]


def test_the_agent_cli_check_shows_the_fall_warning(capsys, write_agent):
    p = write_agent(HEAD)
    assert main(["graph", "check", str(p)]) == 0                    # a warning only
    out = capsys.readouterr().out
    assert "warning[G194]" in out and "no fall rule covers a fall to the front" in out
    assert main(["graph", "check", str(p), "--werror"]) == 1


# -- the skill machine's pre-flight ---------------------------------------------------------------

@pytest.mark.parametrize("name, behaviour", [
    ("A0", "drive_ball_to_goal.toml"), ("A1", "drive_ball_to_goal_a0sc.toml"), ("A2", "drive_ball_to_goal_a2.toml"),
    ("A3", "drive_ball_to_goal_a3.toml"), ("A4", "drive_ball_to_goal_a4.toml"), ("A5", "drive_ball_to_goal_a5.toml")])
def test_library_agents_have_getups_and_a_behaviour(name, behaviour):
    g = load_agent(library_path("agents", f"{name}.agent"))
    assert [d for d in check(g) if d.is_error] == []
    assert g.getup_for("front") == "GetUp_Front" and g.getup_for("back") == "GetUp_Back"
    assert g.getups == ["GetUp_Settle", "GetUp_Front", "GetUp_Back"] and g.first_on_fall == "GetUp_Settle"
    assert g.behaviour.name == "DriveBallToGoal"
    assert g.behaviour.path.resolve() == library_path("behaviours", behaviour).resolve()
    assert runnable_diagnostics(g) == []
    assert route(g, "GetUp_Front", "Kick_L") == ["GetUp_Front", "Stand", "Kick_L"]


def test_runnable_needs_getups_and_a_behaviour(write_agent, agent_dir):
    (agent_dir / "drive.toml").write_text("# placeholder\n")
    g = agent(write_agent, "AGENT T\n" + GOOD.split("\n", 1)[1] + 'BEHAVIOUR Drive WITH "drive.toml"\n')
    assert runnable_diagnostics(g) == []                      # G130 (unused skills) is a warning
    bare = agent(write_agent, HEAD + "ON FALL FRONT -> GetUp_F\nGetUp_F -> Stand\n", "bare.agent")
    ds = runnable_diagnostics(bare)
    assert all(d.is_error for d in ds)
    assert codes(ds) == ["G195", "G196"]
    assert "fall to the back" in ds[0].message and all(d.span.line == 1 for d in ds)
    assert codes(runnable_diagnostics(bare, need_behaviour=False)) == ["G195"]
    assert "G194" in codes(check(bare))                       # in graph check, a warning only


def test_runnable_reports_no_initial_and_load_errors(write_agent):
    g = agent(write_agent, 'AGENT T\nUSE "skills.skill", "getups.skill"\nStand <-> Walk\n' + FALLS)
    ds = runnable_diagnostics(g, need_behaviour=False)
    assert codes(ds) == ["G104"] and ds[0].is_error
    bad = agent(write_agent, HEAD + "Stand -> Wlak\n" + FALLS, "bad.agent")
    assert "G101" in codes(runnable_diagnostics(bad, need_behaviour=False))
    assert [d.code for d in runnable_diagnostics(load_agent(Path("/nonexistent/x.agent")))] == ["G002"]


def test_every_getup_is_reached_by_construction(write_agent):
    # no ordinary edge enters a get-up, yet none is "unreachable": the fall rules apply everywhere
    g = agent(write_agent, GOOD)
    assert all(g.predecessors(u) == [] for u in g.getups)
    assert not [d for d in check(g) if d.is_error]


# -- routes ---------------------------------------------------------------------------------------

def test_routes_never_lead_into_a_getup(write_agent):
    g = agent(write_agent, GOOD)
    assert route(g, "GetUp_F", "Walk") == ["GetUp_F", "Stand", "Walk"]
    path, [d] = find_route(g, "Walk", "GetUp_F")
    assert path is None and d.code == "G160" and "is a get-up (ON FALL FRONT, line 5)" in d.hint
    with pytest.raises(NoRoute):
        route(g, "Stand", "GetUp_B")
    table = route_table(g)
    assert table[("GetUp_B", "Walk")] == "Stand" and ("Stand", "GetUp_B") not in table


# -- decouple -----------------------------------------------------------------------------------

def test_decouple_keeps_fall_and_behaviour_lines():
    a1 = load_agent(library_path("agents", "A1.agent"))
    res = decouple_text(a1, "WalkFront_S", "WalkFront_F")
    assert res.ok
    kept = [ln for ln in a1.file.text.splitlines() if ln.startswith(("ON FALL", "BEHAVIOUR", "GetUp_"))]
    assert len(kept) == 8 and all(ln in res.text.splitlines() for ln in kept)      # 5 ON FALL, BEHAVIOUR, 2 edges


def test_decouple_round_trip_keeps_the_rules(tmp_path):
    src = library_path("agents", "A1.agent")
    out = tmp_path / "deep" / "A2.agent"
    assert decouple(src, "WalkFront_S", "WalkFront_F", out=out).ok
    made = load_agent(out)
    assert [d for d in check(made) if d.code != "G140"] == []    # the BEHAVIOUR path is rebased too (G140: the back walk's ankle jump)
    orig = load_agent(src)
    assert {d: r.skill for d, r in made.fall_rules.items()} == {d: r.skill for d, r in orig.fall_rules.items()}
    assert made.behaviour.name == orig.behaviour.name
    assert made.behaviour.path.resolve() == orig.behaviour.path.resolve()
    assert '"../behaviours/drive_ball_to_goal.toml"' not in out.read_text()


def test_decouple_in_the_same_folder_leaves_the_lines_as_they_are(write_agent, agent_dir):
    (agent_dir / "drive.toml").write_text("# placeholder\n")
    text = GOOD + 'BEHAVIOUR Drive WITH "drive.toml"   # drives it\n'
    p = write_agent(text)
    res = decouple(p, "Walk", "Walk_FF", out=agent_dir / "new.agent")
    assert res.ok, res.diagnostics
    new = (agent_dir / "new.agent").read_text()
    for ln in text.splitlines()[4:]:
        assert ln in new.splitlines(), ln
    assert load_agent(agent_dir / "new.agent").getup_for("front") == "GetUp_F"


def test_decouple_refuses_keyword_names():
    a1 = load_agent(library_path("agents", "A1.agent"))
    for name in ("On", "Behaviour", "FALL"):
        assert decouple_text(a1, "WalkFront_S", name).diagnostics[0].code == "G180"


# -- drawings -------------------------------------------------------------------------------------

@pytest.fixture
def base(write_agent):
    return load_agent(Path(__file__).parent / "fixtures" / "base.agent")


def test_dot_draws_fall_rules_from_one_pseudo_node(base):
    dot = render(base, "dot")
    assert dot.count("__fall [") == 1 and 'label="on a fall (any skill)"' in dot
    assert '__fall -> "GetUp_F" [style=dashed' in dot and 'label="front"' in dot
    assert '__fall -> "GetUp_B" [style=dashed' in dot and 'label="back"' in dot
    no_falls = load_agent_text("AGENT T\nUSE Stand\nINITIAL Stand\nStand -> Stand\n")
    assert "__fall" not in render(no_falls, "dot")


@pytest.mark.parametrize("fmt", [f for f in FORMATS if f != "svg"])
def test_an_unknown_getup_still_draws(write_agent, fmt):
    g = agent(write_agent, CASES["G190"][0])
    text = render(g, fmt)
    if fmt == "json":
        data = json.loads(text)
        assert "GetUp_X" not in [s["name"] for s in data["skills"]]
        assert {"direction": "front", "skill": "GetUp_X", "line": 5} in data["fall_rules"]
        return
    assert "GetUp_B" in text and "on a fall (any skill)" in text
    if fmt == "dot":
        assert '__fall -> "GetUp_B"' in text and '__fall -> "GetUp_X"' not in text


def test_one_arrow_per_getup_with_all_its_directions(write_agent):
    g = agent(write_agent, HEAD + "ON FALL FRONT -> GetUp_F\nON FALL LEFT -> GetUp_F\nON FALL BACK -> GetUp_B\n"
              "GetUp_F -> Stand\nGetUp_B -> Stand\n")
    dot = render(g, "dot")
    assert dot.count('__fall -> "GetUp_F"') == 1 and 'label="front, left"' in dot


@pytest.mark.parametrize("fmt", [f for f in FORMATS if f != "svg"])
def test_every_format_shows_the_fall_rules(base, fmt):
    text = render(base, fmt)
    if fmt == "json":
        data = json.loads(text)
        assert [(r["direction"], r["skill"]) for r in data["fall_rules"]] == [("front", "GetUp_F"), ("back", "GetUp_B")]
        assert data["behaviour"] is None
        assert not any(t["to"].startswith("GetUp") for t in data["transitions"])
        return
    assert "on a fall (any skill)" in text
    if fmt in ("mermaid", "md"):
        assert 'fall_(["on a fall (any skill)"])' in text and 'fall_ -.->|"front"| s' in text
    if fmt in ("md", "html"):
        assert "ON FALL FRONT -&gt; GetUp_F" in text if fmt == "html" else "`ON FALL FRONT -> GetUp_F`" in text
        assert "any skill on a fall (FRONT)" in text


def test_fallback_svg_draws_the_fall_arrows(base):
    svg = fallback_svg(base)
    xml.dom.minidom.parseString(svg)
    assert "on a fall (any skill)" in svg and svg.count("on a fall (front) -&gt; GetUp_F") == 1
    assert svg.count('stroke="#777" stroke-dasharray="5,3"') == 2


def test_behaviour_in_the_drawings(write_agent, agent_dir):
    (agent_dir / "drive.toml").write_text("# placeholder\n")
    g = agent(write_agent, GOOD + 'BEHAVIOUR Drive WITH "drive.toml"\n')
    assert "Behaviour: `Drive (drive.toml)`" in render(g, "md")
    assert "Behaviour: <code>Drive (drive.toml)</code>" in render(g, "html")
    assert "// behaviour: Drive (drive.toml)" in render(g, "dot")


# -- stats ----------------------------------------------------------------------------------------

MACHINE_STATS = {   # the shape the skill machine writes (skilldsl.runtime.machine.stats_json)
    "agent": "Base",
    "transitions": [
        {"from": "Stand", "to": "Walk", "count": 40, "falls": 2},
        {"from": "Walk", "to": "GetUp_F", "count": 3, "falls": 0, "reason": "fall"},
        {"from": "Turn_L", "to": "GetUp_F", "count": 2, "falls": 0, "reason": "fall"},
        {"from": "Walk", "to": "GetUp_B", "count": 1, "falls": 0},          # no reason: still a fall switch
        {"from": "GetUp_F", "to": "GetUp_B", "count": 1, "falls": 0, "reason": "fall"},   # tried again
        {"from": "GetUp_F", "to": "Stand", "count": 4, "falls": 0},
    ],
    "skills": [
        {"name": "Walk", "time_s": 123.0, "share": 0.41, "entered": 40, "falls": 3},
        {"name": "Stand", "time_s": 60.0, "share": 0.2, "entered": 45, "falls": 1},
        {"name": "Turn_L", "time_s": 3.0},
    ],
}


@pytest.fixture
def stats_file(tmp_path):
    def write(data):
        p = tmp_path / "stats.json"
        p.write_text(json.dumps(data))
        return p
    return write


def test_fall_switches_and_skills_are_read_without_warnings(base, stats_file):
    stats, diags = load_stats(stats_file(MACHINE_STATS), base)
    assert diags == []
    assert isinstance(stats, Stats) and isinstance(stats, dict)
    assert set(stats) == {("Stand", "Walk"), ("GetUp_F", "Stand")}           # the ordinary transitions
    assert stats[("Stand", "Walk")]["count"] == 40
    assert set(stats.fall_switches) == {("Walk", "GetUp_F"), ("Turn_L", "GetUp_F"), ("Walk", "GetUp_B"),
                                        ("GetUp_F", "GetUp_B")}
    assert stats.getup_totals() == {"GetUp_F": 5, "GetUp_B": 2}
    assert stats.skills["Walk"] == {"time_s": 123.0, "share": 0.41, "entered": 40, "falls": 3}


def test_the_old_stats_format_still_works(base, stats_file):
    stats, diags = load_stats(stats_file({"transitions": [{"from": "Stand", "to": "Walk", "count": 2, "falls": 1}]}),
                              base)
    assert diags == [] and stats == {("Stand", "Walk"): {"count": 2, "falls": 1, "fall_rate": 0.5}}
    assert stats.fall_switches == {} and stats.skills == {}


@pytest.mark.parametrize("row,code,words", [
    ({"from": "Stand", "to": "Kick", "count": 1, "reason": "fall"}, "G171", "not a fall switch"),
    ({"from": "Nope", "to": "GetUp_F", "count": 1, "reason": "fall"}, "G171", "Nope is not a skill"),
    ({"from": "Walk", "to": "Kick", "count": 1}, "G171", "is not a transition"),
    ({"from": "Walk", "to": "GetUp_F", "count": "x", "reason": "fall"}, "G170", "count is not a number"),
    ({"from": "Walk", "to": "GetUp_F", "count": 1, "reason": 3}, "G170", "reason is not a string"),
])
def test_bad_transition_rows(base, stats_file, row, code, words):
    stats, diags = load_stats(stats_file({"transitions": [row]}), base)
    assert [d.code for d in diags] == [code] and words in diags[0].message
    if code == "G171":
        assert not stats and not stats.fall_switches


@pytest.mark.parametrize("skills,code,words", [
    ([{"name": "Nope", "share": 0.1}], "G171", "Nope is not a skill"),
    ([{"share": 0.1}], "G170", "needs a string \"name\""),
    ([{"name": "Walk", "share": "most"}], "G170", "skills[0].share is not a number"),
    ({"Walk": 1}, "G170", "\"skills\" must be a list"),
])
def test_bad_skill_rows(base, stats_file, skills, code, words):
    _, diags = load_stats(stats_file({"transitions": [], "skills": skills}), base)
    assert [d.code for d in diags] == [code] and words in diags[0].message


def test_fall_rows_without_an_agent(stats_file):
    stats, diags = load_stats(stats_file(MACHINE_STATS))
    assert diags == [] and ("Walk", "GetUp_F") in stats.fall_switches
    assert ("Walk", "GetUp_B") in stats                      # no reason, no agent: taken as a transition


@pytest.mark.parametrize("fmt", [f for f in FORMATS if f != "svg"])
def test_every_format_draws_the_new_stats(base, stats_file, fmt):
    stats, _ = load_stats(stats_file(MACHINE_STATS), base)
    text = render(base, fmt, stats)
    if fmt == "json":
        data = json.loads(text)
        assert {(s["from"], s["to"]) for s in data["fall_switches"]} == set(stats.fall_switches)
        walk = next(s for s in data["skills"] if s["name"] == "Walk")
        assert walk["stats"]["share"] == 0.41
        return
    assert "front (5 falls)" in text and "back (2 falls)" in text
    assert "41% time, 3 falls" in text and "3.0 s" in text
    if fmt == "dot":
        assert 'label="Walk\\n41% time, 3 falls"' in text and 'tooltip="entered 40 times"' in text
    if fmt == "mermaid":
        assert '"Walk<br/>41% time, 3 falls"' in text
    if fmt == "md":
        assert "| In the run |" in text and text.count("| — |") == len(base.nodes) - 3


def test_stats_without_ordinary_transitions_still_label_skills_and_getups(base, stats_file):
    only = {"transitions": [{"from": "Walk", "to": "GetUp_F", "count": 2, "reason": "fall"}],
            "skills": [{"name": "Walk", "share": 0.5, "falls": 1}]}
    stats, diags = load_stats(stats_file(only), base)
    assert diags == [] and len(stats) == 0
    dot = render(base, "dot", stats)
    assert "50% time, 1 fall" in dot and "front (2 falls)" in dot


def test_fallback_svg_draws_the_new_stats(base, stats_file):
    stats, _ = load_stats(stats_file(MACHINE_STATS), base)
    svg = fallback_svg(base, stats)
    xml.dom.minidom.parseString(svg)
    assert "41% time, 3 falls" in svg and "front (5 falls)" in svg


def test_cli_render_with_machine_stats(capsys, stats_file, tmp_path):
    base = Path(__file__).parent / "fixtures" / "base.agent"
    p = stats_file(MACHINE_STATS)
    assert main(["graph", "render", str(base), "--stats", str(p), "--format", "mermaid"]) == 0
    captured = capsys.readouterr()
    assert "G171" not in captured.err and 'fall_ -.->|"front (5 falls)"|' in captured.out
    bad = dict(MACHINE_STATS, skills=[{"name": "Walk", "falls": "many"}])
    assert main(["graph", "render", str(base), "--stats", str(stats_file(bad))]) == 2
    assert "error[G170]" in capsys.readouterr().err


@pytest.mark.skipif(__import__("shutil").which("dot") is None, reason="Graphviz's dot is not installed")
def test_svg_through_graphviz_draws_the_fall_rules(base, stats_file):
    stats, _ = load_stats(stats_file(MACHINE_STATS), base)
    svg = render(base, "svg", stats)
    assert "on a fall (any skill)" in svg and "front (5 falls)" in svg


def test_first_rule_drawing_counts_falls_into_it_and_switches_out(tmp_path, stats_file):
    """With ON FALL FIRST the falls go into its skill; the direction arrows count the switches
    from it to the get-up chosen at rest (and retries), and the legend says so."""
    text = (Path(__file__).parent / "fixtures" / "base.agent").read_text().replace(
        "ON FALL FRONT -> GetUp_F", "ON FALL FIRST -> GetUp_B\nON FALL FRONT -> GetUp_F")
    fx = Path(__file__).parent / "fixtures"
    g = load_agent_text(text, str(fx / "first.agent"), base_dir=fx)
    assert [d for d in check(g) if d.is_error] == [] and g.first_on_fall == "GetUp_B"
    rows = [{"from": "Walk", "to": "GetUp_B", "count": 3, "reason": "fall"},
            {"from": "GetUp_B", "to": "GetUp_F", "count": 2, "reason": "fall"}]
    stats, diags = load_stats(stats_file({"transitions": rows}), g)
    assert diags == []
    md = render(g, "md", stats)
    assert "first, back (3 falls)" in md and "front (2 switches)" in md
    assert "the switches from it to each get-up" in md
    assert "every fall plays GetUp_B first" in render(g, "html", stats)
