"""The getup task: one get-up from a realistic fall of a training pool, as the machine plays it."""

import pytest

from skilldsl.resources import library_path
from skilldsl.runtime.episode import GETUP
from skilldsl.tasks import make_task
from skilldsl.tasks.getup import TIME_WEIGHT

ROLL = "docs/results/issue9/getup/getup_roll.skill"      # GetUp_Back's roll as PARAMs


@pytest.fixture(scope="module")
def task():
    t, diags = make_task("getup", ROLL, "GetUp_Back", pool_seeds="1000-1001")
    assert t is not None, [d.render() for d in diags]
    return t


def test_the_pool_holds_the_falls_this_get_up_is_chosen_for(task):
    pool = task.pool()
    assert pool and all(GETUP[f.getup_key] == "GetUp_Back" for f in pool)
    assert {f.case for f in pool} & {"lying left", "lying right"}        # the clean side starts too
    assert task.pool() is pool                                            # built once per process


def test_a_get_up_that_works_scores_one_less_its_time_and_one_that_does_not_zero(task):
    sp = task.space()
    good = sp.mapping(sp.defaults)
    n = len(task.pool())
    evs = [task.evaluate(good, s) for s in range(n)]
    ups = [e for e in evs if not e.info["fell"]]
    assert len(ups) >= n - 1                                             # the library's roll
    for e in ups:
        assert e.fitness == pytest.approx(1.0 - TIME_WEIGHT * e.info["up_after_s"])
        assert 0.5 < e.fitness < 1.0
    # no roll at all: the arms and legs stay where they are and the waits are minimal
    limp = {k: (0.02 if k.endswith("_wait") else v) for k, v in good.items()}
    limp.update({k: sp[k].lo for k in good if k.startswith("r5_l") and not k.endswith("_wait")})
    bad = [task.evaluate(limp, s) for s in range(n)]
    assert sum(e.info["fell"] for e in bad) > sum(e.info["fell"] for e in evs)
    assert all(e.fitness == 0.0 for e in bad if e.info["fell"])
    assert task.evaluate(good, 3).fitness == task.evaluate(good, 3 + n).fitness   # seed mod pool size


def test_the_getup_tasks_options_are_checked():
    t, _ = make_task("getup", ROLL, "GetUp_Back", cases=("Flying",))
    with pytest.raises(ValueError, match="cases must be among"):
        t.pool()
    t, diags = make_task("getup", str(library_path("skills", "getup.skill")), "GetUp_Back", pool_seeds="1000")
    assert t is not None and t.space().names == ()                      # the library's has no PARAMs
    assert t.describe()["pool_seeds"] == "1000-1000" and t.describe()["task"] == "getup"


def test_the_fall_test_takes_a_runs_parameters_for_its_skill_files(tmp_path, capsys):
    import json
    from skilldsl.tasks import falls
    args = ["--seeds", "1000-1001", "--cases", "Side_R", "Turn_R", "--no-clean-sides", "--format", "json",
            "--skills", ROLL]
    falls.main(args)
    default = json.loads(capsys.readouterr().out)["all"]
    limp = tmp_path / "limp.toml"
    limp.write_text("".join(f"r5_{j} = -90.0\n" for j in ("llj1",)) + "r5_wait = 0.02\nr6_wait = 0.02\nr7_wait = 0.02\n"
                    "r5_llj2 = -25.0\nr5_llj3 = -25.0\nr5_llj4 = -130.0\n")
    falls.main(args + ["--params", str(limp)])
    changed = json.loads(capsys.readouterr().out)["all"]
    assert changed["falls"] == default["falls"] and changed["up_one_try"] < default["up_one_try"]
    with pytest.raises(SystemExit):
        falls.main(["--params", str(limp)])                  # PARAMs of which file?
