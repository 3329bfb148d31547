"""Keyframe timing semantics of the executor (no simulator)."""

import numpy as np
import pytest

from skilldsl import lang  # noqa: F401  (skill.py needs the front end imported first)
from skilldsl.robot import load_robot
from skilldsl.runtime.build import skill_from_frames
from skilldsl.runtime.player import KeyframePlayer

ROBOT = load_robot("nao", 0)
J = ROBOT.joint_names
K = J.index("llj3")


def play(skill, n, start=None):
    p = KeyframePlayer(J, 0.02)
    p.start(skill, np.zeros(len(J)) if start is None else start)
    out = [p.step() for _ in range(n)]
    return p, np.array([t[K] for t, _ in out]), np.array([s[K] for _, s in out])


def test_step_keyframes_switch_after_their_wait():
    sk = skill_from_frames(ROBOT, "S", [{"set": {"llj3": 10}, "wait": 0.06}, {"set": {"llj3": 30}, "wait": 0.04}])
    p, t, _ = play(sk, 7)
    assert list(t) == [10, 10, 10, 30, 30, 30, 30]       # one-shot holds its last targets
    assert p.done


def test_waits_round_up_to_whole_cycles():
    sk = skill_from_frames(ROBOT, "S", [{"set": {"llj3": 10}, "wait": 0.05}, {"set": {"llj3": 30}, "wait": 0.02}])
    _, t, _ = play(sk, 4)
    assert list(t) == [10, 10, 10, 30]


def test_linear_ramps_from_previous_pose_and_arrives_on_last_cycle():
    sk = skill_from_frames(ROBOT, "S", [{"set": {"llj3": 0}, "wait": 0.02},
                                        {"set": {"llj3": 40}, "wait": 0.08, "interp": "linear"}])
    _, t, _ = play(sk, 6)
    assert np.allclose(t, [0, 10, 20, 30, 40, 40])


def test_linear_first_keyframe_ramps_from_the_commanded_pose():
    sk = skill_from_frames(ROBOT, "S", [{"set": {"llj3": 40}, "wait": 0.04, "interp": "linear"}])
    start = np.zeros(len(J)); start[K] = 20
    _, t, _ = play(sk, 3, start)
    assert np.allclose(t, [30, 40, 40])


def test_loop_restarts_and_never_ends():
    sk = skill_from_frames(ROBOT, "L", [{"set": {"llj3": 1}, "wait": 0.04}, {"set": {"llj3": 2}, "wait": 0.02}], loop=True)
    p, t, _ = play(sk, 9)
    assert list(t) == [1, 1, 2, 1, 1, 2, 1, 1, 2]
    assert not p.done


def test_loop_linear_first_keyframe_ramps_from_last_keyframe_after_first_pass():
    sk = skill_from_frames(ROBOT, "L", [{"set": {"llj3": 10}, "wait": 0.04, "interp": "linear"},
                                        {"set": {"llj3": 30}, "wait": 0.02}], loop=True)
    _, t, _ = play(sk, 6)   # first pass from 0, then from 30
    assert np.allclose(t, [5, 10, 30, 20, 10, 30])


def test_zero_wait_keyframe_is_passed_through():
    sk = skill_from_frames(ROBOT, "S", [{"set": {"llj3": 5}, "wait": 0.0}, {"set": {"llj3": 9}, "wait": 0.04}])
    _, t, _ = play(sk, 2)
    assert list(t) == [9, 9]


def test_scales_follow_the_keyframe_in_force():
    sk = skill_from_frames(ROBOT, "S", [{"set": {}, "wait": 0.04}, {"scale": {"llj3": 1.5}, "wait": 0.04},
                                        {"set": {"llj3": 3}, "wait": 0.02}])
    _, _, s = play(sk, 5)
    assert list(s) == [1, 1, 1.5, 1.5, 1.5]


@pytest.mark.parametrize("wait", [0.02, 0.1, 0.3])
def test_one_shot_done_after_its_duration(wait):
    sk = skill_from_frames(ROBOT, "S", [{"set": {}, "wait": wait}])
    p = KeyframePlayer(J, 0.02)
    p.start(sk, np.zeros(len(J)))
    n = 0
    while not p.done:
        p.step(); n += 1
    assert n == round(wait / 0.02)
