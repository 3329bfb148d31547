"""compare-algorithms helpers and the fall verdict."""

import pytest

from skilldsl.optimize.compare import parse_configs, scaled_config
from skilldsl.optimize.harness import stats, verdict


def test_paper_configs_at_the_paper_budget_and_shrunk_for_small_budgets():
    assert scaled_config("cma", 15000) == (30, 10)
    assert scaled_config("cem", 15000) == (100, 5)
    p, a = scaled_config("cma", 600)
    assert p * a * 5 <= 600 and p >= 4
    assert scaled_config("ga", 600, popsize=8, avg=2) == (8, 2)


def test_parse_configs():
    assert parse_configs("30x10,15x5", 15000) == [(30, 10), (15, 5)]
    assert parse_configs("default", 15000)[0] == (30, 1)
    assert parse_configs("30x10,2x1", 100) == [(2, 1)]           # the ones that fit the budget
    with pytest.raises(ValueError, match="POPSIZExAVG"):
        parse_configs("30by10", 1000)
    with pytest.raises(ValueError, match="no configuration fits"):
        parse_configs("30x10", 10)


def test_a_result_that_falls_in_more_than_one_of_ten_is_not_a_result():
    runs = [{"fitness": 4.0, "info": {"fell": i < 2, "pitch_mean_deg": 5.0, "flight_fraction": 0.1}} for i in range(10)]
    s = stats(runs)
    assert s["falls"] == 2 and s["pitch_mean_deg"] == 5.0 and s["flight_fraction"] == pytest.approx(0.1)
    assert verdict(s).startswith("NOT A RESULT")
    s1 = stats(runs[1:])
    assert s1["falls"] == 1 and verdict(s1).startswith("ok")
    assert verdict(stats([{"fitness": 1.0, "info": {}}] * 3)) == "ok"       # tasks without falls


def test_verdict_allows_one_fall_in_ten_at_any_run_count():
    assert verdict({"falls": 3, "runs": 30}).startswith("ok")
    assert verdict({"falls": 4, "runs": 30}).startswith("NOT A RESULT")
    assert verdict({"falls": 2, "runs": 10}).startswith("NOT A RESULT")
    assert verdict({"falls": 0, "runs": 5}) == "ok"


# --- issue 13: compare-algorithms adds to OUT; fig3a's labels stay inside --------------------

def _cmp(out, **kw):
    from skilldsl.optimize.compare import compare_algorithms
    from skilldsl.tasks.quadratic import NoisyQuadratic
    t = NoisyQuadratic()
    args = dict(budget=16, reps=1, out=out, popsize=4, avg=2, quiet=True)
    args.update(kw)
    return compare_algorithms(t, t.space(), **args)


def test_a_configs_sweep_after_a_comparison_keeps_the_comparison(tmp_path):
    import json
    out = tmp_path / "cmp"
    _cmp(out, algos=("cma", "rwg"))
    r = _cmp(out, algos=("cma",), configs=[(4, 2), (2, 1)])
    assert [a["algo"] for a in r["algorithms"]] == ["cma", "rwg"]          # rwg is not dropped
    assert [c["label"] for c in r["configs"]] == ["2x4x2", "8x2x1"]
    again = _cmp(out, algos=("cma", "rwg"))                                  # a rerun without --configs
    assert [c["label"] for c in again["configs"]] == ["2x4x2", "8x2x1"]
    saved = json.loads((out / "results.json").read_text())
    assert saved["configs"] == again["configs"] and [a["algo"] for a in saved["algorithms"]] == ["cma", "rwg"]
    with pytest.raises(Exception, match="budget 16"):
        _cmp(out, algos=("cma",), budget=80)                                 # other settings: refused


def test_more_repetitions_add_to_the_earlier_ones(tmp_path):
    import json
    out = tmp_path / "cmp"
    first = _cmp(out, algos=("cma", "rwg"), reps=2)
    rep0 = (out / "cma" / "rep0" / "summary.json").read_text()
    r = _cmp(out, algos=("cma",), reps=3)
    cma, rwg = r["algorithms"]
    assert (cma["algo"], cma["reps"], rwg["algo"], rwg["reps"]) == ("cma", 3, "rwg", 2)
    assert cma["per_rep"][:2] == first["algorithms"][0]["per_rep"]       # reps 0 and 1 reused, not rerun
    assert (out / "cma" / "rep0" / "summary.json").read_text() == rep0
    assert (out / "cma" / "rep2" / "summary.json").exists() and not (out / "rwg" / "rep2").exists()
    assert rwg == first["algorithms"][1]
    assert json.loads((out / "results.json").read_text())["algorithms"][0]["reps"] == 3


def test_skipped_configurations_are_named():
    skipped = []
    assert parse_configs("default", 100, skipped) == [(30, 1), (30, 2), (15, 5)]
    assert skipped == [(30, 5), (30, 10), (15, 10)]


def test_fig3a_labels_stay_inside_the_axes():
    from skilldsl.optimize.compare import fig3a
    result = {"task": "t", "budget": 10, "reps": 2, "seed_fitness": {"mean": 1.0},
              "algorithms": [{"algo": a, "popsize": 4, "avg": 2, "mean": m, "stderr": 0.01, "falls": 0, "runs": 10}
                             for a, m in (("cma", 5.0), ("hc", 4.9), ("rwg", -1.0))]}
    fig = fig3a(result, "m")
    fig.canvas.draw()
    ax = fig.get_axes()[0]
    box = ax.get_window_extent()
    texts = [t for t in ax.texts if t.get_text().startswith("falls")]
    assert len(texts) == 3
    for t in texts:
        b = t.get_window_extent()
        assert box.y0 <= b.y0 and b.y1 <= box.y1, t.get_text()


def test_a_finished_repetition_of_another_task_is_refused_not_reused(tmp_path):
    from skilldsl.optimize.compare import compare_algorithms
    from skilldsl.optimize.harness import RunError
    from skilldsl.tasks.quadratic import NoisyQuadratic

    class Moved(NoisyQuadratic):               # the same task, started elsewhere (as walk_front since 512607f)
        def describe(self):
            return {**super().describe(), "start_at": [0.0, 0.0, 90.0]}

    out = tmp_path / "cmp"
    _cmp(out, algos=("cma",))
    rep0 = (out / "cma" / "rep0" / "summary.json").read_text()
    t = Moved()
    with pytest.raises(RunError, match=r"cma[/\\]rep0: a finished run of a different task.*task_config \(start_at\)"):
        compare_algorithms(t, t.space(), budget=16, reps=1, out=out, popsize=4, avg=2, algos=("cma",), quiet=True)
    assert (out / "cma" / "rep0" / "summary.json").read_text() == rep0      # nothing of it touched
