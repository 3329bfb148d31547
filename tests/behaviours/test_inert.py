"""Thresholds that act only through optional roles (drive.NEEDS_ROLES): without the roles their
values change nothing, and a behaviour run says so before it searches them (T006)."""
import pytest

from skilldsl.behaviours import load_behaviour
from skilldsl.behaviours.drive import NEEDS_ROLES, ROLES, SPACE, inert_thresholds
from skilldsl.graph.load import load_agent
from skilldsl.tasks.score import TimeToScore

A0 = "library/agents/A0.agent"
A5 = "library/agents/A5.agent"


def _roles(agent: str) -> dict:
    g = load_agent(agent)
    return load_behaviour(g.behaviour.path, list(g.nodes))[0].skills


def test_the_table_names_real_thresholds_and_roles():
    assert set(NEEDS_ROLES) <= set(SPACE.names)
    assert {r for rs in NEEDS_ROLES.values() for r in rs} <= set(ROLES)


def test_which_thresholds_are_inert_follows_the_roles():
    assert inert_thresholds(_roles(A5)) == {"dribble_sidle_m": ("walk_sidle_left", "walk_sidle_right"),
                                            "pos_sidle_m": ("walk_sidle_left", "walk_sidle_right")}
    a0 = inert_thresholds(_roles(A0))
    assert set(a0) == set(NEEDS_ROLES) and a0["back_fast_dist"] == ("walk_back", "walk_back_fast")
    assert inert_thresholds(ROLES) == {}
    # one curve of the pair is not enough: the behaviour plays curves only with both
    assert "curve_deg" in inert_thresholds(set(ROLES) - {"walk_curve_right"})


# every inert threshold of A0 moved to a value that would switch its use on, were the roles there
MOVED = {"fast_dist": 0.6, "fast_heading_deg": 44.0, "back_dist": 1.9, "back_bearing_deg": 91.0,
         "back_fast_dist": 0.11, "dribble_fast_dist": 0.5, "curve_deg": 1.0, "dribble_curve_deg": 1.0,
         "pos_curve_deg": 1.0, "dribble_sidle_m": 0.01, "pos_sidle_m": 0.01}


def test_inert_thresholds_change_nothing_in_a_whole_game_and_an_active_one_does():
    """One real trial of A0 to its goal: the same time, falls and kicks with
    all eleven inert thresholds moved; moving kick_ball_x, which A0 uses, changes it."""
    assert set(MOVED) == set(inert_thresholds(_roles(A0)))
    t, _ = TimeToScore.load(A0, "behaviour")
    base = t.evaluate({}, 1003).info
    assert base["scored"]
    assert t.evaluate(MOVED, 1003).info == base
    assert t.evaluate({"kick_ball_x": 0.28}, 1003).info != base


def test_a_behaviour_run_warns_of_the_inert_thresholds_it_searches():
    _, d = TimeToScore.load(A5, "behaviour")
    assert [x.code for x in d] == ["T006"] and "dribble_sidle_m, pos_sidle_m" in d[0].message
    assert d[0].severity == "warning" and "--thresholds" in d[0].hint
    _, d = TimeToScore.load(A5, "behaviour", thresholds=("kick_ball_x", "pos_sidle_m"))
    assert [x.code for x in d] == ["T006"] and "1 of the 2" in d[0].message
    _, d = TimeToScore.load(A5, "behaviour", thresholds=("kick_ball_x",))
    assert d == []


SIDLES = ["dribble_sidle_m", "pos_sidle_m"]


@pytest.mark.parametrize("agent, inert", [
    ("A2", ["back_dist", "back_bearing_deg", "back_fast_dist"] + SIDLES),   # the fast walk's role is on
    ("A3", ["back_fast_dist"] + SIDLES),                                    # and the back walk's
    ("A4", SIDLES), ("A5", SIDLES)])
def test_each_step_of_the_library_switches_its_roles_thresholds_on(agent, inert):
    assert list(inert_thresholds(_roles(f"library/agents/{agent}.agent"))) == inert
