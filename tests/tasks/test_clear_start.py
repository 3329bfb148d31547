"""The 15 s walk tasks start where no goal is in reach (the goals once capped them), and the
runtime's `at=` start is honoured: displacement is measured along the start heading."""

import math

import mujoco
import pytest

from skilldsl.resources import library_path
from skilldsl.runtime import run_plan
from skilldsl.tasks import make_task

SK = lambda f: library_path("skills", f)  # noqa: E731

REACH_M = 25.0      # farther than 15 s at 1.5 m/s, either way
HALF_WIDTH_M = 4.0  # lateral drift the corridor allows


def _obstacles_in_corridor(sim, at):
    """Names of the world's collidable geoms (not the floor, the robot or the ball) whose
    bounding sphere reaches the corridor REACH_M ahead of and behind `at`, HALF_WIDTH_M wide."""
    m, d = sim.model, mujoco.MjData(sim.model)
    mujoco.mj_forward(m, d)
    x0, y0, yaw = at
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    hit = []
    for g in range(m.ngeom):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
            continue                                       # lines: drawn, never touched
        if m.geom_bodyid[g] != 0 and not name.startswith("goal"):
            continue                                       # the robot and the ball
        if name == "floor":
            continue
        dx, dy = d.geom_xpos[g, 0] - x0, d.geom_xpos[g, 1] - y0
        along, across = c * dx + s * dy, -s * dx + c * dy
        r = m.geom_rbound[g]
        if abs(along) - r < REACH_M and abs(across) - r < HALF_WIDTH_M:
            hit.append(name)
    return hit


@pytest.mark.parametrize("task_name,skill", [("walk_front", "WalkFront_S"), ("walk_back", "WalkBack_S")])
def test_the_15_s_walks_have_no_goal_in_reach(task_name, skill):
    task, diags = make_task(task_name, SK("walk.skill"), skill)
    assert task is not None, diags
    sim = task._world().sim
    assert _obstacles_in_corridor(sim, task.start_at) == []
    # the check sees the goals: facing them from the centre spot, as the tasks once started
    old = _obstacles_in_corridor(sim, (0.0, 0.0, 0.0))
    assert any(n.startswith("goal_opp") for n in old) and any(n.startswith("goal_own") for n in old)
    assert task.describe()["start_at"] == list(task.start_at)


def test_tasks_that_stay_near_the_centre_keep_the_centre_spot_and_their_keys():
    for name, f, sk in [("kick", "kick.skill", "Kick_L"), ("turn", "turn.skill", "Turn_L"),
                        ("walk_side", "side.skill", "Side_L"), ("walk_back_stop", "walk.skill", "WalkBack_S")]:
        task, _ = make_task(name, SK(f), sk)
        assert tuple(task.start_at) == (0.0, 0.0, 0.0)
        assert "start_at" not in task.describe()        # run folders made before it still resume


def test_a_run_started_turned_is_measured_along_its_own_heading():
    task, _ = make_task("walk_front", SK("walk.skill"), "WalkFront_S", noise=False)
    sim = task._world().sim
    sp = task.space()
    skills = task.compile_skills(sp.mapping(sp.defaults))
    plan = [("Stand", 0.5), ("WalkFront_S", 3.0)]
    r0 = run_plan(sim, skills, plan, 1, recover=False)
    r90 = run_plan(sim, skills, plan, 1, recover=False, at=(2.0, -1.0, 90.0))
    assert not r0.fell and not r90.fell and r0.forward_m > 0.3
    # the physics is the same turned by 90 degrees: the same walk, measured the same way
    assert r90.forward_m == pytest.approx(r0.forward_m, abs=0.05)
    assert r90.lateral_m == pytest.approx(r0.lateral_m, abs=0.05)
    # and it went where it faced: +y from (2, -1), its heading still about 90 degrees
    (x, y, _), _yaw = sim.torso_pose()
    assert y + 1.0 == pytest.approx(r90.forward_m, abs=0.15) and x - 2.0 == pytest.approx(-r90.lateral_m, abs=0.15)
