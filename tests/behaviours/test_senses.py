"""Senses against a real Simulator: the ball seen ahead, not behind, remembered, seeded."""

import math

import numpy as np
import pytest

from skilldsl.behaviours import POSE_SIGMA_DEG, POSE_SIGMA_M, Senses
from skilldsl.sim import Simulator


@pytest.fixture(scope="module")
def sim():
    return Simulator(robot_type=0)


def fresh(sim, ball=(1.0, 0.0), seed=0, **kw):
    sim.reset(seed)
    sim.place_ball(ball)
    return Senses(sim, seed, **kw)


def test_ball_one_metre_ahead_is_seen_there(sim):
    p = fresh(sim).perceive()
    pos, yaw = sim.torso_pose()
    assert p.ball_seen and p.ball_age_s == 0.0
    assert abs(p.x - pos[0]) < 4 * POSE_SIGMA_M and abs(p.yaw_deg - yaw) < 4 * POSE_SIGMA_DEG
    # the ball relative to the estimated pose is what the eye saw: about 1 m straight ahead
    c, s = math.cos(math.radians(p.yaw_deg)), math.sin(math.radians(p.yaw_deg))
    dx, dy = p.ball[0] - p.x, p.ball[1] - p.y
    assert abs(c * dx + s * dy - 1.0) < 0.06 and abs(-s * dx + c * dy) < 0.06
    assert math.hypot(p.ball[0] - 1.0, p.ball[1]) < 0.3


def test_noise_free_sighting_is_exact(sim):
    p = fresh(sim, (1.3, 0.4), noise=False).perceive()
    assert p.ball_seen and np.allclose(p.ball, (1.3, 0.4), atol=2e-3)


def test_ball_at_the_feet_is_seen(sim):
    p = fresh(sim, (0.19, 0.077), noise=False).perceive()
    assert p.ball_seen and np.allclose(p.ball, (0.19, 0.077), atol=2e-3)


def test_ball_behind_is_not_seen(sim):
    p = fresh(sim, (-1.0, 0.0)).perceive()
    assert not p.ball_seen and p.ball is None and p.ball_age_s == math.inf


def test_memory_kept_with_its_age(sim):
    se = fresh(sim, (1.0, 0.0), noise=False)
    first = se.perceive()
    sim.place_ball((-1.0, 0.0))              # moved out of view
    for _ in range(5):
        sim.step_cycle(sim.joint_angles())
    p = se.perceive()
    assert not p.ball_seen and p.ball == first.ball
    assert abs(p.ball_age_s - 5 * sim.cycle) < 1e-9


def test_truth_is_exact(sim):
    se = fresh(sim, (-2.0, 1.0), truth=True)
    p = se.perceive()
    pos, yaw = sim.torso_pose()
    assert (p.x, p.y, p.yaw_deg) == (pos[0], pos[1], yaw)
    assert p.ball == (-2.0, 1.0) and p.ball_seen


def test_seeded(sim):
    def run(seed):
        se = fresh(sim, (1.0, 0.2), seed=seed)
        out = []
        for _ in range(4):
            out.append(se.perceive())
            for _ in range(3):
                sim.step_cycle(sim.joint_angles())
        return out
    a, b, c = run(3), run(3), run(4)
    assert a == b and a != c


def test_pose_error_drifts_with_the_stated_sigma(sim):
    se = fresh(sim, None)
    errs = []
    for k in range(400):                      # 400 percepts 2 s apart (the correlation time)
        sim.data.time = 2.0 * k
        p = se.perceive()
        pos, yaw = sim.torso_pose()
        errs.append((p.x - pos[0], p.y - pos[1], p.yaw_deg - yaw))
    e = np.array(errs)
    assert np.allclose(e.std(axis=0), [POSE_SIGMA_M, POSE_SIGMA_M, POSE_SIGMA_DEG], rtol=0.2)
    # consecutive percepts 60 ms apart: nearly the same error (no jitter from frame to frame)
    se.reset(1)
    sim.data.time = 0.0
    a = se.perceive()
    sim.data.time = 0.06
    b = se.perceive()
    assert abs(a.yaw_deg - b.yaw_deg) < 1.5 and abs(a.x - b.x) < 0.03
