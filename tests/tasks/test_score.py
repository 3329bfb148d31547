"""The time-to-score task on the real simulator: the referee, the pre-flight, determinism."""

import concurrent.futures as cf

import pytest

from skilldsl.graph.load import load_agent
from skilldsl.tasks.score import ScoreSetupError, ScoreTrial, load_scoring, run_trial, score_trial, summarise

A0 = "library/agents/A0.agent"


@pytest.fixture(scope="module")
def scoring():
    return load_scoring(A0)


def test_ball_in_the_goal_scores_at_once(scoring):
    agent, world, factory, kicks = scoring
    r = run_trial(agent, world, factory, 0, cap_s=5.0, ball=(9.3, 0.0))
    assert r.outcome == "goal" and r.scored and r.time_s <= 0.06


def test_own_goal_counts_as_the_cap(scoring):
    agent, world, factory, kicks = scoring
    r = run_trial(agent, world, factory, 0, cap_s=5.0, ball=(-9.3, 0.2))
    assert r.outcome == "own_goal" and r.time_s == 5.0


def test_ball_beside_the_goal_is_put_back_on_the_line(scoring):
    agent, world, factory, kicks = scoring
    r = run_trial(agent, world, factory, 0, cap_s=1.0, ball=(9.3, 2.0))
    assert r.outcome == "cap" and r.kick_ins == 1
    x, y, _ = world.ball_position()
    assert x == pytest.approx(9.0 - 0.042, abs=0.01) and y == pytest.approx(2.0, abs=0.01)


def test_over_the_touchline_is_a_kick_in(scoring):
    agent, world, factory, kicks = scoring
    r = run_trial(agent, world, factory, 0, cap_s=1.0, ball=(3.0, -6.2))
    assert r.kick_ins == 1 and abs(world.ball_position()[1]) < 6.0


def test_a_trial_is_deterministic_for_its_seed_on_any_executor():
    a = score_trial(A0, 5, cap_s=15.0)
    b = score_trial(A0, 5, cap_s=15.0)
    with cf.ProcessPoolExecutor(1) as ex:
        c = ex.submit(score_trial, A0, 5, cap_s=15.0).result()
    assert a.to_json()["log"] == b.to_json()["log"] == c.to_json()["log"]
    assert a.time_s == c.time_s and a.falls == c.falls and a.time_in == c.time_in
    assert a.sim_seconds == pytest.approx(15.0) and a.outcome in ("cap", "goal", "stuck")
    assert sum(a.time_in.values()) == pytest.approx(a.sim_seconds)


def test_json_round_trip(scoring):
    agent, world, factory, kicks = scoring
    r = run_trial(agent, world, factory, 2, cap_s=6.0, record_paths=True)
    back = ScoreTrial.from_json(r.to_json(paths=True))
    assert back.to_json(paths=True) == r.to_json(paths=True)
    assert r.path.shape[1] == 3 and len(r.path) == len(r.ball_path) >= 50
    s = summarise([r, back])
    assert s["runs"] == 2 and s["mean_s"] == r.time_s


def test_an_agent_without_getups_or_behaviour_is_refused_before_simulating(tmp_path):
    body = open(A0).read()
    no_getups = "\n".join(l for l in body.splitlines() if not l.startswith("ON FALL"))
    p = tmp_path / "nogetup.agent"
    p.write_text(no_getups.replace('"../behaviours/', '"behaviours/'))
    (tmp_path / "behaviours").mkdir()
    (tmp_path / "behaviours" / "drive_ball_to_goal.toml").write_text(
        open("library/behaviours/drive_ball_to_goal.toml").read())
    with pytest.raises(ScoreSetupError) as e:
        load_scoring(str(p))
    msgs = [d for d in e.value.diagnostics if d.severity == "error"]
    assert msgs and all(d.span is not None for d in msgs)
    assert any("front" in d.message.lower() or "get-up" in d.message.lower() for d in msgs)
    q = tmp_path / "nobeh.agent"
    q.write_text("\n".join(l for l in body.splitlines() if not l.startswith("BEHAVIOUR")))
    with pytest.raises(ScoreSetupError) as e:
        load_scoring(str(q))
    assert any("behaviour" in d.message.lower() for d in e.value.diagnostics)
    assert load_agent(A0).behaviour is not None
