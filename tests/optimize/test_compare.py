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
