"""The fall test (skilldsl/tasks/falls.py): falls of both directions, the machine's recovery, and
(slow) the get-ups' one-try success from realistic falls on held-out seeds."""

import math

import pytest

from skilldsl import lang  # noqa: F401  (skill.py needs the front end imported first)
from skilldsl.tasks import falls as F

HELD_OUT = range(100, 130)          # the get-ups were tuned on falls from seeds 1000-1059


@pytest.fixture(scope="module")
def world():
    from skilldsl.sim import Simulator
    return Simulator(robot_type=0, noise=True)


@pytest.fixture(scope="module")
def skills():
    from skilldsl.sim.load import library_skills
    return library_skills(0)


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
    assert 0 < r.up_after <= skills["GetUp_Back"].duration + 0.5 + 1e-9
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
    """A shove during A0's Stand, run by the skill machine: the fall test's get_up from the
    state of the fall cycle takes as many tries as the machine did, and is up when it is."""
    from skilldsl.graph.load import load_agent_text
    from skilldsl.runtime.machine import SkillMachine
    ag = load_agent_text(open("library/agents/A0.agent").read(), "library/agents/A0.agent",
                         base_dir="library/agents")
    for seed in (0, 2):
        world.reset(seed)
        m = SkillMachine(ag, world, seed=seed)
        caught = []

        def watch(mach, ob):
            if not caught and mach.time >= 1.0 and not getattr(watch, "pushed", False):
                world.push([-0.9 if seed == 0 else 0.0, 0.9 if seed == 2 else 0.0, 0.0])
                watch.pushed = True
            elif getattr(watch, "pushed", False) and not caught and mach.phase is None and mach.trial.falls.lying:
                t = mach.trial
                caught.append(F.Fall(seed, "Stand", mach.current, t.falls.direction, mach.time, False, 1, 0.0,
                                     t.k, t.command.copy(), t.desired.copy(), world.snapshot()))
            return False
        watch.pushed = False
        tr = m.run(lambda v: "Stand", until_s=40.0, on_segment=watch)
        assert caught and tr.falls, tr.transitions
        tries = sum(1 for _, _, _, r in tr.transitions if r in ("fall", "retry"))
        r = F.get_up(world, m.skills, caught[0])
        if tr.stuck is None:
            assert r.tries == tries
        else:
            assert r.tries == 0
        assert r.getup == tr.transitions[0][2]


@pytest.mark.slow
def test_getups_succeed_in_29_of_30_from_realistic_falls(world, skills):
    res = F.measure(world, skills, HELD_OUT, retries=False)
    s = F.summary(res)
    for d in ("front", "back"):
        row = s["by_direction"][d]
        assert row["falls"] >= 30, s
        assert row["up_one_try"] >= math.ceil(29 / 30 * row["falls"]), (d, row, s["failures"])
