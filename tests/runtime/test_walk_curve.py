"""WalkCurve_L / WalkCurve_R (library/skills/curve.skill) on the real simulator: switched in from
the walk at a pass's end, they turn the robot the way they say while it walks on, and the walk
alone does not."""

import pytest

from skilldsl.graph.load import load_agent_text
from skilldsl.runtime.machine import SkillMachine

WALK_PARAMS = "library/agents/walk_front_s.toml"    # A1-A5's walk: the curves take its values
AGENT = f"""AGENT C
USE Stand, WalkFront_S, WalkCurve_L, WalkCurve_R
INITIAL Stand
SKILL WalkFront_S WITH "{WALK_PARAMS}"
SKILL WalkCurve_L WITH "{WALK_PARAMS}"
SKILL WalkCurve_R WITH "{WALK_PARAMS}"
Stand -> Stand
Stand <-> WalkFront_S
WalkFront_S -> WalkFront_S
WalkFront_S <-> WalkCurve_L, WalkCurve_R
WalkCurve_L -> WalkCurve_L
WalkCurve_R -> WalkCurve_R
"""
SETTLE_S, STRAIGHT, PASSES, PASS_S = 1.0, 3, 6, 0.32


@pytest.fixture(scope="module")
def agent():
    ag = load_agent_text(AGENT, "tests/runtime/test_walk_curve.py")
    errs = [d.message for d in ag.diagnostics if d.severity == "error"]
    assert not errs, errs
    return ag


def turn(world, agent, skill, seed):
    """Yaw (deg, + left) and distance ahead (m) over PASSES passes of `skill` begun after
    STRAIGHT passes of the walk, the skills played, and whether the robot fell."""
    world.reset(seed, x=0.0, y=0.0, yaw=0.0)
    world.place_ball((6.0, 5.0))
    m = SkillMachine(agent, world, seed=seed, limit_s=10)
    st = {"walk": 0, "curve": 0, "start": None, "end": None}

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
            st["curve"] += 1
            if st["curve"] >= PASSES:
                st["end"] = world.torso_pose()
                return "WalkFront_S"
        return skill

    tr = m.run(want, until_s=SETTLE_S + (STRAIGHT + PASSES + 2) * PASS_S)
    (p0, y0), (p1, y1) = st["start"], st["end"]
    ahead = float(p1[0] - p0[0])
    return (y1 - y0 + 180.0) % 360.0 - 180.0, ahead, [b for _, _, b, _ in tr.transitions], bool(tr.falls)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_curves_turn_their_way_while_walking_and_the_walk_does_not(world, agent, seed):
    left, ahead_l, played, fell_l = turn(world, agent, "WalkCurve_L", seed)
    right, ahead_r, _, fell_r = turn(world, agent, "WalkCurve_R", seed)
    straight, ahead_s, _, fell_s = turn(world, agent, "WalkFront_S", seed)
    assert not (fell_l or fell_r or fell_s)
    i = played.index("WalkCurve_L")                  # entered from the walk, at a pass's end
    assert played[i - 1] == "WalkFront_S"
    # six passes (1.92 s) with the default c_yaw 3 and A1's walk: seeds 0-3 turned +27.5 to +31.9
    # and -18.3 to -28.9 degrees when this was written, the walk alone -1.6 to +3.5
    assert left > 12.0 and right < -12.0, (left, right)
    assert abs(straight) < 8.0, straight
    # they still walk: forward at least half as far as the walk itself
    assert min(ahead_l, ahead_r) > 0.5 * ahead_s > 0.1, (ahead_l, ahead_r, ahead_s)
