"""WalkStop (library/skills/stop.skill) on the real simulator: routed between the walk and Stand,
it stops the robot square. Without it every stop of WalkFront_S coasts round to the left in the
Stand after it (docs/results/issue10/quanta.py: 13-20 degrees)."""

import pytest

from skilldsl.graph.load import load_agent_text
from skilldsl.runtime.machine import SkillMachine

WALK_PARAMS = "library/agents/walk_front_s.toml"    # A1-A5's walk
BASE = f"""USE Stand, WalkFront_S{{use}}
INITIAL Stand
SKILL WalkFront_S WITH "{WALK_PARAMS}"
Stand -> Stand
Stand -> WalkFront_S
WalkFront_S -> WalkFront_S
{{stop}}
"""
WITH_STOP = BASE.format(use=", WalkStop", stop="WalkFront_S -> WalkStop\nWalkStop -> Stand")
WITHOUT = BASE.format(use="", stop="WalkFront_S -> Stand")
SETTLE_S, PASSES, PASS_S, AFTER_S = 1.0, 1, 0.32, 1.5


def agent_of(body, name):
    ag = load_agent_text(f"AGENT {name}\n{body}", "tests/runtime/test_walk_stop.py")
    errs = [d.message for d in ag.diagnostics if d.severity == "error"]
    assert not errs, errs
    return ag


def coast(world, agent, seed):
    """Yaw (deg) the robot turns from the end of the walk's last pass to AFTER_S later, the
    skills it played, and whether it fell."""
    world.reset(seed, x=0.0, y=0.0, yaw=0.0)
    world.place_ball((6.0, 5.0))
    m = SkillMachine(agent, world, seed=seed, limit_s=10)
    st = {"n": 0, "yaw": None}

    def want(v):
        if v.time < SETTLE_S:
            return "Stand"
        if v.skill == "WalkFront_S":
            st["n"] += 1
            if st["n"] >= PASSES:
                if st["yaw"] is None:
                    st["yaw"] = world.torso_pose()[1]
                return "Stand"
            return "WalkFront_S"
        return "WalkFront_S" if st["yaw"] is None else "Stand"

    tr = m.run(want, until_s=SETTLE_S + (PASSES + 1) * PASS_S + AFTER_S)
    d = (world.torso_pose()[1] - st["yaw"] + 180.0) % 360.0 - 180.0
    return d, [b for _, _, b, _ in tr.transitions], bool(tr.falls)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_stop_is_routed_and_stops_the_robot_squarer_than_stand(world, seed):
    with_stop, without = agent_of(WITH_STOP, "S"), agent_of(WITHOUT, "D")
    y_stop, played, fell = coast(world, with_stop, seed)
    y_direct, played_direct, fell_direct = coast(world, without, seed)
    assert not fell and not fell_direct
    # asked for Stand at the end of a pass, the machine goes through WalkStop
    i = played.index("WalkStop")
    assert played[i - 1] == "WalkFront_S" and played[i + 1] == "Stand"
    assert "WalkStop" not in played_direct
    # after one pass of the library's walk (A1's, the progression from A0sc): 16-23 degrees of
    # coast to the left straight into Stand, 3-9 through the stop (seeds 0-5, measured on
    # 2026-12-23; the earlier A1's walk: 22-25 and 0-10)
    assert y_direct > 15.0
    assert abs(y_stop) < 10.0 and abs(y_stop) < y_direct - 5.0, (y_stop, y_direct)
