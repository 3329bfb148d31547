"""--fall-cost: a walk run that falls also loses M metres (walk_front, walk_back), recorded in the
task's description so a run folder's config says so; other tasks refuse it."""

from types import SimpleNamespace

import pytest

from skilldsl.cli import main
from skilldsl.resources import library_path
from skilldsl.tasks import make_task

WALK = str(library_path("skills", "walk.skill"))


@pytest.mark.parametrize("task, skill, sign", [("walk_front", "WalkFront_S", 1), ("walk_back", "WalkBack_S", -1)])
def test_a_fall_costs_the_set_metres(task, skill, sign):
    t, diags = make_task(task, WALK, skill, fall_cost=4.0)
    plain, _ = make_task(task, WALK, skill)
    assert t is not None and not diags
    stood = SimpleNamespace(fell=False, forward_m=sign * 6.0)
    fell = SimpleNamespace(fell=True, forward_m=sign * 6.0)
    assert t.score(stood) == plain.score(stood) == 6.0
    assert t.score(fell) == 2.0 and plain.score(fell) == 6.0
    assert t.describe()["fall_cost"] == 4.0 and "fall_cost" not in plain.describe()


def test_a_real_run_that_falls_pays_it():
    t, _ = make_task("walk_front", WALK, "WalkFront_S", fall_cost=5.0)
    plain, _ = make_task("walk_front", WALK, "WalkFront_S")
    # every PARAM at the top of its RANGE: the walk falls within the 15 s; the seed does not
    space = t.space()
    wild = space.mapping([p.hi for p in space.params])
    ev_plain, ev = plain.evaluate(wild, 3), t.evaluate(wild, 3)
    assert ev.info["fell"] and ev.fitness == pytest.approx(ev_plain.fitness - 5.0)
    assert ev.fitness == pytest.approx(ev.info["forward_m"] - 5.0)
    seed = space.mapping(space.defaults)
    ev_plain, ev = plain.evaluate(seed, 3), t.evaluate(seed, 3)
    assert not ev.info["fell"] and ev.fitness == ev_plain.fitness


@pytest.mark.parametrize("extra", [["--task", "turn", "--skill", "Turn_L", str(library_path("skills", "turn.skill"))],
                                   ["--task", "walk_side", "--skill", "Side_L", str(library_path("skills", "side.skill"))]])
def test_other_tasks_refuse_it(tmp_path, capsys, extra):
    *opts, path = extra
    rc = main(["optimize", path, *opts, "--fall-cost", "3", "--budget", "4", "--popsize", "2", "--avg", "1",
               "--workers", "1", "--quiet", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "--fall-cost applies to the walk_front, walk_back and walk_front_interleaved tasks only" in err
    assert not (tmp_path / "o").exists()


def test_a_negative_fall_cost_is_a_usage_error(capsys):
    assert main(["evaluate", WALK, "--skill", "WalkBack_S", "--task", "walk_back", "--fall-cost", "-1"]) == 2
    assert "--fall-cost" in capsys.readouterr().err
