"""skilldsl progression (issue 11): the A0 -> A5 sequence. The fast tests cover what needs no
long simulation: bad input (a clear message, exit 2, nothing written), the behaviour-role
writing, the agents' text, the re-evaluation figures and progression.json; the slow test runs
--quick end to end on the real simulator and then --resume."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from skilldsl.behaviours import load_behaviour, parse_behaviour
from skilldsl.cli import main
from skilldsl.commands import progression as prog
from skilldsl.graph.checks import check, runnable_diagnostics
from skilldsl.graph.decouple import (
    behaviour_with_roles,
    behaviour_with_values,
    derive_agent,
    with_comment,
    with_params,
)
from skilldsl.graph.load import load_agent
from skilldsl.resources import library_path

A0 = Path(library_path("agents", "A0.agent"))
A0SC = Path(library_path("agents", "A0sc.agent"))
A2_LIB = Path(library_path("agents", "A2.agent"))
BEHAVIOUR = Path(library_path("behaviours", "drive_ball_to_goal.toml"))


def errors(agent) -> list:
    return [d for d in list(agent.diagnostics) + list(check(agent)) + list(runnable_diagnostics(agent))
            if d.is_error]


def run_cli(args, capsys):
    rc = main(["progression", *args])
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err + cap.out
    return rc, cap.out, cap.err


# -- bad input -----------------------------------------------------------------------------------

def test_an_unknown_step_is_named_and_nothing_is_written(tmp_path, capsys):
    rc, _, err = run_cli(["--out", str(tmp_path / "p"), "--steps", "A1,A7", "--quick"], capsys)
    assert rc == 2 and "unknown step 'A7'" in err and "A1, A2, A3, A4, A5" in err
    rc, _, err = run_cli(["--out", str(tmp_path / "p"), "--steps", ",", "--quick"], capsys)
    assert rc == 2 and "names no step" in err
    assert not (tmp_path / "p").exists()


def test_from_must_be_a_runnable_agent(tmp_path, capsys):
    rc, _, err = run_cli(["--from", "README.md", "--out", str(tmp_path / "p")], capsys)
    assert rc == 2 and "not an agent file" in err
    rc, _, err = run_cli(["--from", str(tmp_path / "nope.agent"), "--out", str(tmp_path / "p")], capsys)
    assert rc == 2 and "no such file" in err
    bad = tmp_path / "Bad.agent"
    bad.write_text("AGENT Bad\nUSE Stand\nINITIAL Nowhere\n")
    rc, _, err = run_cli(["--from", str(bad), "--out", str(tmp_path / "p")], capsys)
    assert rc == 2 and "has errors" in err
    rc, _, err = run_cli(["--from", str(A2_LIB), "--out", str(tmp_path / "p")], capsys)
    assert rc == 2 and "already has WalkFront_F" in err
    assert not (tmp_path / "p").exists()


def test_an_out_that_is_an_input_is_refused(tmp_path, capsys):
    rc, _, err = run_cli(["--out", str(A0), "--quick"], capsys)
    assert rc == 2 and "not a folder" in err
    rc, _, err = run_cli(["--out", str(A0.parent), "--quick"], capsys)
    assert rc == 2 and "choose another folder" in err
    rc, _, err = run_cli(["--out", str(library_path("skills")), "--quick"], capsys)
    assert rc == 2 and "inputs" in err and "choose another folder" in err


def test_folders_options_and_step_order_are_checked_before_anything_runs(tmp_path, capsys):
    rc, _, err = run_cli(["--out", str(tmp_path / "p"), "--steps", "A3", "--quick"], capsys)
    assert rc == 2 and "A2" in err and "run that step first" in err and not (tmp_path / "p").exists()
    rc, _, err = run_cli(["--out", str(tmp_path / "p"), "--resume", "--quick"], capsys)
    assert rc == 2 and "no progression to continue" in err
    (tmp_path / "q").mkdir()
    (tmp_path / "q" / "notes.txt").write_text("mine")
    rc, _, err = run_cli(["--out", str(tmp_path / "q"), "--quick"], capsys)
    assert rc == 2 and "not empty" in err and "notes.txt" in err
    assert [f.name for f in (tmp_path / "q").iterdir()] == ["notes.txt"]
    rc, _, err = run_cli(["--out", str(tmp_path / "r"), "--budget", "3", "--popsize", "4", "--avg", "1"], capsys)
    assert rc == 2 and "smaller than one generation" in err
    assert main(["progression", "--out", str(tmp_path / "r"), "--popsize", "1"]) == 2     # argparse: CMA-ES needs 2
    rc, _, err = run_cli(["--out", str(tmp_path / "m"), "--quick", "--finalist-margin", "2"], capsys)
    assert rc == 2 and "--finalist-margin needs --finalists" in err and not (tmp_path / "m").exists()
    assert main(["progression", "--out", str(tmp_path / "m"), "--finalist-margin", "-1"]) == 2   # argparse: >= 0


def test_a_progression_folder_is_resumed_only_with_its_own_options(tmp_path, capsys):
    out = tmp_path / "p"
    out.mkdir()
    settings = {"from": prog.default_source(), "budget": 8, "popsize": 4, "avg": 1, "seed": 0, "cap_s": 60.0,
                "reeval_runs": 3}
    prog.write_state(out, {"command": "skilldsl progression --quick", "settings": settings, "steps": []})
    assert not list(out.glob("*.tmp"))
    rc, _, err = run_cli(["--out", str(out), "--quick"], capsys)
    assert rc == 2 and "already holds a progression" in err and "--resume" in err
    rc, _, err = run_cli(["--out", str(out), "--resume"], capsys)          # the defaults, not --quick's
    assert rc == 2 and "budget" in err and "same options" in err
    # a record without sigma0 ran with 1: another step size is another progression
    rc, _, err = run_cli(["--out", str(out), "--resume", "--quick", "--sigma0", "0.3"], capsys)
    assert rc == 2 and "sigma0" in err and "same options" in err
    # nor without finalists: it ran with none
    rc, _, err = run_cli(["--out", str(out), "--resume", "--quick", "--finalists", "3"], capsys)
    assert rc == 2 and "finalists" in err and "same options" in err
    # nor without common seeds: its searches gave each evaluation its own trial
    rc, _, err = run_cli(["--out", str(out), "--resume", "--quick", "--common-seeds"], capsys)
    assert rc == 2 and "common_seeds" in err and "same options" in err
    # nor without a finalist margin: it chose the best mean
    settings["finalists"] = 3
    prog.write_state(out, {"command": "skilldsl progression --quick", "settings": settings, "steps": []})
    rc, _, err = run_cli(["--out", str(out), "--resume", "--quick", "--finalists", "3", "--finalist-margin", "2"],
                         capsys)
    assert rc == 2 and "finalist_margin" in err and "same options" in err and "common_seeds" not in err
    (out / prog.STATE).write_text("[1, 2]")
    rc, _, err = run_cli(["--out", str(out), "--resume", "--quick"], capsys)
    assert rc == 2 and "not a progression record" in err


def test_the_steps():
    assert prog.parse_steps(None) == list(prog.STEPS)
    assert [s.name for s in prog.parse_steps("a5, A2")] == ["A2", "A5"]
    assert [s.folder for s in prog.STEPS] == ["A1-WalkFront_S", "A2-WalkFront_F", "A3-WalkBack_S",
                                              "A4-WalkBack_F", "A5-behaviour"]
    from skilldsl.behaviours.drive import ROLES
    assert prog.fast_role(prog.STEPS[1]) == "walk_front_fast" and prog.fast_role(prog.STEPS[2]) == "walk_back"
    assert prog.fast_role(prog.STEPS[3]) == ("walk_back_fast" if "walk_back_fast" in ROLES else None)


# -- the behaviour's roles -----------------------------------------------------------------------

def test_roles_are_written_into_the_behaviour_file():
    text = BEHAVIOUR.read_text()
    new = behaviour_with_roles(text, {"walk_front_fast": "WalkFront_F", "walk_back": "WalkBack_S"}, note="A3")
    skills = tomllib.loads(new)["skills"]
    assert skills["walk_front_fast"] == "WalkFront_F" and skills["walk_back"] == "WalkBack_S"
    assert tomllib.loads(new)["params"] == tomllib.loads(text)["params"]
    # the commented-out line and its comment stay; the active line follows them
    lines = new.splitlines()
    i = lines.index('walk_back = "WalkBack_S"   # A3')
    assert lines[i - 2].startswith("# walk_back =") and lines[i - 1].lstrip().startswith("#")
    names = ["Stand", "WalkFront_S", "WalkFront_F", "WalkBack_S", "Turn_L", "Turn_R", "Side_L", "Side_R",
             "Kick_L", "Kick_R", "GetUp_Front", "GetUp_Back"]
    spec, diags = parse_behaviour(new, "b.toml", names)
    assert spec is not None and not [d for d in diags if d.is_error]
    # an active line gets the new value; a table without the role gets a line; no table: one is added
    again = behaviour_with_roles(new, {"walk_back": "Side_L"})
    assert tomllib.loads(again)["skills"]["walk_back"] == "Side_L" and again.count("\nwalk_back = ") == 1
    assert tomllib.loads(behaviour_with_roles("[params]\n", {"stand": "Stand"})) == {"params": {}, "skills": {"stand": "Stand"}}
    with pytest.raises(ValueError):
        behaviour_with_roles(text, {"walk back": "X"})


def test_thresholds_are_set_in_the_behaviour_file_and_the_rest_is_kept():
    text = BEHAVIOUR.read_text()
    new = behaviour_with_values(text, {"dribble_fast_dist": 2, "fast_dist": 1.25}, note="A2's start")
    got, was = tomllib.loads(new), tomllib.loads(text)
    assert got["params"] == {**was["params"], "dribble_fast_dist": 2.0, "fast_dist": 1.25}
    assert got["skills"] == was["skills"] and got["behaviour"] == was["behaviour"]
    assert "dribble_fast_dist = 2.0   # A2's start" in new.splitlines()
    # the other lines, comments included, are the file's own
    assert [ln for ln in new.splitlines() if "dribble_fast_dist" not in ln and not ln.startswith("fast_dist")] == \
        [ln for ln in text.splitlines() if "dribble_fast_dist" not in ln and not ln.startswith("fast_dist")]
    # a threshold the table lacks is added to it (before [skills]); no [params] table: one is added
    added = tomllib.loads(behaviour_with_values('[params]\nfast_dist = 1.0\n\n[skills]\nstand = "Stand"\n',
                                                {"lost_s": 3}))
    assert added == {"params": {"fast_dist": 1.0, "lost_s": 3.0}, "skills": {"stand": "Stand"}}
    assert tomllib.loads(behaviour_with_values('[skills]\nstand = "Stand"\n', {"lost_s": 3})) == \
        {"params": {"lost_s": 3.0}, "skills": {"stand": "Stand"}}
    for bad in ({"fast dist": 1.0}, {"fast_dist": float("nan")}):
        with pytest.raises(ValueError):
            behaviour_with_values(text, bad)


def test_with_comment_replaces_the_leading_comment_block():
    assert with_comment("# old\n# older\nAGENT A\n# kept\n", "new\nlines") == "# new\n# lines\nAGENT A\n# kept\n"
    assert with_comment("AGENT A\n", None) == "AGENT A\n"


# -- the agents' text ----------------------------------------------------------------------------

def test_the_decoupled_start_and_the_next_agent_have_the_library_shape(tmp_path):
    """The library's A1-A5 are the progression from A0sc: its steps A1 and A2 give A2's graph."""
    a1, _ = with_params(A0SC, "WalkFront_S", {"lhip1": 41.0}, tmp_path / "A1.agent", comment="Agent A1")
    assert a1.read_text().startswith("# Agent A1\nAGENT A1\n")
    w = derive_agent(a1, tmp_path / "A2_start.agent", decouple=("WalkFront_S", "WalkFront_F"),
                     fast_params=tmp_path / "walk_front_f_start.toml", roles={"walk_front_fast": "WalkFront_F"},
                     behaviour=tmp_path / "behaviour_a2.toml", comment="start")
    assert set(w) == {"agent", "params", "behaviour"}
    text = w["agent"].read_text()
    for line in ('AGENT A2_start', 'SKILL WalkFront_F = WalkFront_S WITH "walk_front_f_start.toml"',
                 'WalkFront_F -> WalkFront_S, WalkFront_F', 'REQUIRE WalkFront_F ONLY_VIA WalkFront_S',
                 'SKILL WalkFront_S WITH "walk_front_s.toml"', 'SKILL WalkCurve_L WITH "walk_front_s.toml"'):
        assert line in [ln.split("#", 1)[0].rstrip() for ln in text.splitlines()], line
    assert 'BEHAVIOUR DriveBallToGoal WITH "behaviour_a2.toml"' in text
    start = load_agent(w["agent"])
    assert not errors(start)
    # the starting values are WalkFront_S's own, and the behaviour now asks for the fast walk
    assert start.nodes["WalkFront_F"].values() == start.nodes["WalkFront_S"].values()
    spec, diags = load_behaviour(start.behaviour.path, list(start.nodes))
    assert not [d for d in diags if d.is_error] and spec.skills["walk_front_fast"] == "WalkFront_F"
    # the optimised answer goes into its own file; the agent has the library A2's graph
    a2, _ = with_params(w["agent"], "WalkFront_F", {"lhip1": 44.0}, tmp_path / "A2.agent",
                        params=tmp_path / "walk_front_f.toml")
    g, lib = load_agent(a2), load_agent(A2_LIB)
    assert not errors(g) and g.name == "A2"
    assert set(g.edges) == set(lib.edges) and set(g.nodes) == set(lib.nodes)
    assert g.nodes["WalkFront_F"].params == {"lhip1": 44.0} and g.nodes["WalkFront_S"].params == {"lhip1": 41.0}
    assert Path(g.behaviour.path) == tmp_path / "behaviour_a2.toml"
    # the library is never written
    assert "walk_front_fast = \"WalkFront_F\"\n" not in (A0SC.parent.parent / "behaviours" / "drive_ball_to_goal_a0sc.toml").read_text()


def test_derive_agent_refuses_bad_roles_and_writes_nothing(tmp_path):
    with pytest.raises(ValueError, match="would not load"):
        derive_agent(A0, tmp_path / "A3_start.agent", roles={"walk_back": "NoSuchSkill"})
    with pytest.raises(ValueError, match="cannot decouple"):
        derive_agent(A0, tmp_path / "A2_start.agent", decouple=("NoSuch", "WalkFront_F"))
    assert not list(tmp_path.iterdir())


# -- progression.json's figures ------------------------------------------------------------------

def test_reevaluation_reads_the_runs_own_log(tmp_path):
    recs = [{"phase": "seed", "fitness": -60.0, "info": {"outcome": "cap", "falls": 2, "time_s": 60.0}},
            {"phase": "final", "fitness": -30.0, "info": {"outcome": "goal", "falls": 1, "time_s": 30.0}},
            {"phase": "final", "fitness": -50.0, "info": {"outcome": "goal", "falls": 0, "time_s": 50.0}},
            {"phase": "final", "fitness": -60.0, "info": {"outcome": "stuck", "falls": 3, "time_s": 60.0}}]
    (tmp_path / "evaluations.jsonl").write_text("".join(json.dumps(r) + "\n" for r in recs))
    t = prog.reevaluation(tmp_path)
    assert t["runs"] == 3 and t["mean_s"] == pytest.approx(46.667, abs=1e-3)
    assert t["stderr_s"] == pytest.approx(8.819, abs=1e-3)
    assert (t["goals"], t["caps"], t["falls"], t["stuck"]) == (2, 1, 4, 1)
    assert prog.reevaluation(tmp_path, "seed")["caps"] == 1
    assert prog.reevaluation(tmp_path / "none") is None


# -- end to end (real simulation) ----------------------------------------------------------------

@pytest.mark.slow
def test_quick_progression_end_to_end_and_resume(tmp_path, capsys):
    out = tmp_path / "prog"
    rc = main(["progression", "--quick", "--out", str(out), "--workers", "2", "-q"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    state = json.loads((out / prog.STATE).read_text())
    assert [r["step"] for r in state["steps"]] == ["A1", "A2", "A3", "A4", "A5"]
    for r in state["steps"]:
        t = r["time_to_score"]
        assert t["runs"] == prog.QUICK["reeval"] and 0 < t["mean_s"] <= prog.QUICK["cap"]
        assert {"stderr_s", "goals", "caps", "falls"} <= set(t) and t["goals"] + t["caps"] == t["runs"]
        assert r["budget"] == prog.QUICK["budget"] and r["wall_seconds"] > 0
        assert (out / f"{r['step']}-{r['node']}" / "summary.json").exists() and r["kept"] in ("answer", "seed")
    for name in ("A1", "A2", "A3", "A4", "A5"):
        g = load_agent(out / f"{name}.agent")
        assert g.name == name and not errors(g), name
        spec, diags = load_behaviour(g.behaviour.path, list(g.nodes))
        assert spec is not None and not [d for d in diags if d.is_error]
    a2 = load_agent(out / "A2.agent")
    assert load_behaviour(a2.behaviour.path, list(a2.nodes))[0].skills["walk_front_fast"] == "WalkFront_F"
    a5 = load_agent(out / "A5.agent")
    roles = load_behaviour(a5.behaviour.path, list(a5.nodes))[0].skills
    assert roles["walk_back"] == "WalkBack_S" and roles["walk_front_fast"] == "WalkFront_F"
    assert set(a5.nodes) >= {"WalkFront_F", "WalkBack_F"} and Path(a5.behaviour.path).parent == out
    # A1 carries the start agent's behaviour file: every agent reads only the folder (and skills by name)
    a1 = load_agent(out / "A1.agent")
    assert Path(a1.behaviour.path).parent == out and Path(a1.behaviour.path).read_text() == BEHAVIOUR.read_text()
    # each agent runs the answer, or the starting values where the answer was no better
    s1 = json.loads((out / "A1-WalkFront_S" / "summary.json").read_text())
    rec = state["steps"][0]
    assert rec["kept"] == ("answer" if s1["better_than_seed"] else "seed")
    want = s1["params"] if rec["kept"] == "answer" else load_agent(A0).nodes["WalkFront_S"].values()
    assert load_agent(out / "A1.agent").nodes["WalkFront_S"].values() == pytest.approx(want)
    assert rec["time_to_score"] == (rec["answer_time_to_score"] if rec["kept"] == "answer" else rec["seed_time_to_score"])
    # the answer and the starting values ran the same trials: their difference is paired
    for r in state["steps"]:
        d = r["answer_minus_start_s"]
        assert d["paired"] is True and d["runs"] == prog.QUICK["reeval"]
        assert d["mean_s"] == pytest.approx(r["answer_time_to_score"]["mean_s"] - r["seed_time_to_score"]["mean_s"], abs=2e-3)
    # --resume after a finished progression: nothing runs, nothing changes
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    text = (out / prog.STATE).read_text()
    rc = main(["progression", "--quick", "--out", str(out), "--workers", "2", "-q", "--resume"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert cap.out.count(": done (") == 5
    assert (out / prog.STATE).read_text() == text
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()} == before


def test_role_thresholds_are_optimised_with_the_node_and_the_curves_follow_the_walk(tmp_path, capsys):
    out = tmp_path / "prog"
    rc = main(["progression", "--from", str(library_path("agents", "A0sc.agent")), "--out", str(out),
               "--steps", "A1,A2", "--role-thresholds", "--budget", "2", "--popsize", "2", "--avg", "1",
               "--cap", "4", "--reeval", "1", "--workers", "1", "-q"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "A2: WalkFront_F with the thresholds fast_dist, fast_heading_deg, dribble_fast_dist" in cap.out
    assert "A2: the start switches on dribble_fast_dist = 2 (0, off, where it starts from)" in cap.out
    state = json.loads((out / prog.STATE).read_text())
    assert "--role-thresholds" in state["command"]
    r1, r2 = state["steps"]
    assert r1["thresholds"] == [] and r2["thresholds"] == ["fast_dist", "fast_heading_deg", "dribble_fast_dist"]
    # A1: the walk's answer went into both curves, which read the walk's new file
    a1 = load_agent(out / "A1.agent")
    assert {a1.nodes[n].params_file for n in ("WalkFront_S", "WalkCurve_L", "WalkCurve_R")} == {out / "walk_front_s.toml"}
    # A2: its start reads the role's behaviour file, A2 its own with the thresholds; no stage agent is left
    start, a2 = load_agent(out / "A2_start.agent"), load_agent(out / "A2.agent")
    assert Path(start.behaviour.path) == out / "behaviour_a2_start.toml"
    assert Path(a2.behaviour.path) == out / "behaviour_a2.toml" and not errors(a2)
    assert not (out / "A2_skill.agent").exists()
    assert [Path(f).name for f in r2["files"][:2]] == ["walk_front_f.toml", "behaviour_a2.toml"]
    s2 = json.loads((out / "A2-WalkFront_F" / "summary.json").read_text())
    spec = load_behaviour(a2.behaviour.path, list(a2.nodes))[0]
    first = load_behaviour(start.behaviour.path, list(start.nodes))[0]
    assert spec.skills["walk_front_fast"] == "WalkFront_F" and spec.skills["walk_curve_left"] == "WalkCurve_L"
    # the dribble with the fast walk, off in A0sc, starts on (2 m); every other threshold is A1's
    was = load_behaviour(load_agent(out / "A1.agent").behaviour.path, list(start.nodes))[0]
    assert was.values["dribble_fast_dist"] == 0.0 and first.values["dribble_fast_dist"] == 2.0
    assert {k: v for k, v in first.values.items() if k != "dribble_fast_dist"} == \
        {k: v for k, v in was.values.items() if k != "dribble_fast_dist"}
    seed = [json.loads(ln) for ln in (out / "A2-WalkFront_F" / "evaluations.jsonl").read_text().splitlines()
            if json.loads(ln).get("phase") == "seed"]
    assert seed and all(r["params"]["dribble_fast_dist"] == 2.0 for r in seed)
    # what a resume of the step reads back from its checkpoint: the node's values and the thresholds
    assert prog._begun_with(out / "A2-WalkFront_F") == set(start.nodes["WalkFront_F"].values()) | set(r2["thresholds"])
    assert prog._begun_with(out / "A1-WalkFront_S") == set(a1.nodes["WalkFront_S"].values())
    (out / "A1-WalkFront_S" / "checkpoint.json").write_text("{not json")
    assert prog._begun_with(out / "A1-WalkFront_S") is None and prog._begun_with(out / "nothing") is None
    # the answer's thresholds in the behaviour, its walk values in the node (or the start's, kept)
    want = s2["params"] if r2["kept"] == "answer" else {**start.nodes["WalkFront_F"].values(), **{
        k: first.values[k] for k in r2["thresholds"]}}
    for k in r2["thresholds"]:
        assert spec.values[k] == pytest.approx(want[k])
    assert a2.nodes["WalkFront_F"].values() == pytest.approx({k: v for k, v in want.items() if k not in r2["thresholds"]})
    # every other threshold is the start's
    assert {k: v for k, v in spec.values.items() if k not in r2["thresholds"]} == \
        pytest.approx({k: v for k, v in first.values.items() if k not in r2["thresholds"]})


def test_step_thresholds_only_with_the_option_and_a_role():
    a1, a2, a3, a4, a5 = prog.STEPS
    assert prog.step_thresholds(a2, False) == () and prog.step_thresholds(a1, True) == ()
    assert prog.step_thresholds(a5, True) == ()
    assert prog.step_thresholds(a2, True) == ("fast_dist", "fast_heading_deg", "dribble_fast_dist")
    assert prog.step_thresholds(a3, True) == ("back_dist", "back_bearing_deg", "close_ball_x")
    assert prog.step_thresholds(a4, True) == ("back_fast_dist",)


def test_a_use_of_the_role_that_is_off_starts_on_and_one_that_is_on_is_kept():
    a1, a2, a3, a4, a5 = prog.STEPS
    on = prog.step_thresholds(a2, True)
    # A1 dribbles with the slow walk only (dribble_fast_dist 0): step A2 starts it at 2 m
    assert prog.start_values(a2, on, Path(library_path("agents", "A1.agent"))) == {"dribble_fast_dist": 2.0}
    # the library's A5 dribbles with the fast walk already (0.05 m): its value is kept
    assert prog.start_values(a2, on, Path(library_path("agents", "A5.agent"))) == {}
    # without --role-thresholds the step sets nothing, nor do the steps without starts
    assert prog.start_values(a2, (), Path(library_path("agents", "A1.agent"))) == {}
    assert prog.start_values(a3, prog.step_thresholds(a3, True), Path(library_path("agents", "A2.agent"))) == {}


def test_role_thresholds_added_on_resume_apply_to_the_steps_not_yet_run(tmp_path, capsys):
    out = tmp_path / "prog"
    common = ["--out", str(out), "--budget", "2", "--popsize", "2", "--avg", "1", "--cap", "4", "--reeval", "1",
              "--workers", "1", "-q"]
    assert main(["progression", "--steps", "A1", *common]) == 0, capsys.readouterr().err
    first = json.loads((out / prog.STATE).read_text())["command"]
    rc = main(["progression", "--steps", "A1,A2", "--role-thresholds", "--resume", *common])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "A1: done (" in cap.out
    state = json.loads((out / prog.STATE).read_text())
    assert state["command"] == first and "--role-thresholds" not in first
    assert len(state["resumed_with"]) == 1 and "--role-thresholds" in state["resumed_with"][0]
    r1, r2 = state["steps"]
    assert r1["thresholds"] == [] and r2["thresholds"] == ["fast_dist", "fast_heading_deg", "dribble_fast_dist"]
    assert Path(load_agent(out / "A2.agent").behaviour.path) == out / "behaviour_a2.toml"


# -- a progression begun after A1 (--from AGENT --steps A3,...) ----------------------------------

TINY = ["--budget", "2", "--popsize", "2", "--avg", "1", "--cap", "4", "--reeval", "1", "--workers", "1", "-q"]


def _reads(agent) -> list[Path]:
    """The files an agent reads but its USE skill files (which come from the library by name)."""
    return [Path(n.params_file) for n in agent.nodes.values() if n.params_file is not None] + [Path(agent.behaviour.path)]


def test_a_frozen_copy_holds_every_value_and_refuses_a_clash(tmp_path):
    from skilldsl.graph.decouple import frozen_copy
    written = frozen_copy(A2_LIB, tmp_path / "A2.agent", comment="a copy")
    copy, lib = load_agent(tmp_path / "A2.agent"), load_agent(A2_LIB)
    assert written[-1] == tmp_path / "A2.agent" and copy.name == "A2" and not errors(copy)
    assert copy.file.text.startswith("# a copy\nAGENT A2\n")
    # the same nodes, values and behaviour, each read from a file in the copy's folder
    assert set(copy.nodes) == set(lib.nodes) and set(copy.edges) == set(lib.edges)
    assert {n: copy.nodes[n].values() for n in copy.nodes} == {n: lib.nodes[n].values() for n in lib.nodes}
    assert all(f.parent == tmp_path for f in _reads(copy)) and sorted(written[:-1]) == sorted(set(_reads(copy)))
    assert load_behaviour(copy.behaviour.path, list(copy.nodes))[0].values == \
        load_behaviour(lib.behaviour.path, list(lib.nodes))[0].values
    # a file it would carry under a name reserved for later: refused, nothing written
    other = tmp_path / "other"
    with pytest.raises(ValueError, match="walk_front_s.toml.*written later"):
        frozen_copy(A2_LIB, other / "A2.agent", reserved={"walk_front_s.toml"})
    assert not other.exists() or not list(other.iterdir())
    with pytest.raises(ValueError, match="another folder"):
        frozen_copy(tmp_path / "A2.agent", tmp_path / "B.agent")


def test_a_progression_begins_at_a_later_step_from_an_agent_anywhere(tmp_path, capsys):
    # an A2 outside the library, reading its own files there
    from skilldsl.graph.decouple import frozen_copy
    frozen_copy(A2_LIB, tmp_path / "mine" / "MyA2.agent")
    src, out = tmp_path / "mine" / "MyA2.agent", tmp_path / "prog"
    rc, text, err = run_cli(["--from", str(src), "--out", str(out), "--steps", "A3", *TINY], capsys)
    assert rc == 0, err
    assert "== step A3 (1 of 1)" in text and "A2.agent" in text
    assert "A3: the answer minus the starting values: " in text and "(one trial each: no spread to measure)" in text
    state = json.loads((out / prog.STATE).read_text())
    assert state["given"] == {"step": "A2", "agent": "A2.agent", "from": str(src)}
    assert [r["step"] for r in state["steps"]] == ["A3"] and state["steps"][0]["from"].endswith("A2.agent")
    # A2.agent is the given agent, copied with its files; A3 starts from it as from a step's agent
    given, mine = load_agent(out / "A2.agent"), load_agent(src)
    assert given.name == "A2" and {n: v.values() for n, v in given.nodes.items()} == \
        {n: v.values() for n, v in mine.nodes.items()}
    start = load_agent(out / "A3_start.agent")
    assert load_behaviour(start.behaviour.path, list(start.nodes))[0].skills["walk_back"] == "WalkBack_S"
    # every agent in the folder reads only the folder (and the library's skills, by name)
    for name in ("A2", "A3_start", "A3"):
        a = load_agent(out / f"{name}.agent")
        assert not errors(a) and all(f.parent == out for f in _reads(a)), name
    # a resume without --steps continues with the steps after the given one; an earlier step is refused
    rc, text, err = run_cli(["--from", str(src), "--out", str(out), "--resume", *TINY], capsys)
    assert rc == 0 and "A3: done (" in text and "== step A4 (2 of 3)" in text, err
    assert [r["step"] for r in json.loads((out / prog.STATE).read_text())["steps"]] == ["A3", "A4", "A5"]
    rc, _, err = run_cli(["--from", str(src), "--out", str(out), "--steps", "A2,A3", "--resume", *TINY], capsys)
    assert rc == 2 and "begins at step A3" in err and "copied as A2.agent" in err


def test_a_later_first_step_checks_its_agent_before_anything_is_written(tmp_path, capsys):
    # step A4 decouples WalkBack_F itself: an agent that has it is refused
    a4 = Path(library_path("agents", "A4.agent"))
    rc, _, err = run_cli(["--from", str(a4), "--out", str(tmp_path / "p"), "--steps", "A4,A5", *TINY], capsys)
    assert rc == 2 and "already has WalkBack_F" in err and "such as A3" in err
    # a file the agent reads named as one a later step writes: refused, the folder not made
    from skilldsl.graph.decouple import frozen_copy
    mine = tmp_path / "mine"
    frozen_copy(A2_LIB, mine / "X.agent")
    (mine / "walk_front_s.toml").rename(mine / "walk_back_f.toml")
    (mine / "X.agent").write_text((mine / "X.agent").read_text().replace('"walk_front_s.toml"', '"walk_back_f.toml"'))
    assert not errors(load_agent(mine / "X.agent"))
    rc, _, err = run_cli(["--from", str(mine / "X.agent"), "--out", str(tmp_path / "q"), "--steps", "A3", *TINY], capsys)
    assert rc == 2 and "walk_back_f.toml" in err and "written later" in err and "nothing was run" in err
    assert not (tmp_path / "q").exists()
    # without --from, a later first step still needs the step before in the folder
    rc, _, err = run_cli(["--out", str(tmp_path / "r"), "--steps", "A3", "--quick"], capsys)
    assert rc == 2 and "run that step first" in err and not (tmp_path / "r").exists()


def test_a_progression_may_begin_at_A2_from_an_A1(tmp_path, capsys):
    """The library's A1 (step A1 of the progression from A0sc) starts step A2 as the progression's
    own A1.agent would: the same start, the dribble with the fast walk switched on."""
    a1, out = Path(library_path("agents", "A1.agent")), tmp_path / "prog"
    rc, text, err = run_cli(["--from", str(a1), "--out", str(out), "--steps", "A2", "--role-thresholds", *TINY], capsys)
    assert rc == 0, err
    assert json.loads((out / prog.STATE).read_text())["given"]["step"] == "A1"
    assert "A2: the start switches on dribble_fast_dist = 2" in text
    start, lib = load_agent(out / "A2_start.agent"), load_agent(a1)
    assert {n: start.nodes[n].values() for n in lib.nodes} == {n: lib.nodes[n].values() for n in lib.nodes}
    assert start.nodes["WalkFront_F"].values() == lib.nodes["WalkFront_S"].values()
    assert load_behaviour(start.behaviour.path, list(start.nodes))[0].values["dribble_fast_dist"] == 2.0
