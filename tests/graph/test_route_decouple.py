from pathlib import Path

import pytest

from skilldsl.graph import NoRoute, check, find_route, load_agent, next_skill, route, route_table
from skilldsl.graph.decouple import decouple, decouple_text, params_file_name
from skilldsl.lang.paramfile import read_params
from skilldsl.resources import library_path

AGENTS = library_path("agents")


@pytest.fixture(scope="module")
def a2():
    return load_agent(AGENTS / "A2.agent")


def test_fast_walk_to_turn_passes_through_slow_walk(a2):
    assert route(a2, "WalkFront_F", "Turn_L") == ["WalkFront_F", "WalkFront_S", "Turn_L"]
    assert next_skill(a2, "WalkFront_F", "Turn_L") == "WalkFront_S"


def test_kick_only_from_stand(a2):
    # the walk stops through WalkStop on its way into Stand (the library's A2 comes from A0sc)
    assert route(a2, "WalkFront_F", "Kick_L") == ["WalkFront_F", "WalkFront_S", "WalkStop", "Stand", "Kick_L"]
    assert route(a2, "Kick_R", "WalkFront_F") == ["Kick_R", "Stand", "WalkFront_S", "WalkFront_F"]


def test_every_route_is_legal_and_shortest(a2):
    import networkx as nx
    g = a2.graph
    getups = set(a2.getups)
    assert getups == {"GetUp_Settle", "GetUp_Front", "GetUp_Back"}
    for a in a2.nodes:
        if a == a2.first_on_fall:         # left for the get-up chosen at rest, not by a route
            continue
        for b in a2.nodes:
            if b in getups and a != b:    # entered on a fall only (ON FALL), never by a route
                with pytest.raises(NoRoute):
                    route(a2, a, b)
                continue
            path = route(a2, a, b)
            assert path[0] == a and path[-1] == b
            assert all((u, v) in a2.edges for u, v in zip(path, path[1:]))
            if a != b:
                assert len(path) - 1 == nx.shortest_path_length(g, a, b)


def test_same_skill_keeps_running(a2):
    assert route(a2, "Stand", "Stand") == ["Stand"]
    assert next_skill(a2, "Kick_L", "Kick_L") == "Kick_L"


def test_no_route_is_a_located_error(write_agent):
    p = write_agent('AGENT T\nUSE "skills.skill"\nINITIAL Stand\nStand <-> Walk\nStand -> Kick\nKick -> Stand\n'
                    "Turn_L <-> Turn_R\n")
    g = load_agent(p)
    with pytest.raises(NoRoute) as exc:
        route(g, "Stand", "Turn_L")
    d = exc.value.diagnostic
    assert d.code == "G160" and d.span.line == 7 and "no route from Stand to Turn_L" in d.message
    path, diags = find_route(g, "Stand", "Trun_L")
    assert path is None and diags[0].code == "G101" and "Turn_L" in diags[0].hint


def test_route_table_matches_next_skill(a2):
    table = route_table(a2)
    assert table[("WalkFront_F", "Turn_R")] == "WalkFront_S"
    assert all(table[(a, b)] == next_skill(a2, a, b) for (a, b) in table)


def signature(agent):
    """The graph of an agent (its behaviour's file name aside: decouple leaves the behaviour line
    alone, and the library's A2 and A4 read behaviour files that give the new skill its role)."""
    return (agent.initial,
            {n: (node.template, node.own_params, node.loop) for n, node in agent.nodes.items()},
            {k: e.anytime for k, e in agent.edges.items()},
            sorted((r.kind, r.skill.text, tuple(x.text for x in r.allowed)) for r in agent.rules),
            {d: r.skill for d, r in agent.fall_rules.items()},
            agent.behaviour.name if agent.behaviour else None)


def test_decouple_of_a1_gives_a2(tmp_path):
    res = decouple(AGENTS / "A1.agent", "WalkFront_S", "WalkFront_F", out=tmp_path / "A2.agent")
    assert res.ok, res.diagnostics
    made = load_agent(tmp_path / "A2.agent")
    assert [d for d in check(made) if d.code != "G140"] == []     # G140: the back walk's ankle jump (docs/agents.md)
    assert signature(made) == signature(load_agent(AGENTS / "A2.agent"))
    # the fast walk starts from a copy of the slow walk's current values
    values, diags = read_params(tmp_path / "walk_front_f.toml")
    a1 = load_agent(AGENTS / "A1.agent")
    slow = a1.nodes["WalkFront_S"]
    assert not diags and values == dict(zip(slow.loaded.template.params.names,
                                            slow.loaded.template.params.vector(slow.params)))
    assert made.nodes["WalkFront_F"].compiled.keyframes == tuple(
        k for k in made.nodes["WalkFront_S"].compiled.keyframes)


def test_decouple_of_a3_gives_a4(tmp_path):
    res = decouple(AGENTS / "A3.agent", "WalkBack_S", "WalkBack_F", out=tmp_path / "A4.agent")
    assert res.ok
    assert signature(load_agent(tmp_path / "A4.agent")) == signature(load_agent(AGENTS / "A4.agent"))


def test_decouple_keeps_comments_and_layout():
    a1 = load_agent(AGENTS / "A0.agent")
    res = decouple_text(a1, "WalkFront_S", "WalkFront_F")
    old, new = a1.file.text.splitlines(), res.text.splitlines()
    added = [ln for ln in new if ln not in old]
    assert added == ['SKILL WalkFront_F = WalkFront_S WITH "walk_front_f.toml"',
                     "WalkFront_S -> WalkFront_S, WalkFront_F",
                     "WalkFront_F -> WalkFront_S, WalkFront_F",
                     "REQUIRE WalkFront_F ONLY_VIA WalkFront_S"]
    assert [ln for ln in old if ln not in new] == ["WalkFront_S -> WalkFront_S"]


def test_decouple_without_an_edge_line_adds_one(write_agent):
    p = write_agent('AGENT T\nUSE "skills.skill"\nINITIAL Stand\nStand <-> Walk  # both ways\n')
    res = decouple_text(load_agent(p), "Walk", "Walk_F")
    g = load_agent(write_agent(res.text, "new.agent"))
    assert {("Walk", "Walk_F"), ("Walk_F", "Walk"), ("Walk_F", "Walk_F")} <= set(g.edges)
    assert "Stand <-> Walk  # both ways" in res.text
    assert {d.code for d in check(g)} == {"G130", "G194"}   # Turn_L, Turn_R, Kick unused; no fall rules


def test_decouple_refuses_bad_requests(tmp_path):
    a1 = load_agent(AGENTS / "A1.agent")
    assert decouple_text(a1, "WalkFrnt_S", "X").diagnostics[0].code == "G101"
    assert decouple_text(a1, "WalkFront_S", "Stand").diagnostics[0].code == "G102"
    assert decouple_text(a1, "WalkFront_S", "9lives").diagnostics[0].code == "G180"
    out = tmp_path / "A2.agent"
    assert decouple(AGENTS / "A1.agent", "WalkFront_S", "WalkFront_F", out=out).ok
    again = decouple(AGENTS / "A1.agent", "WalkFront_S", "WalkFront_F", out=out)
    assert not again.ok and again.diagnostics[0].code == "G181"
    assert decouple(AGENTS / "A1.agent", "WalkFront_S", "WalkFront_F", out=out, force=True).ok


def test_decouple_into_another_folder_rebases_paths(tmp_path):
    out = tmp_path / "deep" / "A2.agent"
    assert decouple(AGENTS / "A1.agent", "WalkFront_S", "WalkFront_F", out=out).ok
    assert [d for d in check(load_agent(out)) if d.code != "G140"] == []


def test_params_file_name():
    assert params_file_name("WalkFront_F") == "walk_front_f.toml"
    assert params_file_name("Kick_L") == "kick_l.toml"


def test_decouple_refuses_to_break_a_rule():
    a2 = load_agent(AGENTS / "A2.agent")
    res = decouple_text(a2, "WalkFront_F", "WalkFront_FF")    # WalkFront_F is ONLY_VIA WalkFront_S
    assert not res.ok and res.text is None
    codes = [d.code for d in res.diagnostics]
    assert "G121" in codes and codes[-1] == "G183"


@pytest.mark.parametrize("first", ["Walk", "Turn_L"])
def test_ties_go_to_the_transition_written_first(write_agent, first):
    other = "Turn_L" if first == "Walk" else "Walk"
    p = write_agent(f'AGENT T\nUSE "skills.skill"\nINITIAL Stand\nStand -> {first}\nStand -> {other}\n'
                    f"{other} -> Kick\n{first} -> Kick\nKick -> Turn_R\n")
    g = load_agent(p)
    assert route(g, "Stand", "Kick") == ["Stand", first, "Kick"]          # two of length 2: the first edge out
    assert route(g, "Stand", "Turn_R") == ["Stand", first, "Kick", "Turn_R"]
    assert route_table(g)[("Stand", "Turn_R")] == first
    assert g.successors("Stand") == [first, other] and g.predecessors("Kick") == [other, first]
    assert g.successors("Turn_R") == [] and g.predecessors("Nope") == []


def test_routes_follow_the_edges_as_loaded(write_agent):
    g = load_agent(write_agent('AGENT T\nUSE "skills.skill"\nINITIAL Stand\nStand -> Walk\nWalk -> Kick\n'))
    assert route(g, "Stand", "Kick") == ["Stand", "Walk", "Kick"]
    assert find_route(g, "Kick", "Stand")[1][0].hint == "Kick has no transition to another skill"
    assert find_route(g, "Walk", "Stand")[1][0].hint == "from Walk the agent can reach Kick"
    assert find_route(g, "Kick", "Walk")[1][0].hint == "Kick has no transition to another skill; " \
        "Walk is entered only from Stand"
