"""Fixtures the runtime tests share. `after_walk`: the protocol of the walk-variant tests
(test_walk_curve.py, test_walk_sidle.py): from a settled Stand, WalkFront_S for `straight`
passes, then `skill` for `passes` passes, entered at a pass's end as the behaviour switches, then
the walk again. `walk_variants_agent`: the agent of the walk and two variants of it (the curves,
the sidles), every walk reading A1-A5's walk values, loaded with no error."""

import pytest

from skilldsl.graph.load import load_agent_text
from skilldsl.runtime.machine import SkillMachine

SETTLE_S, STRAIGHT, PASSES, PASS_S = 1.0, 3, 6, 0.32


def _after_walk(world, agent, skill, seed, settle_s=SETTLE_S, straight=STRAIGHT, passes=PASSES):
    """((position, yaw) at the start of `skill`'s first pass, the same at the end of its last,
    the skills played in order, whether the robot fell)."""
    world.reset(seed, x=0.0, y=0.0, yaw=0.0)
    world.place_ball((6.0, 5.0))                   # out of the way
    m = SkillMachine(agent, world, seed=seed, limit_s=10)
    st = {"walk": 0, "n": 0, "start": None, "end": None}

    def want(v):
        if v.time < settle_s or st["end"] is not None:
            return "Stand" if st["end"] is None else "WalkFront_S"
        if st["start"] is None:
            if v.skill == "WalkFront_S":
                st["walk"] += 1
                if st["walk"] >= straight:
                    st["start"] = world.torso_pose()
                    return skill
            return "WalkFront_S"
        if v.skill == skill:
            st["n"] += 1
            if st["n"] >= passes:
                st["end"] = world.torso_pose()
                return "WalkFront_S"
        return skill

    tr = m.run(want, until_s=settle_s + (straight + passes + 2) * PASS_S)
    return st["start"], st["end"], [b for _, _, b, _ in tr.transitions], bool(tr.falls)


@pytest.fixture
def after_walk():
    return _after_walk


WALK_PARAMS = "library/agents/walk_front_s.toml"    # A1-A5's walk: its variants take its values
AGENT = """AGENT W
USE Stand, WalkFront_S, {left}, {right}
INITIAL Stand
SKILL WalkFront_S WITH "{walk}"
SKILL {left} WITH "{walk}"
SKILL {right} WITH "{walk}"
Stand -> Stand
Stand <-> WalkFront_S
WalkFront_S -> WalkFront_S
WalkFront_S <-> {left}, {right}
{left} -> {left}
{right} -> {right}
"""


@pytest.fixture(scope="module")
def walk_variants_agent():
    def load(left: str, right: str, where: str):
        ag = load_agent_text(AGENT.format(left=left, right=right, walk=WALK_PARAMS), where)
        errs = [d.message for d in ag.diagnostics if d.severity == "error"]
        assert not errs, errs
        return ag
    return load
