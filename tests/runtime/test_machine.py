"""The skill machine on the real simulator: it switches only along the agent's transitions and
only at legal moments, routes through intermediate skills, runs the get-ups on a fall, and
records a trace that `graph render --stats` reads."""

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skilldsl.graph.load import load_agent, load_agent_text
from skilldsl.graph.render import load_stats
from skilldsl.runtime.machine import MachineError, SkillMachine

EPS = 1e-9
CYCLE = 0.02
FALLS = "USE GetUp_Front, GetUp_Back\nON FALL FRONT -> GetUp_Front\nON FALL BACK -> GetUp_Back\n" \
        "GetUp_Front -> Stand\nGetUp_Back -> Stand\n"



def agent_of(body: str, name="T"):
    ag = load_agent_text(f"AGENT {name}\n{body}", "<test>")
    errs = [d for d in ag.diagnostics if d.severity == "error"]
    assert not errs, [d.message for d in errs]
    return ag


def durations(machine):
    return {n: sum(k.wait for k in sk.keyframes) for n, sk in machine.skills.items()}


def check_trace(agent, machine, trace):
    """Every switch is an edge (or a fall rule's get-up), and a non-ANYTIME switch happens only
    at its source's legal moment: a LOOP skill at the end of a pass, a one-shot once done."""
    dur = durations(machine)
    t_enter = 0.0
    for t, a, b, reason in trace.transitions:
        if reason in ("fall", "retry", "fall, at rest"):
            assert b in agent.getups
        else:
            assert (a, b) in agent.edges, (a, b, reason)
            n = int(round((t - t_enter) / CYCLE))
            assert n >= 1 or agent.edges[(a, b)].anytime
            if not agent.edges[(a, b)].anytime:
                d = dur[a]
                if machine.skills[a].loop:
                    if d > EPS:    # a new pass begins at cycle n
                        assert math.floor((n * CYCLE + EPS) / d) > math.floor(((n - 1) * CYCLE + EPS) / d), (a, b, t, t_enter)
                else:
                    assert n * CYCLE >= d - 1e-6, (a, b, t, t_enter, d)
        t_enter = t


def test_kick_is_reached_through_stand(world):
    ag = load_agent("library/agents/A0.agent")
    world.reset(4)
    m = SkillMachine(ag, world, seed=4)
    wants = iter(["WalkFront_S"] * 20 + ["Kick_L"] * 200)
    tr = m.run(lambda v: next(wants), until_s=8.0)
    names = tr.log_text("Stand").split(", ")
    i = names.index("Kick_L")
    assert names[i - 1] == "Stand" and names[i - 2] == "WalkFront_S"
    assert any(r == "route to Kick_L" for _, a, b, r in tr.transitions if (a, b) == ("WalkFront_S", "Stand"))
    check_trace(ag, m, tr)
    assert abs(sum(tr.time_in.values()) - 8.0) < 1e-6


def test_anytime_edge_fires_mid_cycle_and_plain_edge_waits(world):
    ag = agent_of(FALLS + "USE Stand, WalkFront_S, Turn_L\nINITIAL Stand\nStand <-> WalkFront_S\n"
                  "WalkFront_S -> Turn_L ANYTIME\nTurn_L -> Stand\nStand -> Turn_L\n")
    world.reset(2)
    m = SkillMachine(ag, world, seed=2)
    d_walk = sum(k.wait for k in m.skills["WalkFront_S"].keyframes)
    t_walk = []

    def want(v):
        if v.skill == "WalkFront_S" and not t_walk:
            t_walk.append(v.time)
        return "Turn_L" if v.skill == "WalkFront_S" and v.skill_time >= 0.06 else "WalkFront_S"
    tr = m.run(want, until_s=3.0)
    sw = [t for t, a, b, _ in tr.transitions if (a, b) == ("WalkFront_S", "Turn_L")]
    assert sw, tr.transitions
    into = sw[0] - t_walk[0]
    assert into < d_walk - CYCLE          # mid-cycle: an ANYTIME edge did not wait for the pass
    check_trace(ag, m, tr)


def test_fall_runs_the_agents_getup_then_stand(world):
    ag = agent_of(FALLS + "USE Stand, WalkFront_S\nINITIAL Stand\nStand <-> WalkFront_S\n")
    world.reset(0, lying="front")
    m = SkillMachine(ag, world, seed=0)
    tr = m.run(lambda v: "WalkFront_S", until_s=12.0)
    assert tr.falls and tr.falls[0][2] == "front" and tr.falls[0][1] == "Stand"
    assert tr.transitions[0][1:] == ("Stand", "GetUp_Front", "fall")
    after = [(a, b) for _, a, b, r in tr.transitions if r not in ("fall", "retry")]
    assert ("GetUp_Front", "Stand") in after or ("GetUp_Back", "Stand") in after
    check_trace(ag, m, tr)
    stats = tr.stats(ag.name)
    assert {"agent", "transitions", "skills"} <= set(stats)
    fall_rows = [r for r in stats["transitions"] if r.get("reason") == "fall"]
    assert fall_rows and fall_rows[0]["to"] == "GetUp_Front"


@pytest.mark.parametrize("lying", ["front", "back"])
def test_on_fall_first_plays_before_the_getup_chosen_at_rest(world, lying):
    """ON FALL FIRST: every fall plays that skill first (not a get-up try), then the get-up for
    the way the robot lies once it is over; the get-up is then left for Stand as usual."""
    ag = agent_of("USE GetUp_Settle\nON FALL FIRST -> GetUp_Settle\n" + FALLS
                  + "USE Stand, WalkFront_S\nINITIAL Stand\nStand <-> WalkFront_S\n")
    assert ag.first_on_fall == "GetUp_Settle" and "GetUp_Settle" in ag.getups
    assert ag.getup_for("front") == "GetUp_Front"          # FIRST is no direction's get-up
    world.reset(0, lying=lying)
    m = SkillMachine(ag, world, seed=0)
    tr = m.run(lambda v: "Stand", until_s=14.0)
    (t0, a0, b0, r0), (t1, a1, b1, r1), (t2, a2, b2, r2) = tr.transitions[:3]
    assert (a0, b0, r0) == ("Stand", "GetUp_Settle", "fall")
    getup = {"front": "GetUp_Front", "back": "GetUp_Back"}[lying]
    assert (a1, b1, r1) == ("GetUp_Settle", getup, "fall, at rest")
    settle = sum(k.wait for k in m.skills["GetUp_Settle"].keyframes)
    assert t1 - t0 == pytest.approx(settle, abs=CYCLE + EPS)
    assert (a2, b2, r2) == (getup, "Stand", "recovered")
    assert len(tr.falls) == 1 and tr.stuck is None and not m.trial.falls.lying
    check_trace(ag, m, tr)


def test_no_getup_for_the_direction_ends_the_run(world):
    ag = agent_of("USE Stand, WalkFront_S, GetUp_Front\nON FALL FRONT -> GetUp_Front\nGetUp_Front -> Stand\n"
                  "INITIAL Stand\nStand <-> WalkFront_S\n")
    world.reset(0, lying="back")
    m = SkillMachine(ag, world, seed=0)
    tr = m.run(lambda v: "Stand", until_s=5.0)
    assert tr.stuck and "back" in tr.stuck
    assert m.time < 1.0


def test_unknown_wanted_skill_is_a_clear_error(world):
    ag = agent_of(FALLS + "USE Stand\nINITIAL Stand\nStand -> Stand\n")
    world.reset(0)
    m = SkillMachine(ag, world, seed=0)
    with pytest.raises(MachineError, match="Kick_X"):
        m.run(lambda v: "Kick_X", until_s=1.0)


def test_stats_file_draws(world, tmp_path):
    import json
    ag = load_agent("library/agents/A0.agent")
    world.reset(1)
    m = SkillMachine(ag, world, seed=1)
    wants = iter((["WalkFront_S"] * 15 + ["Turn_L"] * 15 + ["Kick_R"] * 15) * 20)
    tr = m.run(lambda v: next(wants), until_s=10.0)
    p = tmp_path / "stats.json"
    p.write_text(json.dumps(tr.stats(ag.name)))
    stats, diags = load_stats(p, ag)
    assert not [d for d in diags if d.severity == "error"]
    drawn = sum(v.get("count", 0) for v in stats.values()) + sum(v.get("count", 0) for v in stats.fall_switches.values())
    assert drawn == sum(tr.counts.values())
    assert set(stats.fall_switches) == {(a, b) for _, a, b, r in tr.transitions if r.startswith("fall")}


def test_same_seed_same_trace_per_cycle_or_segments(world):
    ag = load_agent("library/agents/A0.agent")
    out = []
    for segments in (True, False, True):
        world.reset(7)
        m = SkillMachine(ag, world, seed=7, segments=segments)
        wants = iter((["WalkFront_S"] * 12 + ["Turn_R"] * 12 + ["Side_L"] * 12) * 20)
        tr = m.run(lambda v: next(wants), until_s=6.0)
        out.append((tr.transitions, tr.falls, world.torso_pose()[0].tolist()))
    assert out[0] == out[1] == out[2]


SKILLS = ["WalkFront_S", "WalkBack_S", "Turn_L", "Turn_R", "Side_L", "Kick_L", "Kick_R"]


@st.composite
def agents_and_wishes(draw):
    chosen = draw(st.lists(st.sampled_from(SKILLS), min_size=1, max_size=4, unique=True))
    nodes = ["Stand", *chosen]
    pairs = [(a, b) for a in nodes for b in nodes]
    edges = draw(st.lists(st.tuples(st.sampled_from(pairs), st.booleans()), min_size=1, max_size=12,
                          unique_by=lambda e: e[0]))
    lines = [f"USE {', '.join(nodes)}", "INITIAL Stand"]
    lines += [f"{a} -> {b}{' ANYTIME' if any_ else ''}" for (a, b), any_ in edges]
    wishes = draw(st.lists(st.sampled_from(nodes), min_size=1, max_size=30))
    hold = draw(st.integers(1, 8))
    return "\n".join(lines) + "\n", wishes, hold


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(agents_and_wishes(), st.integers(0, 1000))
def test_property_switches_are_edges_at_legal_moments(world, case, seed):
    body, wishes, hold = case
    ag = agent_of(FALLS + body)
    wishes = [w for w in wishes if w in ag.nodes] or [ag.initial]   # a USEd skill without edges is no node
    world.reset(seed)
    m = SkillMachine(ag, world, seed=seed)
    calls = [0]

    def want(v):
        calls[0] += 1
        return wishes[(calls[0] // hold) % len(wishes)]
    tr = m.run(want, until_s=3.0)
    check_trace(ag, m, tr)
    assert abs(sum(tr.time_in.values()) - m.time) < 1e-6
