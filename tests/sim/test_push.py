"""Simulator.push: a shove adds to the robot's root velocity (the fall test's perturbation)."""

import numpy as np
import pytest

from skilldsl.runtime import run_plan
from skilldsl.runtime.episode import Trial


def test_push_adds_to_the_root_velocity_only(sim):
    sim.reset(0)
    q0 = sim.data.qvel.copy()
    sim.push([0.5, -0.2, 0.1])
    q = sim.data.qvel
    assert np.allclose(q[:3] - q0[:3], [0.5, -0.2, 0.1])
    assert np.allclose(q[3:], q0[3:])
    sim.push([0, 0, 0], dw=[0.0, 1.0, 0.0])
    assert sim.data.qvel[4] == pytest.approx(q0[4] + 1.0)


def test_push_topples_a_standing_robot_and_travels_in_snapshots(sim, library):
    sim.reset(0)
    sim.push([-1.2, 0.0, 0.0])                  # backwards
    snap = sim.snapshot()
    assert snap.state[1 + sim.nq] == pytest.approx(-1.2)     # FULLPHYSICS: time, qpos, then qvel
    tr = Trial(sim, 0)
    tr.set_skill(library["Stand"])
    t_fall = tr.play(100, stop_at_fall=True)
    assert t_fall is not None and tr.falls.direction == "back"


@pytest.mark.parametrize("bad", [[1.0, 2.0], [float("nan"), 0, 0]])
def test_push_rejects_what_is_not_three_finite_numbers(sim, bad):
    with pytest.raises(ValueError):
        sim.push(bad)


def test_a_standing_robot_stays_up_without_a_push(sim, library):
    res = run_plan(sim, library, [("Stand", 1.0)], seed=0)
    assert not res.fell
