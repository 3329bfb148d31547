"""Tasks on the real simulator (short runs; the 15 s walks are marked slow)."""

import pickle

import numpy as np
import pytest

from skilldsl.resources import library_path
from skilldsl.tasks import TASKS, make_task

SK = lambda f: library_path("skills", f)  # noqa: E731


def test_unknown_task_and_skill_are_diagnostics_not_tracebacks(tmp_path):
    t, d = make_task("walk_fornt", SK("walk.skill"), "WalkFront_S")
    assert t is None and d[0].code == "T003" and "walk_front" in d[0].hint
    t, d = make_task("walk_front", SK("walk.skill"), "WalkFront")
    assert t is None and "WalkFront_S" in (d[-1].hint or "")
    t, d = make_task("walk_front", tmp_path / "missing.skill", "X")
    assert t is None and d[0].code == "T001"
    bad = tmp_path / "bad.skill"
    bad.write_text("SKILL X\nKEYFRAME 1\nsetTarget nosuchjoint 3\nwait 0.1\n")
    t, d = make_task("walk_front", bad, "X")
    assert t is None and any(x.is_error for x in d)
    binary = tmp_path / "binary.skill"
    binary.write_bytes(b"\x80SKILL X\n")           # not UTF-8 (the fuzz test's find): a diagnostic
    t, d = make_task("walk_front", binary, "X")
    assert t is None and d[0].code == "T001" and "not UTF-8" in d[0].message


def test_task_is_picklable_and_small_and_its_space_is_the_skill_params():
    t, _ = make_task("walk_front", SK("walk.skill"), "WalkFront_S")
    blob = pickle.dumps(t)
    assert len(blob) < 50_000
    sp = t.space()
    assert len(sp) == 12 and all(n.startswith(("l", "r")) for n in sp.names)
    assert {"Stand", "GetUp_Front", "GetUp_Back"} <= set(pickle.loads(blob).compile_skills(sp.mapping(sp.defaults)))


def test_params_file_values_become_the_seed(tmp_path):
    t, _ = make_task("walk_front", SK("walk.skill"), "WalkFront_S", params={"lhip1": 33.0})
    sp = t.space()
    assert sp.defaults[sp.index("lhip1")] == 33.0
    skills = t.compile_skills(sp.mapping(sp.defaults))
    ref = t.compile_skills({**sp.mapping(sp.defaults), "lhip1": 40.0})
    assert skills["WalkFront_S"] != ref["WalkFront_S"]


def test_kick_scores_ball_displacement_along_the_kick():
    t, _ = make_task("kick", SK("kick.skill"), "Kick_L")
    sp = t.space()
    a = t.evaluate(sp.mapping(sp.defaults), 1)
    b = t.evaluate(sp.mapping(sp.defaults), 1)
    assert a.fitness == b.fitness                                  # same seed, same run
    assert a.fitness == pytest.approx(a.info["ball_dx"])
    assert t.ball()[1] > 0 and make_task("kick", SK("kick.skill"), "Kick_R")[0].ball()[1] < 0


def test_noise_makes_repeated_evaluations_differ_and_seeds_reproduce():
    t, _ = make_task("turn", SK("turn.skill"), "Turn_L", seconds=2.0)
    sp = t.space()
    v = sp.mapping(sp.defaults)
    f = [t.evaluate(v, s).fitness for s in (1, 2, 1)]
    assert f[0] == f[2] and f[0] != f[1]
    quiet, _ = make_task("turn", SK("turn.skill"), "Turn_L", seconds=2.0, noise=False)
    g = [quiet.evaluate(v, s).fitness for s in (1, 2)]
    assert g[0] == g[1]


def test_side_and_turn_direction_follow_the_skill_name():
    tl, _ = make_task("walk_side", SK("side.skill"), "Side_L", seconds=1.0)
    tr, _ = make_task("walk_side", SK("side.skill"), "Side_R", seconds=1.0)

    class R:
        lateral_m = 0.3
        turn_deg = 30.0
        measured_seconds = 10.0
        fell = False
    assert tl.score(R) == 0.3 and tr.score(R) == -0.3
    t, _ = make_task("turn", SK("turn.skill"), "Turn_R")
    assert t.score(R) == -3.0
    R.fell = True                      # a turn that falls (here or when it stops) pays for it
    assert t.score(R) == -3.0 - t.FALL_COST


def test_the_turn_task_stops_the_turn_and_measures_only_the_turn():
    t, _ = make_task("turn", SK("turn.skill"), "Turn_L")
    assert t.plan() == [("Stand", 0.5), ("Turn_L", 3.0), ("Stand", 2.0), ("WalkFront_S", 2.0)]
    ev = t.evaluate(t.space().defaults, 0)
    assert ev.info["measured_seconds"] == pytest.approx(3.0)


# the hand seed of WalkBack_S before it was re-seeded on walk_back_stop (docs/skills.md)
HAND_WALK_BACK = {"b_lhip1": 8.1, "b_lknee1": -72, "b_lankle1": 70.5, "b_rhip1": 23.3, "b_rknee1": -44.2,
                  "b_rankle1": 24.4, "b_lhip2": 10.4, "b_lknee2": -40.9, "b_lankle2": 40.4, "b_rhip2": 16.3,
                  "b_rknee2": -50.2, "b_rankle2": 7.3}


def test_the_back_walk_that_must_stop_charges_the_hand_seeds_fall_in_the_stand():
    """The hand-seed WalkBack_S walks back but falls in the Stand after it: walk_back_stop scores
    that run below zero, where walk_back over the same 3 s does not. The library's seed stops."""
    t, _ = make_task("walk_back_stop", SK("walk.skill"), "WalkBack_S")
    assert t.plan() == [("Stand", 0.5), ("WalkBack_S", 3.0), ("Stand", 2.0), ("WalkFront_S", 2.0)]
    sp = t.space()
    ev = t.evaluate(sp.mapping(sp.vector(HAND_WALK_BACK)), 0)
    assert ev.info["fell"] and ev.info["measured_seconds"] == pytest.approx(3.0)
    moved = -ev.info["forward_m"]
    assert moved > 0.5 and ev.fitness == pytest.approx(moved - t.FALL_COST)
    plain, _ = make_task("walk_back", SK("walk.skill"), "WalkBack_S", seconds=3.0)
    walk_only = plain.evaluate(plain.space().mapping(plain.space().vector(HAND_WALK_BACK)), 0)
    assert not walk_only.info["fell"] and walk_only.fitness > 0.5
    seed = t.evaluate(sp.defaults, 0)
    assert not seed.info["fell"] and seed.fitness > 0.5


@pytest.mark.slow
def test_walk_front_seed_walks_forward_and_reports_gait():
    t, _ = make_task("walk_front", SK("walk.skill"), "WalkFront_S")
    sp = t.space()
    e = t.evaluate(sp.mapping(sp.defaults), 0)
    assert e.fitness > 1.0
    assert e.info["measured_seconds"] == pytest.approx(15.0, abs=0.05)
    for k in ("fell", "falls", "pitch_mean_deg", "flight_fraction"):
        assert k in e.info
    assert t.extra_summary(e.fitness)["speed_mps"] == pytest.approx(e.fitness / 15.0)


@pytest.mark.slow
def test_a_fall_costs_time_in_walk_front():
    t, _ = make_task("walk_front", SK("walk.skill"), "WalkFront_S")
    sp = t.space()
    x = sp.defaults.copy()
    x[sp.index("lankle1")] = sp.lower[sp.index("lankle1")]   # a wild step: the robot falls
    e = t.evaluate(sp.mapping(x), 0)
    assert e.info["fell"] and e.info["falls"] >= 1
    assert e.fitness < t.evaluate(sp.mapping(sp.defaults), 0).fitness


def test_registry():
    assert set(TASKS) == {"walk_front", "walk_back", "walk_back_stop", "walk_side", "walk_front_interleaved", "turn", "kick",
                          "getup"}
    assert all(np.isfinite(c.penalty) for c in TASKS.values())


def test_a_run_records_library_files_wherever_the_library_is_installed():
    t, _ = make_task("turn", SK("turn.skill"), "Turn_L")
    files = t.describe()["files"]
    assert "library/skills/stand.skill" in files and "library/skills/walk.skill" in files
    assert all(f.startswith("library/skills/") for f in files), files   # SK() gives an absolute path
