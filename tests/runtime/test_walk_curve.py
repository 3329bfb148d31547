"""WalkCurve_L / WalkCurve_R (library/skills/curve.skill) on the real simulator: switched in from
the walk at a pass's end, they turn the robot the way they say while it walks on, and the walk
alone does not."""

import pytest


@pytest.fixture(scope="module")
def agent(walk_variants_agent):
    return walk_variants_agent("WalkCurve_L", "WalkCurve_R", "tests/runtime/test_walk_curve.py")


def turn(after_walk, world, agent, skill, seed):
    """Yaw (deg, + left) and distance ahead (m) over the passes of `skill` begun after the walk's
    (conftest.py, after_walk), the skills played, and whether the robot fell."""
    (p0, y0), (p1, y1), played, fell = after_walk(world, agent, skill, seed)
    return (y1 - y0 + 180.0) % 360.0 - 180.0, float(p1[0] - p0[0]), played, fell


@pytest.mark.parametrize("seed", [0, 1])
def test_the_curves_turn_their_way_while_walking_and_the_walk_does_not(after_walk, world, agent, seed):
    left, ahead_l, played, fell_l = turn(after_walk, world, agent, "WalkCurve_L", seed)
    right, ahead_r, _, fell_r = turn(after_walk, world, agent, "WalkCurve_R", seed)
    straight, ahead_s, _, fell_s = turn(after_walk, world, agent, "WalkFront_S", seed)
    assert not (fell_l or fell_r or fell_s)
    i = played.index("WalkCurve_L")                  # entered from the walk, at a pass's end
    assert played[i - 1] == "WalkFront_S"
    # six passes (1.92 s) with the default c_yaw 3 and A1's walk: seeds 0-3 turned +27.5 to +31.9
    # and -18.3 to -28.9 degrees when this was written, the walk alone -1.6 to +3.5
    assert left > 12.0 and right < -12.0, (left, right)
    assert abs(straight) < 8.0, straight
    # they still walk: forward at least half as far as the walk itself
    assert min(ahead_l, ahead_r) > 0.5 * ahead_s > 0.1, (ahead_l, ahead_r, ahead_s)
