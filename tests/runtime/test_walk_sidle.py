"""WalkSidle_L / WalkSidle_R (library/skills/sidle.skill) on the real simulator: switched in from
the walk at a pass's end, they move the robot sideways the way they say while it walks on, with
its heading kept, and the walk alone does not."""

import math

import pytest


@pytest.fixture(scope="module")
def agent(walk_variants_agent):
    return walk_variants_agent("WalkSidle_L", "WalkSidle_R", "tests/runtime/test_walk_sidle.py")


def sidle(after_walk, world, agent, skill, seed):
    """(metres ahead, metres to the left, yaw change in degrees) over the passes of `skill` begun
    after the walk's (conftest.py, after_walk), in the robot's frame at their start; the skills
    played; whether the robot fell."""
    (p0, y0), (p1, y1), played, fell = after_walk(world, agent, skill, seed)
    c, s = math.cos(math.radians(y0)), math.sin(math.radians(y0))
    dx, dy = float(p1[0] - p0[0]), float(p1[1] - p0[1])
    return c * dx + s * dy, -s * dx + c * dy, (y1 - y0 + 180.0) % 360.0 - 180.0, played, fell


@pytest.mark.parametrize("seed", [0, 1])
def test_the_sidles_step_their_way_while_walking_and_keep_the_heading(after_walk, world, agent, seed):
    ahead_l, left_l, yaw_l, played, fell_l = sidle(after_walk, world, agent, "WalkSidle_L", seed)
    ahead_r, left_r, yaw_r, _, fell_r = sidle(after_walk, world, agent, "WalkSidle_R", seed)
    ahead_s, left_s, _, _, fell_s = sidle(after_walk, world, agent, "WalkFront_S", seed)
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
