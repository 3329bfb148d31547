"""DriveBallToGoal.decide on constructed percepts: pure logic, no simulator."""

import math
from types import SimpleNamespace

import pytest

from skilldsl.behaviours import AIM, Percept, load_behaviour

A0 = ["Stand", "WalkFront_S", "WalkBack_S", "Turn_L", "Turn_R", "Side_L", "Side_R", "Kick_L", "Kick_R"]


def view(skill="WalkFront_S", done=False, lying=False, t=0.0):
    return SimpleNamespace(time=t, skill=skill, skill_time=0.0, done=done, lying=lying)


def pct(x, y, yaw, ball, age=0.0, t=0.0):
    return Percept(t, x, y, yaw, ball, age == 0.0 and ball is not None, age)


@pytest.fixture
def beh():
    spec, diags = load_behaviour(None, A0)
    b = spec.build(None, {"settle_s": 0.0})     # the rule alone; test_settle has the Stand in between
    b.reset(0)
    return b


@pytest.fixture
def beh_fast():
    spec, _ = load_behaviour(None, A0 + ["WalkFront_F"])
    spec.skills["walk_front_fast"] = "WalkFront_F"
    return spec.build(None)


def kick_position(b, ball, foot="left"):
    """The robot's centre for a kick of `ball` towards the goal with `foot`."""
    bx, by = ball
    ux, uy = AIM[0] - bx, AIM[1] - by
    n = math.hypot(ux, uy)
    ux, uy = ux / n, uy / n
    fy = b.p["kick_ball_y"] * (1 if foot == "left" else -1)
    return bx - b.p["kick_ball_x"] * ux + fy * uy, by - b.p["kick_ball_x"] * uy - fy * ux, math.degrees(math.atan2(uy, ux))


def test_ball_far_ahead_walks_to_it(beh):
    assert beh.decide_on(view(), pct(0, 0, 0, (3.0, 0.0))) == "WalkFront_S"
    assert beh.state == "approach"


def test_fast_walk_only_far_and_on_course(beh_fast):
    assert beh_fast.decide_on(view(), pct(0, 0, 0, (4.0, 0.0))) == "WalkFront_F"
    assert beh_fast.decide_on(view(), pct(0, 0, 0, (1.3, 0.0))) == "WalkFront_S"       # close
    assert beh_fast.decide_on(view(), pct(0, 0, 20, (4.0, 0.0))) == "WalkFront_S"      # off course, not yet turning


def test_ball_to_the_left_turns_left_then_walks_with_hysteresis(beh):
    assert beh.decide_on(view(), pct(0, 0, 0, (0.0, 3.0))) == "Turn_L" and beh.state == "approach"
    beh.p["turn_off_deg"] = 10.0
    # the bearing of the point behind the ball: still turning at 20 degrees (turn_off 10)
    d = math.hypot(AIM[0], AIM[1] - 3.0)
    target_bearing = math.degrees(math.atan2(3.0 - 0.35 * (AIM[1] - 3.0) / d, -0.35 * AIM[0] / d))
    yaw = target_bearing - 20
    assert beh.decide_on(view("Turn_L"), pct(0, 0, yaw, (0.0, 3.0))) == "Turn_L"
    assert beh.decide_on(view("Turn_L"), pct(0, 0, target_bearing - 5, (0.0, 3.0))) == "WalkFront_S"
    # walking, 20 degrees off (below turn_on 30): keeps walking, no dithering
    assert beh.decide_on(view(), pct(0, 0, target_bearing - 20, (0.0, 3.0))) == "WalkFront_S"
    assert beh.decide_on(view(), pct(0, 0, target_bearing - 40, (0.0, 3.0))) == "Turn_L"


def test_a_turn_to_a_target_stops_once_past_it(beh):
    beh.p["turn_on_deg"], beh.p["turn_off_deg"] = 30.0, 20.0
    assert beh.decide_on(view(), pct(0, 0, 0, (0.0, 3.0))) == "Turn_L"      # target about 95 deg left
    d = math.hypot(AIM[0], AIM[1] - 3.0)
    target = math.degrees(math.atan2(3.0 - 0.35 * (AIM[1] - 3.0) / d, -0.35 * AIM[0] / d))
    assert beh.decide_on(view("Turn_L"), pct(0, 0, target - 25, (0.0, 3.0))) == "Turn_L"   # 25 to go
    # 15 to go (within turn_off): stop, the turn's coast into Stand does the rest
    assert beh.decide_on(view("Turn_L"), pct(0, 0, target - 15, (0.0, 3.0))) == "WalkFront_S"
    beh.reset(0)
    beh.p["turn_on_deg"], beh.p["turn_off_deg"] = 30.0, 5.0
    beh.decide_on(view(), pct(0, 0, 0, (0.0, 3.0)))
    # 25 past the target: the old rule (|bearing| <= turn_off) turned on round the circle
    assert beh.decide_on(view("Turn_L"), pct(0, 0, target + 25, (0.0, 3.0))) == "WalkFront_S"


def test_foot_bias_prefers_the_left_foot(beh):
    ball = (5.0, 0.0)
    beh.p["dribble_lateral"] = 0.0
    beh.p["foot_bias_m"] = 0.0
    beh.decide_on(view(), pct(4.7, 0.08, 0.0, ball))          # 8 cm left of the line
    assert beh._foot == "right"
    beh.reset(0)
    beh.p["dribble_lateral"], beh.p["foot_bias_m"] = 0.0, 0.15
    beh.decide_on(view(), pct(4.7, 0.08, 0.0, ball))
    assert beh._foot == "left"
    beh.decide_on(view(), pct(4.7, 0.25, 0.0, ball))          # well left of it: the right foot
    assert beh._foot == "right"


def test_kick_angle_turns_the_stance_against_the_kick():
    spec, _ = load_behaviour(None, A0)
    b = spec.build(None, {"settle_s": 0.0, "dribble_lateral": 0.0, "kick_angle_deg": 18.0,
                          "align_deg": 8.0, "align_hyst_deg": 4.0})
    b.reset(0)
    ball = (5.0, 0.0)
    # the left kick sends the ball 18 degrees left: the stance faces 18 degrees right of the goal
    h = -18.0
    hx, hy = math.cos(math.radians(h)), math.sin(math.radians(h))
    fy = b.p["kick_ball_y"]
    x, y = ball[0] - b.p["kick_ball_x"] * hx + fy * hy, ball[1] - b.p["kick_ball_x"] * hy - fy * hx
    b.decide_on(view(), pct(x, y - 0.0, h, ball))
    b._foot = "left"
    assert b.decide_on(view(), pct(x, y, h, ball)) == "Kick_L"
    b._kick = False
    # facing the goal from there is 18 degrees off that stance: turn right first
    assert b.decide_on(view(), pct(x, y, 0.0, ball)) == "Turn_R"


def test_turn_keeps_its_direction_near_180(beh):
    first = beh.decide_on(view(), pct(0, 0, 0, (-3.0, 0.001)))
    assert first in ("Turn_L", "Turn_R")
    assert beh.decide_on(view(first), pct(0, 0, 0, (-3.0, -0.001))) == first


def test_robot_ahead_of_the_ball_goes_around_it(beh):
    # robot between ball and goal, facing the ball: it must not walk through it
    beh.decide_on(view(), pct(3.0, 0.0, 180, (2.0, 0.0)))
    assert beh.state == "approach" and beh._side != 0
    side = beh._side
    # the waypoint is beside the ball: the robot turns towards that side first
    # (from (3, 0) facing -x, the left side of the line (+y) is on the robot's right)
    assert beh.decide_on(view(), pct(3.0, 0.0, 180, (2.0, 0.0))) in ("WalkFront_S", "Turn_L", "Turn_R")
    for _ in range(3):                      # the side is latched
        beh.decide_on(view(), pct(3.0, 0.01 * side, 180, (2.0, 0.0)))
        assert beh._side == side


def test_close_aligned_at_kick_position_kicks_then_holds_through_stand(beh):
    ball = (5.0, 0.5)
    beh.p["dribble_lateral"] = 0.0             # kicks only
    x, y, yaw = kick_position(beh, ball, "left")
    assert beh.decide_on(view(), pct(x, y, yaw, ball)) == "Kick_L" and beh.state == "kick"
    # the machine goes through Stand; a little noise does not undo the choice
    standing = SimpleNamespace(time=0.0, skill="Stand", skill_time=1.0, done=False, lying=False)
    assert beh.decide_on(standing, pct(x + 0.01, y, yaw + 6, ball)) == "Kick_L"
    assert beh.decide_on(view("Kick_L"), pct(x, y, yaw, ball)) == "Kick_L"      # playing: keep it
    x, y, yaw = kick_position(beh, ball, "right")
    beh.reset(0)
    beh.p["dribble_lateral"] = 0.0
    beh.p["foot_bias_m"] = 0.0           # the nearer foot (the default favours the left)
    assert beh.decide_on(view(), pct(x, y, yaw, ball)) == "Kick_R"


def test_aligned_with_ball_ahead_dribbles(beh):
    ball = (5.0, 0.0)
    assert beh.decide_on(view(), pct(4.7, 0.0, 0.0, ball)) == "WalkFront_S"
    assert beh.state == "dribble"


def test_dribble_with_the_fast_walk_only_when_asked_far_from_goal_and_on_course(beh_fast):
    ball = (5.0, 0.0)                            # 4.5 m from the aim, lined up
    beh_fast.p["settle_s"] = 0.0
    assert beh_fast.decide_on(view(), pct(4.7, 0.0, 0.0, ball)) == "WalkFront_S"     # the default: 0, never
    assert beh_fast.state == "dribble"
    beh_fast.p["dribble_fast_dist"] = 2.0
    assert beh_fast.decide_on(view(), pct(4.7, 0.0, 0.0, ball)) == "WalkFront_F"
    assert beh_fast.state == "dribble"
    # heading off the kick direction by more than fast_heading_deg (12): still a dribble, slow
    assert beh_fast.decide_on(view(), pct(4.7, 0.0, 15.0, ball)) == "WalkFront_S"
    assert beh_fast.state == "dribble"
    # the ball within dribble_fast_dist of the goal: slow again
    near = (8.0, 0.0)
    assert beh_fast.decide_on(view(), pct(7.7, 0.0, 0.0, near)) == "WalkFront_S"
    assert beh_fast.state == "dribble"


def test_dribble_fast_needs_the_role(beh):
    beh.p["dribble_fast_dist"] = 2.0
    assert beh.decide_on(view(), pct(4.7, 0.0, 0.0, (5.0, 0.0))) == "WalkFront_S"
    assert beh.state == "dribble"


@pytest.fixture
def beh_curve():
    spec, _ = load_behaviour(None, A0 + ["WalkCurve_L", "WalkCurve_R"])
    spec.skills["walk_curve_left"], spec.skills["walk_curve_right"] = "WalkCurve_L", "WalkCurve_R"
    b = spec.build(None, {"settle_s": 0.0})
    b.reset(0)
    return b


def test_walking_to_a_target_curves_towards_it_beyond_curve_deg(beh_curve):
    b = beh_curve
    # the point behind a ball 3 m ahead, 15 degrees to the left, 15 to the right, 4 degrees left
    far = [(3 * math.cos(math.radians(a)), 3 * math.sin(math.radians(a))) for a in (15, -15, 4)]
    assert b.decide_on(view(), pct(0, 0, 0, far[0])) == "WalkFront_S"       # the default: 0, never
    b.p["curve_deg"] = 8.0
    assert b.decide_on(view(), pct(0, 0, 0, far[0])) == "WalkCurve_L" and b.state == "approach"
    assert b.decide_on(view(), pct(0, 0, 0, far[1])) == "WalkCurve_R"
    assert b.decide_on(view(), pct(0, 0, 0, far[2])) == "WalkFront_S"        # within curve_deg: straight
    # beyond turn_on_deg the turn still comes first
    assert b.decide_on(view(), pct(0, 0, 0, (0.0, 3.0))) == "Turn_L"


def test_a_dribble_curves_back_to_the_kick_direction(beh_curve):
    b = beh_curve
    ball = (5.0, 0.0)
    b.p["dribble_curve_deg"] = 8.0
    # heading 15 degrees left of the kick direction (the ball still in the dribble's window): curve right
    assert b.decide_on(view(), pct(4.7, 0.0, 15.0, ball)) == "WalkCurve_R" and b.state == "dribble"
    assert b.decide_on(view(), pct(4.7, 0.0, -15.0, ball)) == "WalkCurve_L" and b.state == "dribble"
    assert b.decide_on(view(), pct(4.7, 0.0, 3.0, ball)) == "WalkFront_S" and b.state == "dribble"
    b.p["dribble_curve_deg"] = 0.0
    assert b.decide_on(view(), pct(4.7, 0.0, 15.0, ball)) == "WalkFront_S"


def test_the_walk_to_the_kicking_position_curves_to_the_stance_beyond_pos_curve_deg(beh_curve):
    b = beh_curve
    b.p["dribble_lateral"] = 0.0
    ball = (5.0, 0.0)
    x, y, yaw = kick_position(b, ball, "left")
    # 0.25 m behind the kicking position, turned 12 degrees left of the stance
    assert b.decide_on(view(), pct(x - 0.25, y, yaw + 12, ball)) == "WalkFront_S" and b.state == "position"
    b.p["pos_curve_deg"] = 8.0
    assert b.decide_on(view(), pct(x - 0.25, y, yaw + 12, ball)) == "WalkCurve_R" and b.state == "position"
    assert b.decide_on(view(), pct(x - 0.25, y, yaw - 12, ball)) == "WalkCurve_L"
    assert b.decide_on(view(), pct(x - 0.25, y, yaw + 4, ball)) == "WalkFront_S"


def test_curves_need_both_roles(beh):
    beh.p["curve_deg"] = beh.p["dribble_curve_deg"] = 5.0
    beh.skills["walk_curve_left"] = "WalkFront_S"         # one role alone is never played
    assert beh.decide_on(view(), pct(0, 0, 0, (3.0, 0.8))) == "WalkFront_S"
    assert beh.decide_on(view(), pct(4.7, 0.0, -15.0, (5.0, 0.0))) == "WalkFront_S"


def test_a_curve_is_a_walk_for_the_settling(beh_curve):
    b = beh_curve
    b.p["settle_s"], b.p["curve_deg"] = 0.8, 8.0
    # from a turn, a curve waits in Stand like any walk
    assert b.decide_on(view("Turn_L"), pct(0, 0, 0, (3.0, 0.8))) == "Stand"
    assert b.decide_on(view("Stand"), pct(0, 0, 0, (3.0, 0.8))) == "Stand"


@pytest.fixture
def beh_sidle():
    names = A0 + ["WalkCurve_L", "WalkCurve_R", "WalkSidle_L", "WalkSidle_R"]
    spec, _ = load_behaviour(None, names)
    for side in ("left", "right"):
        spec.skills[f"walk_curve_{side}"] = f"WalkCurve_{side[0].upper()}"
        spec.skills[f"walk_sidle_{side}"] = f"WalkSidle_{side[0].upper()}"
    b = spec.build(None, {"settle_s": 0.0})
    b.reset(0)
    return b


def test_a_dribble_sidles_towards_a_ball_off_its_centre_line(beh_sidle):
    b = beh_sidle
    ball = (5.0, 0.0)
    # the robot 0.3 m behind the ball, 6 cm to its right (the ball 6 cm left of the robot's centre line)
    assert b.decide_on(view(), pct(4.7, -0.06, 0.0, ball)) == "WalkFront_S" and b.state == "dribble"   # 0: never
    b.p["dribble_sidle_m"] = 0.04
    assert b.decide_on(view(), pct(4.7, -0.06, 0.0, ball)) == "WalkSidle_L" and b.state == "dribble"
    assert b.decide_on(view(), pct(4.7, 0.06, 0.0, ball)) == "WalkSidle_R" and b.state == "dribble"
    assert b.decide_on(view(), pct(4.7, 0.02, 0.0, ball)) == "WalkFront_S"        # within dribble_sidle_m
    # the offset comes before a heading off the kick direction, which curves once the ball is in front
    b.p["dribble_curve_deg"] = 8.0
    assert b.decide_on(view(), pct(4.7, -0.01, -10.0, ball)) == "WalkSidle_L"    # the ball 6 cm left
    assert b.decide_on(view(), pct(4.7, -0.08, 15.0, ball)) == "WalkCurve_R"     # the ball in front


def test_the_walk_to_the_kicking_position_sidles_towards_it(beh_sidle):
    b = beh_sidle
    b.p["dribble_lateral"] = 0.0
    ball = (5.0, 0.0)
    x, y, yaw = kick_position(b, ball, "left")
    # 0.3 m behind the kicking position and 8 cm to its right, square to the stance
    assert b.decide_on(view(), pct(x - 0.3, y - 0.08, yaw, ball)) == "WalkFront_S" and b.state == "position"
    b.p["pos_sidle_m"] = 0.05
    assert b.decide_on(view(), pct(x - 0.3, y - 0.08, yaw, ball)) == "WalkSidle_L" and b.state == "position"
    assert b.decide_on(view(), pct(x - 0.3, y - 0.02, yaw, ball)) == "WalkFront_S"


def test_sidles_need_both_roles_and_settle_as_walks(beh_sidle):
    b = beh_sidle
    b.p["dribble_sidle_m"], b.p["settle_s"] = 0.04, 0.8
    assert b.decide_on(view("Turn_L"), pct(4.7, -0.06, 0.0, (5.0, 0.0))) == "Stand"     # a walk after a turn
    del b.skills["walk_sidle_right"]                       # one role alone is never played
    b.p["settle_s"] = 0.0
    assert b.decide_on(view(), pct(4.7, -0.06, 0.0, (5.0, 0.0))) == "WalkFront_S"


def test_positioning_branches_in_the_papers_order(beh):
    beh.p["dribble_lateral"] = 0.0
    ball = (5.0, 0.0)
    x, y, yaw = kick_position(beh, ball, "left")
    # far from the kicking position, straight behind it: walk front
    assert beh.decide_on(view(), pct(x - 0.25, y, yaw, ball)) == "WalkFront_S" and beh.state == "position"
    # at the position but turned: turn
    beh.p["align_deg"], beh.p["align_hyst_deg"] = 8.0, 4.0
    assert beh.decide_on(view(), pct(x, y, yaw + 15, ball)) == "Turn_R" and beh.state == "turn"
    # hysteresis: at 6 degrees (inside align_deg 8 but outside 8 - 4) the turn goes on
    assert beh.decide_on(view("Turn_R"), pct(x, y, yaw + 6, ball)) == "Turn_R"
    assert beh.decide_on(view("Turn_R"), pct(x, y, yaw + 3, ball)) != "Turn_R"
    beh.reset(0)
    beh.p["dribble_lateral"] = 0.0
    # overshot: a right turn that has gone past the kick direction stops (no full circle), and
    # only a heading off by more than align_deg the other way starts a left turn
    assert beh.decide_on(view(), pct(x, y, yaw + 15, ball)) == "Turn_R"
    assert beh.decide_on(view("Turn_R"), pct(x, y, yaw - 6, ball)) != "Turn_R"
    assert beh.decide_on(view("Stand"), pct(x, y, yaw - 14, ball)) == "Turn_L"
    beh.reset(0)
    # aligned but the foot 6 cm to the left of where it should be: side-walk right
    beh.decide_on(view(), pct(x, y, yaw, ball))           # choose the foot
    beh._kick = False
    assert beh.decide_on(view(), pct(x, y + 0.06, yaw, ball)) == "Side_R" and beh.state == "align"
    assert beh.decide_on(view(), pct(x, y - 0.06, yaw, ball)) == "Side_L"
    # too close for the kick (overshot) with the ball still ahead of the feet: walk into it
    assert beh.decide_on(view(), pct(x + 0.12, y, yaw, ball)) == "WalkFront_S" and beh.state == "dribble"
    # ... and with a walk_back role and the ball no longer ahead by close_ball_x: walk back
    beh.skills["walk_back"] = "WalkBack_S"
    beh.p["close_ball_x"] = 0.1
    assert beh.decide_on(view(), pct(x + 0.12, y, yaw, ball)) == "WalkBack_S" and beh.state == "position"


def test_lost_ball_searches_toward_where_it_was(beh):
    assert beh.decide_on(view(), pct(0, 0, 0, None, math.inf)) == "Turn_L" and beh.state == "search"
    beh.reset(0)
    assert beh.decide_on(view(), pct(0, 0, 0, (-1.0, -2.0), age=10.0)) == "Turn_R" and beh.state == "search"
    # the memory is fresh enough: no search
    beh.reset(0)
    beh.decide_on(view(), pct(0, 0, 0, (-1.0, -2.0), age=0.5))
    assert beh.state != "search"


def test_stale_memory_in_view_searches(beh):
    # the remembered ball is 2 m straight ahead, in the cone, yet unseen for 1.5 s: it moved
    assert beh.decide_on(view(), pct(0, 0, 0, (2.0, 0.0), age=1.5)) in ("Turn_L", "Turn_R")
    assert beh.state == "search"


def test_memory_carries_the_approach_when_ball_beside(beh):
    # ball beside the feet (out of the cone), seen 0.5 s ago: still positioning, no search
    beh.decide_on(view(), pct(4.8, 0.3, 0.0, (5.0, 0.0), age=0.5))
    assert beh.state != "search"


def test_fallen_asks_for_stand_and_clears(beh):
    beh.decide_on(view(), pct(0, 0, 0, (0.0, 3.0)))
    assert beh._turn_dir
    assert beh.decide_on(view("GetUp_Front", lying=True), pct(0, 0, 0, (0.0, 3.0))) == "Stand"
    assert beh.state == "fallen" and not beh._turn_dir


def test_every_answer_is_a_role_skill(beh):
    import random
    rnd = random.Random(1)
    names = set(beh.skills.values())
    for _ in range(2000):
        ball = (rnd.uniform(-9, 9), rnd.uniform(-6, 6)) if rnd.random() > 0.05 else None
        b2 = (ball[0] + rnd.uniform(-1, 1), ball[1] + rnd.uniform(-1, 1)) if ball else (0, 0)
        p = pct(b2[0], b2[1], rnd.uniform(-180, 180), ball, age=rnd.choice([0.0, 0.0, 2.0, 9.0]) if ball else math.inf)
        s = beh.decide_on(view(rnd.choice(sorted(names))), p)
        assert s in names and beh.state in ("approach", "position", "turn", "align", "kick", "dribble", "search", "unblock")


def test_decide_needs_senses(beh):
    with pytest.raises(ValueError, match="senses"):
        beh.decide(view())


def test_settle_stands_between_turn_and_walk():
    spec, _ = load_behaviour(None, A0)
    b = spec.build(None)
    wait = b.p["settle_s"]
    assert wait > 0
    far = pct(0, 0, 0, (0.0, 3.0))                  # wants Turn_L
    assert b.decide_on(view("WalkFront_S"), far) == "Stand" and b.state == "approach"
    stand = SimpleNamespace(time=0.0, skill="Stand", skill_time=wait / 2, done=False, lying=False)
    assert b.decide_on(stand, far) == "Stand"
    stand.skill_time = wait
    assert b.decide_on(stand, far) == "Turn_L"
    assert b.decide_on(view("Turn_L"), far) == "Turn_L"
    ahead = pct(0, 0, 0, (3.0, 0.0))                 # wants WalkFront_S
    b.reset(0)
    assert b.decide_on(view("Turn_R"), ahead) == "Stand"
    assert b.decide_on(view("Side_L"), ahead) == "WalkFront_S"     # side walks route through Stand anyway


def test_step_settle_stands_before_side_steps_and_kicks():
    spec, _ = load_behaviour(None, A0)
    b = spec.build(None, {"step_settle_s": 0.6, "settle_s": 0.0, "dribble_lateral": 0.0})
    b.reset(0)
    ball = (5.0, 0.0)
    x, y, yaw = kick_position(b, ball, "left")
    b.decide_on(view(), pct(x, y, yaw, ball))               # choose the foot
    b._kick = False
    stand = SimpleNamespace(time=0.0, skill="Stand", skill_time=0.2, done=False, lying=False)
    assert b.decide_on(stand, pct(x, y + 0.08, yaw, ball)) == "Stand"      # wants Side_R: not yet
    stand.skill_time = 0.6
    assert b.decide_on(stand, pct(x, y + 0.08, yaw, ball)) == "Side_R"
    b._kick = False
    stand.skill_time = 0.2
    assert b.decide_on(stand, pct(x, y, yaw, ball)) == "Stand"             # wants Kick_L: not yet
    stand.skill_time = 0.61
    assert b.decide_on(stand, pct(x, y, yaw, ball)) == "Kick_L"


def test_ball_on_the_goal_line_is_pushed_in_not_approached_from_the_goal(beh):
    # the ball on the line, the robot behind it: the kick direction stays +x
    assert beh.decide_on(view(), pct(8.6, 0.0, 0.0, (9.02, 0.0))) == "WalkFront_S"
    assert beh.state in ("approach", "dribble", "position")
    beh.decide_on(view(), pct(8.6, 0.0, 0.0, (9.4, 0.3)))     # past the aim point
    assert beh._side == 0


def test_ball_on_the_goal_line_beside_a_post_is_pushed_straight_in(beh):
    ball, robot = (8.9, 0.7), (8.4, 0.7, 0.0)      # ball in front of the mouth, near the left post
    assert beh.decide_on(view(), pct(*robot, ball)) == "WalkFront_S" and beh.state == "dribble"
    beh.reset(0)
    beh.p["mouth_dist"] = 0.0                       # towards the goal's centre: 60 degrees to the right
    beh.decide_on(view(), pct(*robot, ball))
    assert beh.state != "dribble"


def test_walking_targets_in_front_of_the_goal_stay_inside_the_line(beh):
    p = pct(8.8, 0.2, 0.0, (8.95, 0.0))
    # a point beyond the goal line ahead is brought back 0.3 m inside it: behind the robot
    assert beh._go_to(p, 9.5, 0.2, "approach") in ("Turn_L", "Turn_R")
    beh.reset(0)
    beh.p["line_margin"] = 0.0
    assert beh._go_to(p, 9.5, 0.2, "approach") == "WalkFront_S"
    beh.reset(0)
    beh.p["line_margin"] = 0.3                      # beside the field, not the goal: no clamp
    assert beh._go_to(pct(8.8, 4.0, 0.0, (8.95, 4.0)), 9.5, 4.0, "approach") == "WalkFront_S"


def test_robot_in_or_beside_the_goal_walks_back_out(beh):
    p = pct(9.3, 1.4, 0.0, (8.7, 0.5))              # beside the goal, behind its line
    assert beh.decide_on(view(), p) in ("Turn_L", "Turn_R") and beh.state == "unblock"
    beh.reset(0)
    beh.p["line_margin"] = 0.0
    beh.decide_on(view(), p)
    assert beh.state != "unblock"


def test_walking_without_getting_anywhere_backs_off():
    spec, _ = load_behaviour(None, A0)
    b = spec.build(None, {"settle_s": 0.0, "stall_s": 4.0, "stall_dist": 0.25})
    b.reset(0)
    ball = (3.0, 0.0)                               # far ahead: the behaviour wants to walk
    states = []
    for k in range(20):                             # 6.4 s of walking on the spot (against a post)
        t = 0.32 * k
        b.decide_on(view("WalkFront_S", t=t), pct(0.0, 0.0, 0.0, ball, t=t))
        states.append(b.state)
    assert "unblock" not in states[:12] and states[-1] == "unblock"
    # a robot that gets somewhere is never blocked
    b.reset(0)
    for k in range(30):
        t = 0.32 * k
        b.decide_on(view("WalkFront_S", t=t), pct(0.09 * k, 0.0, 0.0, (4.0 + 0.09 * k, 0.0), t=t))
        assert b.state != "unblock"


def test_walk_back_fast_for_the_longer_back_walks(beh):
    beh.skills["walk_back"] = "WalkBack_S"
    beh.p["back_dist"], beh.p["back_fast_dist"] = 0.8, 0.4
    # the point behind the ball lies straight behind the robot
    p_far = pct(0.0, 0.0, 180.0, (-3.0, 0.0))
    assert beh._go_to(p_far, 0.6, 0.0, "approach") == "WalkBack_S"       # no fast role: the slow walk
    beh.skills["walk_back_fast"] = "WalkBack_F"
    assert beh._go_to(p_far, 0.6, 0.0, "approach") == "WalkBack_F"       # 0.6 m behind: fast
    assert beh._go_to(p_far, 0.3, 0.0, "approach") == "WalkBack_S"       # 0.3 m: the slow one
