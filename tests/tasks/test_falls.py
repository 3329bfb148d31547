"""The fall test (skilldsl/tasks/falls.py): falls of both directions, the machine's recovery, and
(slow) the get-ups' one-try success from realistic falls on held-out seeds."""

import math

import pytest

from skilldsl import lang  # noqa: F401  (skill.py needs the front end imported first)
from skilldsl.tasks import falls as F

HELD_OUT = range(100, 130)          # the get-ups were tuned on falls from seeds 1000-1059




def test_seeds_parse():
    assert F.parse_seeds("0-3,7") == [0, 1, 2, 3, 7]
    assert F.parse_seeds("100-101") == [100, 101]


def test_falls_of_both_directions_and_a_getup_to_upright(world, skills):
    falls = [F.fall_in(world, skills, s, "Stand") for s in range(6)]
    assert all(f is not None for f in falls)
    dirs = {f.direction for f in falls}
    assert dirs == {"front", "back"}, [(f.seed, f.direction) for f in falls]
    for f in falls:
        assert f.pushes >= 1 and not f.natural and f.skill == "Stand" and f.t > F.LEAD_IN
    back = next(f for f in falls if f.direction == "back")
    r = F.get_up(world, skills, back)
    assert r.getup == "GetUp_Back" and r.up and r.tries == 1
    assert 0 < r.up_after <= skills[F.FIRST].duration + skills["GetUp_Back"].duration + 0.5 + 1e-9
    pos, _ = world.torso_pose()
    assert pos[2] > 0.8 * world.robot.standing_torso_z
    # the same fall twice gives the same result (the state and the noise stream travel with it)
    assert F.get_up(world, skills, back).up_after == r.up_after


def test_sequence_cases_play_several_skills(world, skills):
    plan, _ = F.case_plan(3, "sequence", skills)
    moves = [n for n, _ in plan if n != "Stand"]
    assert len(moves) >= 3 and all(n in F.SKILLS for n in moves)
    assert all(s == F.BETWEEN for n, s in plan if n == "Stand")


def test_the_recovery_is_the_skill_machines(world, skills):
    """Shoves during A0's Stand, run by the skill machine: from the state of the fall cycle, the
    fall test's get_up plays the get-up the machine chose, takes as many tries, and the
    machine leaves the get-up for Stand when the get-up's keyframes are done."""
    from skilldsl.graph.load import load_agent_text
    from skilldsl.runtime.episode import cycles_to_done
    from skilldsl.runtime.machine import SkillMachine
    ag = load_agent_text(open("library/agents/A0.agent").read(), "library/agents/A0.agent",
                         base_dir="library/agents")
    seen = set()
    for seed, dv in ((0, [-0.9, 0, 0]), (1, [0.9, 0, 0]), (2, [0, 0.9, 0])):
        world.reset(seed)
        m = SkillMachine(ag, world, seed=seed)
        state = {"pushed": False, "fall": None}

        def watch(mach, ob):
            if not state["pushed"] and mach.time >= 1.0:
                world.push(dv)
                state["pushed"] = True
            elif state["pushed"] and state["fall"] is None and mach.phase is None and mach.trial.falls.lying:
                t = mach.trial       # the stretch that ended at the fall cycle, before the machine acts on it
                state["fall"] = F.Fall(seed, "Stand", mach.current, t.falls.direction, mach.time, False, 1, 0.0,
                                       t.k, t.command.copy(), t.desired.copy(), world.snapshot())
            return False
        tr = m.run(lambda v: "Stand", until_s=20.0, on_segment=watch)
        fall = state["fall"]
        assert fall is not None and tr.falls, tr.transitions
        # A0's ON FALL FIRST rule: GetUp_Settle at the fall, then the get-up for the way it lies at rest
        t_fall, _, first, why = tr.transitions[0]
        assert why == "fall" and first == F.FIRST == ag.first_on_fall and t_fall == pytest.approx(fall.t)
        t_rest, a, g, why = tr.transitions[1]
        settle_s = cycles_to_done(m.skills[first], m.cycle) * m.cycle
        assert (a, why) == (first, "fall, at rest") and t_rest == pytest.approx(t_fall + settle_s)
        r = F.get_up(world, m.skills, fall)
        assert r.getup == g
        seen.add(g)
        tries = sum(1 for _, _, _, why in tr.transitions if why in ("fall, at rest", "retry"))
        assert r.tries == (tries if tr.stuck is None else 0)
        if r.tries == 1:
            t_up = next(t for t, a, b, why in tr.transitions if why == "recovered")
            assert t_up == pytest.approx(t_rest + cycles_to_done(m.skills[g], m.cycle) * m.cycle)
    assert seen == {"GetUp_Front", "GetUp_Back"}


@pytest.mark.slow
def test_getups_succeed_in_29_of_30_from_realistic_falls(world, skills):
    res = F.measure(world, skills, HELD_OUT, retries=False)
    s = F.summary(res)
    for d in ("front", "back"):
        row = s["by_direction"][d]
        assert row["falls"] >= 30, s
        assert row["up_one_try"] >= math.ceil(29 / 30 * row["falls"]), (d, row, s["failures"])
    # and per side (A0's ON FALL FIRST: the get-up chosen once the robot is at rest)
    for side in ("left (sideways)", "right (sideways)"):
        row = s["by_side"][side]
        assert row["falls"] >= 30, s["by_side"]
        assert row["up_one_try"] >= math.ceil(29 / 30 * row["falls"]), (side, row)


@pytest.mark.slow
def test_choosing_the_getup_at_rest_beats_choosing_it_while_falling(world, skills):
    """The same held-out falls, the get-up chosen at the fall cycle (no FIRST skill): the
    sideways falls to the left are where that loses (docs/skills.md, "Settle first")."""
    falls = F.collect(world, skills, HELD_OUT, ("Side_L",))
    at_rest = F.summary(F.measure(world, skills, (), falls=falls, retries=False))
    falling = F.summary(F.measure(world, skills, (), falls=falls, retries=False, first=None))
    assert at_rest["all"]["up_one_try"] > falling["all"]["up_one_try"], (at_rest["all"], falling["all"])
