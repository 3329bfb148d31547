"""walk_front_interleaved: the walk played as a behaviour plays it (four short walks split by
stops and two turns that cancel), metres forward along the starting heading, 3 m a fall."""

from types import SimpleNamespace

import pytest

from skilldsl.cli import main
from skilldsl.resources import library_path
from skilldsl.tasks import make_task
from skilldsl.tasks.skills import WalkFrontInterleaved

WALK = str(library_path("skills", "walk.skill"))


def _task(**kw):
    t, diags = make_task("walk_front_interleaved", WALK, "WalkFront_S", **kw)
    assert t is not None and not [d for d in diags if d.severity == "error"]
    return t


def test_the_plan_interleaves_whole_passes_with_stops_and_cancelling_turns():
    plan = _task().plan()
    names = [n for n, _ in plan]
    assert names == ["Stand", "WalkFront_S", "Stand", "Turn_R", "Stand", "WalkFront_S", "Stand", "Turn_L", "Stand",
                     "WalkFront_S", "Stand", "WalkFront_S", "Stand"]
    walks = [s for n, s in plan if n == "WalkFront_S"]
    assert walks == pytest.approx([WalkFrontInterleaved.WALK_PASSES * 0.32] * 4)     # 4 keyframes of 80 ms
    turns = [s for n, s in plan if n.startswith("Turn")]
    assert turns[0] == pytest.approx(turns[1]) and turns[0] > 0               # mirrored: the same pass
    assert all(s == WalkFrontInterleaved.SETTLE_S for n, s in plan[2:] if n == "Stand")


def test_each_fall_costs_the_set_metres():
    t, cheap = _task(), _task(fall_cost=1.0)
    assert t.fall_cost == 3.0 and cheap.fall_cost == 1.0
    assert t.score(SimpleNamespace(forward_m=2.0, falls=[])) == 2.0
    assert t.score(SimpleNamespace(forward_m=2.0, falls=[3.1, 8.0])) == pytest.approx(-4.0)
    assert cheap.score(SimpleNamespace(forward_m=2.0, falls=[3.1, 8.0])) == pytest.approx(0.0)


def test_a_real_walk_that_falls_scores_below_the_seed():
    t = _task()
    space = t.space()
    seed = t.evaluate(space.mapping(space.defaults), 3)
    wild = t.evaluate(space.mapping([p.hi for p in space.params]), 3)
    assert seed.info["falls"] == 0 and seed.fitness == pytest.approx(seed.info["forward_m"])
    assert seed.info["measured_seconds"] == pytest.approx(sum(s for _, s in t.plan()[1:]), abs=0.03)
    assert wild.info["falls"] >= 1
    assert wild.fitness == pytest.approx(wild.info["forward_m"] - 3.0 * wild.info["falls"])
    assert wild.fitness < seed.fitness
    # the rollout path gives the same numbers
    many = t.evaluate_many(space.mapping(space.defaults), [3, 4])
    assert many[0].fitness == seed.fitness


def test_evaluate_runs_it_from_the_command_line(capsys):
    assert main(["evaluate", WALK, "--skill", "WalkFront_S", "--task", "walk_front_interleaved", "--runs", "2",
                 "--workers", "1", "--fall-cost", "2"]) == 0
    out = capsys.readouterr().out
    assert "walk_front_interleaved" in out and "fell in 0 of 2" in out
