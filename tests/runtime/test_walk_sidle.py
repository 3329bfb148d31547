"""WalkSidle_L / WalkSidle_R (library/skills/sidle.skill) on the real simulator: switched in from
the walk at a pass's end, they move the robot sideways the way they say while it walks on, with
its heading kept, and the walk alone does not."""

import pytest

from skilldsl.graph.load import load_agent_text
from skilldsl.runtime.machine import SkillMachine

WALK_PARAMS = "library/agents/walk_front_s.toml"    # A1-A5's walk: the sidles take its values
AGENT = f"""AGENT S
USE Stand, WalkFront_S, WalkSidle_L, WalkSidle_R
INITIAL Stand
SKILL WalkFront_S WITH "{WALK_PARAMS}"
SKILL WalkSidle_L WITH "{WALK_PARAMS}"
SKILL WalkSidle_R WITH "{WALK_PARAMS}"
Stand -> Stand
Stand <-> WalkFront_S
WalkFront_S -> WalkFront_S
WalkFront_S <-> WalkSidle_L, WalkSidle_R
WalkSidle_L -> WalkSidle_L
WalkSidle_R -> WalkSidle_R
"""
SETTLE_S, STRAIGHT, PASSES, PASS_S = 1.0, 3, 6, 0.32


@pytest.fixture(scope="module")
def agent():
    ag = load_agent_text(AGENT, "tests/runtime/test_walk_sidle.py")
    errs = [d.message for d in ag.diagnostics if d.severity == "error"]
    assert not errs, errs
    return ag


def sidle(world, agent, skill, seed):
    """(metres ahead, metres to the left, yaw change in degrees) over PASSES passes of `skill`
    begun after STRAIGHT passes of the walk, in the robot's frame at their start; the skills
    played; whether the robot fell."""
    import math
    world.reset(seed, x=0.0, y=0.0, yaw=0.0)
    world.place_ball((6.0, 5.0))
    m = SkillMachine(agent, world, seed=seed, limit_s=10)
    st = {"walk": 0, "n": 0, "start": None, "end": None}

    def want(v):
        if v.time < SETTLE_S or st["end"] is not None:
            return "Stand" if st["end"] is None else "WalkFront_S"
        if st["start"] is None:
            if v.skill == "WalkFront_S":
                st["walk"] += 1
                if st["walk"] >= STRAIGHT:
                    st["start"] = world.torso_pose()
                    return skill
            return "WalkFront_S"
        if v.skill == skill:
            st["n"] += 1
            if st["n"] >= PASSES:
                st["end"] = world.torso_pose()
                return "WalkFront_S"
        return skill

    tr = m.run(want, until_s=SETTLE_S + (STRAIGHT + PASSES + 2) * PASS_S)
    (p0, y0), (p1, y1) = st["start"], st["end"]
    c, s = math.cos(math.radians(y0)), math.sin(math.radians(y0))
    dx, dy = float(p1[0] - p0[0]), float(p1[1] - p0[1])
    return (c * dx + s * dy, -s * dx + c * dy, (y1 - y0 + 180.0) % 360.0 - 180.0,
            [b for _, _, b, _ in tr.transitions], bool(tr.falls))


@pytest.mark.parametrize("seed", [0, 1])
def test_the_sidles_step_their_way_while_walking_and_keep_the_heading(world, agent, seed):
    ahead_l, left_l, yaw_l, played, fell_l = sidle(world, agent, "WalkSidle_L", seed)
    ahead_r, left_r, yaw_r, _, fell_r = sidle(world, agent, "WalkSidle_R", seed)
    ahead_s, left_s, _, _, fell_s = sidle(world, agent, "WalkFront_S", seed)
    assert not (fell_l or fell_r or fell_s)
    i = played.index("WalkSidle_L")                  # entered from the walk, at a pass's end
    assert played[i - 1] == "WalkFront_S"
    # six passes (1.92 s) with the default s_roll 6 and A1's walk: seeds 0-7 moved +0.21 and
    # -0.20 m sideways when this was written (the walk alone -0.02), turning +2.6 and -6.4 degrees
    assert left_l > 0.1 and left_r < -0.1, (left_l, left_r)
    assert abs(left_s) < 0.08, left_s
    assert abs(yaw_l) < 12.0 and abs(yaw_r) < 12.0, (yaw_l, yaw_r)
    # and walk on: forward at least 80% as far as the walk itself
    assert min(ahead_l, ahead_r) > 0.8 * ahead_s > 0.1, (ahead_l, ahead_r, ahead_s)
