"""Optimising one skill node inside an agent under time-to-score (issue 11's first step)."""

import json
from pathlib import Path

import pytest

from skilldsl.cli import main
from skilldsl.files import OutputRefused
from skilldsl.graph.decouple import with_params
from skilldsl.graph.load import load_agent
from skilldsl.tasks.score import TimeToScore

A0 = "library/agents/A0.agent"


def test_with_params_writes_the_node_file_and_a_renamed_agent(tmp_path):
    a, p = with_params(A0, "WalkFront_S", {"lhip1": 41.5, "lknee1": -79.0}, tmp_path / "A1.agent")
    g = load_agent(a)
    assert not [d for d in g.diagnostics if d.severity == "error"]
    assert g.name == "A1" and g.nodes["WalkFront_S"].params == {"lhip1": 41.5, "lknee1": -79.0}
    assert g.behaviour is not None and g.behaviour.path.exists()
    assert g.getup_for("back") == "GetUp_Back" and set(g.edges) == set(load_agent(A0).edges)
    # an agent that already gives the node a file gets the new one instead
    (tmp_path / "sub").mkdir()
    a2, _ = with_params(a, "WalkFront_S", {"lhip1": 43.0}, tmp_path / "sub" / "A1b.agent")
    assert load_agent(a2).nodes["WalkFront_S"].params == {"lhip1": 43.0}
    assert sum(l.startswith("SKILL WalkFront_S") for l in a2.read_text().splitlines()) == 1


def test_with_params_freeze_carries_the_library_files_it_reads(tmp_path):
    """A progression's first step starts from a library agent; with freeze its agent carries the
    behaviour (and every other WITH file) it read, so its folder can be moved and the library
    edited without changing it. USE names still come from the library."""
    from skilldsl.resources import library_path
    sc = library_path("agents", "A0sc.agent")
    plain, _ = with_params(sc, "WalkFront_S", {"lhip1": 41.5}, tmp_path / "plain" / "A1.agent")
    assert '"../behaviours/' not in plain.read_text()            # rebased into the library, not copied
    assert load_agent(plain).behaviour.path.resolve().parent == Path(library_path("behaviours")).resolve()
    a, p = with_params(sc, "WalkFront_S", {"lhip1": 41.5}, tmp_path / "run" / "A1.agent", freeze=True)
    beh = tmp_path / "run" / "drive_ball_to_goal_a0sc.toml"
    assert beh.read_text() == Path(library_path("behaviours", "drive_ball_to_goal_a0sc.toml")).read_text()
    assert 'BEHAVIOUR DriveBallToGoal WITH "drive_ball_to_goal_a0sc.toml"' in a.read_text()
    # the tied curves read the new walk file, not the library's walk_front_s_a0.toml
    assert "walk_front_s_a0.toml" not in a.read_text()
    assert sorted(f.name for f in (tmp_path / "run").iterdir()) == ["A1.agent", "drive_ball_to_goal_a0sc.toml",
                                                                      "walk_front_s.toml"]
    moved = tmp_path / "elsewhere" / "deep"
    moved.parent.mkdir()
    (tmp_path / "run").rename(moved)
    g = load_agent(moved / "A1.agent")
    assert not [d for d in g.diagnostics if d.severity == "error"]
    assert g.behaviour.path.resolve() == (moved / "drive_ball_to_goal_a0sc.toml").resolve()
    assert g.nodes["WalkCurve_L"].params == {"lhip1": 41.5} == g.nodes["WalkFront_S"].params
    assert set(g.edges) == set(load_agent(sc).edges)


def test_with_params_never_overwrites_an_input(tmp_path):
    src = tmp_path / "A.agent"
    src.write_text(Path(A0).read_text().replace('"../behaviours/', '"' + str(Path("library/behaviours").resolve()) + "/"))
    with pytest.raises(OutputRefused):
        with_params(src, "WalkFront_S", {"lhip1": 41.0}, src)


def test_the_task_puts_the_candidate_into_one_node():
    t, diags = TimeToScore.load(A0, "WalkFront_S", cap_s=4.0)
    assert not diags
    sp = t.space()
    assert len(sp) == 12
    ev = t.evaluate(sp.defaults, 1)
    assert ev.fitness == -4.0 and ev.info["outcome"] in ("cap", "stuck")
    assert t.env({"lhip1": 50.0})["lhip1"] == 50.0 and t.env(sp.defaults)["lknee1"] == sp.defaults[1]
    bad, d = TimeToScore.load(A0, "WalkFrnt_S")
    assert bad is None and "WalkFront_S" in (d[0].hint or "")


def test_optimize_an_agent_node_writes_the_next_agent(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["optimize", A0, "--skill", "WalkFront_S", "--budget", "2", "--popsize", "2", "--avg", "1",
               "--cap", "3", "--workers", "1", "-q", "--out", str(out), "--out-agent", str(tmp_path / "A1.agent")])
    assert rc == 0, capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    assert s["task"] == "time_to_score" and s["task_config"]["skill"] == "WalkFront_S"
    g = load_agent(tmp_path / "A1.agent")
    assert g.nodes["WalkFront_S"].params == pytest.approx(s["params"])
    # its leading comment says where it comes from, not what the source agent was
    head = _head_of(tmp_path / "A1.agent")
    assert head.startswith(f"# Agent A1: {A0} with WalkFront_S optimised inside it under time to score")
    assert "skilldsl optimize" in head and "--out-agent" in head and "Verdict:" in head
    assert "the seed agent" not in head.lower()          # A0.agent's own comment is gone


def _head_of(path):
    return path.read_text().split("AGENT", 1)[0]


def test_agent_options_are_checked(tmp_path, capsys):
    assert main(["optimize", A0, "--skill", "WalkFront_S", "--task", "kick", "--out", str(tmp_path / "r")]) != 0
    assert "time_to_score" in capsys.readouterr().err
    assert main(["optimize", "library/skills/walk.skill", "--skill", "WalkFront_S", "--cap", "5",
                 "--out", str(tmp_path / "r2")]) != 0
    assert "--cap" in capsys.readouterr().err


def test_optimize_the_behaviour_writes_an_agent_with_its_own_behaviour_file(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["optimize", A0, "--behaviour", "--budget", "2", "--popsize", "2", "--avg", "1", "--cap", "3",
               "--sigma0", "0.01",
               "--workers", "1", "-q", "--out", str(out), "--out-agent", str(tmp_path / "A5.agent")])
    assert rc == 0, capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    assert s["task_config"]["skill"] == "behaviour" and "approach_dist" in s["params"]
    g = load_agent(tmp_path / "A5.agent")
    assert g.name == "A5" and g.behaviour.path == (tmp_path / "behaviour_a5.toml")
    from skilldsl.behaviours import load_behaviour
    spec, diags = load_behaviour(g.behaviour.path, list(g.nodes))
    assert not [d for d in diags if d.severity == "error"]
    assert spec.values["approach_dist"] == pytest.approx(s["params"]["approach_dist"])
    assert spec.skills == load_behaviour(None, list(g.nodes))[0].skills
    assert (out / "command.txt").read_text().count("--behaviour") >= 1
    assert _head_of(tmp_path / "A5.agent").startswith(f"# Agent A5: {A0} with its behaviour's thresholds optimised")


def test_behaviour_needs_an_agent_and_excludes_skill(tmp_path, capsys):
    assert main(["optimize", "library/skills/walk.skill", "--behaviour", "--out", str(tmp_path / "r")]) != 0
    assert "--behaviour needs an .agent" in capsys.readouterr().err
    assert main(["optimize", A0, "--behaviour", "--skill", "WalkFront_S", "--out", str(tmp_path / "r")]) != 0
    assert "not both" in capsys.readouterr().err
    assert main(["optimize", A0, "--out", str(tmp_path / "r")]) != 0
    assert "--skill is required" in capsys.readouterr().err


def test_inconsistent_thresholds_are_scored_as_the_cap_without_simulating():
    t, _ = TimeToScore.load(A0, "behaviour", cap_s=50.0)
    vals = dict(zip(t.space().names, t.space().defaults))
    vals["align_hyst_deg"] = vals["align_deg"] + 1.0
    ev = t.evaluate(vals, 0)
    assert ev.fitness == -50.0 and ev.info["outcome"] == "inconsistent"


def test_an_inconsistent_answer_is_not_written(tmp_path):
    from skilldsl.graph.decouple import with_behaviour
    t, _ = TimeToScore.load(A0, "behaviour")
    vals = dict(zip(t.space().names, t.space().defaults))
    vals["turn_off_deg"] = vals["turn_on_deg"] + 5
    with pytest.raises(ValueError, match="B010"):
        with_behaviour(A0, vals, tmp_path / "A5.agent")
    assert not list(tmp_path.iterdir())


def test_a_skill_and_some_thresholds_are_one_candidate():
    """--thresholds: the node's PARAMs followed by the named thresholds; at the defaults the trial
    is the plain node task's, and a threshold of the candidate reaches the behaviour."""
    t, diags = TimeToScore.load(A0, "WalkFront_S", cap_s=6.0, thresholds=("settle_s", "step_settle_s"))
    assert not diags
    sp = t.space()
    assert sp.names[-2:] == ("settle_s", "step_settle_s") and len(sp) == 14
    plain, _ = TimeToScore.load(A0, "WalkFront_S", cap_s=6.0)
    assert t.evaluate(sp.defaults, 2).info == plain.evaluate(plain.space().defaults, 2).info
    own, thr = t.split(dict(zip(sp.names, sp.defaults), settle_s=0.25))
    assert thr["settle_s"] == 0.25 and "settle_s" not in own and own["lhip1"] == sp.defaults[0]
    assert thr["approach_dist"] == t._setup()[2].spec.values["approach_dist"]
    with pytest.raises(ValueError, match="14 values"):
        t.split(sp.defaults[:12])
    bad, d = TimeToScore.load(A0, "WalkFront_S", thresholds=("settle",))
    assert bad is None and d[0].code == "T004" and "settle_s" in d[0].hint
    bad, d = TimeToScore.load(A0, "behaviour", thresholds=("settle_s", "settle_s"))
    assert bad is None and d[0].code == "T004" and "twice" in d[0].message


def test_some_of_the_behaviours_thresholds_are_the_candidate_and_the_rest_keep_the_agents():
    """--behaviour --thresholds: the candidate is those thresholds alone, at the agent's values;
    every other threshold stays the agent's own (A5's, not the behaviour's defaults)."""
    a5 = "library/agents/A5.agent"
    t, diags = TimeToScore.load(a5, "behaviour", cap_s=4.0, thresholds=("kick_ball_x", "settle_s"))
    assert not diags
    own = t._setup()[2].spec.values
    sp = t.space()
    assert sp.names == ("kick_ball_x", "settle_s") and sp.defaults == pytest.approx([own["kick_ball_x"], own["settle_s"]])
    env = t.env([0.27, 0.5])
    assert env["kick_ball_x"] == 0.27 and env["settle_s"] == 0.5 and env["approach_dist"] == own["approach_dist"]
    with pytest.raises(ValueError, match="2 threshold"):
        t.env([0.27])
    whole, _ = TimeToScore.load(a5, "behaviour", cap_s=4.0)
    assert t.evaluate(sp.defaults, 5).info == whole.evaluate(whole.space().defaults, 5).info
    bad, d = TimeToScore.load(a5, "behaviour", thresholds=("kick_x",))
    assert bad is None and d[0].code == "T004" and "kick_ball_x" in d[0].hint


def test_optimize_some_thresholds_writes_the_whole_behaviour_file(tmp_path, capsys):
    a5 = "library/agents/A5.agent"
    out = tmp_path / "run"
    rc = main(["optimize", a5, "--behaviour", "--thresholds", "kick_ball_x", "--budget", "2", "--popsize", "2",
               "--avg", "1", "--cap", "3", "--reeval", "1", "--workers", "1", "-q",
               "--out", str(out), "--out-agent", str(tmp_path / "A5k.agent")])
    assert rc == 0, capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    assert list(s["params"]) == ["kick_ball_x"] and s["task_config"]["thresholds"] == ["kick_ball_x"]
    g = load_agent(tmp_path / "A5k.agent")
    from skilldsl.behaviours import load_behaviour
    spec, diags = load_behaviour(g.behaviour.path, list(g.nodes))
    assert not [d for d in diags if d.severity == "error"]
    src = load_behaviour(load_agent(a5).behaviour.path, list(g.nodes))[0]
    assert spec.values["kick_ball_x"] == pytest.approx(s["params"]["kick_ball_x"])
    assert {k: v for k, v in spec.values.items() if k != "kick_ball_x"} == \
        pytest.approx({k: v for k, v in src.values.items() if k != "kick_ball_x"})
    assert "kick_ball_x optimised, the others from agent A5" in g.behaviour.path.read_text()
    assert _head_of(tmp_path / "A5k.agent").startswith(
        f"# Agent A5k: {a5} with its behaviour's thresholds kick_ball_x optimised")


def test_optimize_a_node_with_thresholds_writes_both_files_and_the_agent(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["optimize", A0, "--skill", "WalkFront_S", "--thresholds", "settle_s", "--budget", "2", "--popsize", "2",
               "--avg", "1", "--cap", "3", "--sigma0", "0.01", "--reeval", "1", "--workers", "1", "-q",
               "--out", str(out), "--out-agent", str(tmp_path / "A1.agent")])
    assert rc == 0, capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    assert s["task_config"]["thresholds"] == ["settle_s"] and "settle_s" in s["params"]
    assert "--thresholds settle_s" in (out / "command.txt").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["A1.agent", "behaviour_a1.toml", "run", "walk_front_s.toml"]
    g = load_agent(tmp_path / "A1.agent")
    assert not [d for d in g.diagnostics if d.severity == "error"]
    assert g.nodes["WalkFront_S"].params == pytest.approx({k: v for k, v in s["params"].items() if k != "settle_s"})
    from skilldsl.behaviours import load_behaviour
    spec, _ = load_behaviour(g.behaviour.path, list(g.nodes))
    assert spec.values["settle_s"] == pytest.approx(s["params"]["settle_s"])
    assert spec.values["approach_dist"] == load_behaviour(None, list(g.nodes))[0].values["approach_dist"]
    assert "(from agent A1_skill)" not in g.behaviour.path.read_text()
    assert _head_of(tmp_path / "A1.agent").startswith(f"# Agent A1: {A0} with WalkFront_S and the thresholds settle_s")
    assert main(["optimize", "library/skills/walk.skill", "--skill", "WalkFront_S", "--thresholds", "settle_s",
                 "--out", str(tmp_path / "r2")]) != 0
    assert "--thresholds needs an .agent" in capsys.readouterr().err


def _a0_variant(folder: Path, name: str, use: str, skills: str, edges: str) -> Path:
    """A0 in `folder` as `name`: `use` before its INITIAL line, `skills` after it, `edges` at its
    end, the library's behaviour by its absolute path; checked to load without errors."""
    text = Path(A0).read_text().replace('"../behaviours/', '"' + str(Path("library/behaviours").resolve()) + "/")
    text = text.replace("INITIAL Stand\n", f"{use}INITIAL Stand\n{skills}") + edges
    (folder / name).write_text(text)
    g = load_agent(folder / name)
    assert not [d for d in g.diagnostics if d.severity == "error"], [d.message for d in g.diagnostics]
    return folder / name


def _local_agent(folder: Path) -> Path:
    """A0 with a skill file and a parameter file of its own beside it, and the library's
    behaviour by its absolute path."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "mystop.skill").write_text(Path("library/skills/stop.skill").read_text().replace("SKILL WalkStop", "SKILL MyStop"))
    (folder / "wb.toml").write_text("[params]\nb_lhip1 = -3.5\n")
    return _a0_variant(folder, "A.agent", 'USE "mystop.skill"\n', 'SKILL WalkBack_S WITH "wb.toml"\n',
                       "Stand -> MyStop\nMyStop -> Stand\n")


def test_the_next_agent_in_another_folder_carries_the_files_it_reads(tmp_path):
    src = _local_agent(tmp_path / "src")
    a, p = with_params(src, "WalkFront_S", {"lhip1": 41.5}, tmp_path / "next" / "A1.agent")
    # score and optimize read only an agent's folder and the library (G005): it must load there
    g = load_agent(a)
    assert not [d for d in g.diagnostics if d.severity == "error"], [d.message for d in g.diagnostics]
    assert sorted(f.name for f in (tmp_path / "next").iterdir()) == ["A1.agent", "mystop.skill", "walk_front_s.toml", "wb.toml"]
    assert '"../' not in a.read_text()
    assert g.nodes["WalkBack_S"].params == {"b_lhip1": -3.5} and "MyStop" in g.nodes
    assert g.nodes["WalkFront_S"].params == {"lhip1": 41.5}
    # the library stays where it is
    assert g.behaviour.path.resolve() == (Path("library/behaviours") / "drive_ball_to_goal.toml").resolve()


def test_a_carried_file_never_replaces_a_different_one(tmp_path):
    src = _local_agent(tmp_path / "src")
    (tmp_path / "next").mkdir()
    (tmp_path / "next" / "wb.toml").write_text("[params]\nb_lhip1 = 7\n")
    with pytest.raises(ValueError, match="wb.toml exists and differs"):
        with_params(src, "WalkFront_S", {"lhip1": 41.5}, tmp_path / "next" / "A1.agent")
    assert sorted(f.name for f in (tmp_path / "next").iterdir()) == ["wb.toml"]
    assert (tmp_path / "next" / "wb.toml").read_text() == "[params]\nb_lhip1 = 7\n"


def test_an_out_agent_that_would_be_refused_is_refused_before_the_run(tmp_path, capsys):
    src = _local_agent(tmp_path / "src")
    (tmp_path / "src" / "walk_front_s.toml").write_text("[params]\nlhip1 = 40\n")
    src.write_text(src.read_text().replace('SKILL WalkBack_S WITH "wb.toml"\n',
                                           'SKILL WalkBack_S WITH "wb.toml"\nSKILL WalkFront_S WITH "walk_front_s.toml"\n'))
    # beside the source agent the answer's walk_front_s.toml would be written onto the one it reads
    out = tmp_path / "run"
    rc = main(["optimize", str(src), "--skill", "WalkFront_S", "--budget", "2", "--popsize", "2", "--avg", "1",
               "--cap", "3", "--workers", "1", "-q", "--out", str(out), "--out-agent", str(tmp_path / "src" / "A1.agent")])
    err = capsys.readouterr().err
    assert rc == 2 and "--out-agent" in err and "walk_front_s.toml" in err
    assert not out.exists()                                  # nothing was run


def test_the_nodes_own_file_is_replaced_not_carried(tmp_path):
    from skilldsl.graph.decouple import check_out_agent
    src = _local_agent(tmp_path / "src")
    (tmp_path / "src" / "walk_front_s.toml").write_text("[params]\nlhip1 = 40\n")
    src.write_text(src.read_text().replace('SKILL WalkBack_S WITH "wb.toml"\n',
                                           'SKILL WalkBack_S WITH "wb.toml"\nSKILL WalkFront_S WITH "walk_front_s.toml"\n'))
    out = tmp_path / "next" / "A1.agent"
    check_out_agent(src, out, node="WalkFront_S")           # the run would be let through ...
    a, p = with_params(src, "WalkFront_S", {"lhip1": 41.5}, out)    # ... and its answer written
    assert load_agent(a).nodes["WalkFront_S"].params == {"lhip1": 41.5}
    assert "lhip1 = 41.5" in p.read_text()
    assert (tmp_path / "src" / "walk_front_s.toml").read_text() == "[params]\nlhip1 = 40\n"


def _curve_agent(folder: Path) -> Path:
    """A0 with the library's curving walks, both reading one parameter file (curve.toml)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "curve.toml").write_text("[params]\nc_yaw = 4.0\n")
    (folder / "other.toml").write_text("[params]\nc_yaw = 4.0\n")
    return _a0_variant(folder, "C.agent", "USE WalkCurve_L, WalkCurve_R\n",
                       'SKILL WalkCurve_L WITH "curve.toml"\nSKILL WalkCurve_R WITH "curve.toml"\n',
                       "WalkFront_S <-> WalkCurve_L, WalkCurve_R\n")


def test_nodes_that_read_one_parameter_file_are_tied(tmp_path):
    src = _curve_agent(tmp_path / "src")
    g = load_agent(src)
    assert g.tied_nodes("WalkCurve_L") == ("WalkCurve_R",) and g.tied_nodes("WalkCurve_R") == ("WalkCurve_L",)
    assert g.tied_nodes("WalkFront_S") == () and g.tied_nodes("Stand") == ()
    # another file with the same values is another file: not tied
    src.write_text(src.read_text().replace('SKILL WalkCurve_R WITH "curve.toml"', 'SKILL WalkCurve_R WITH "other.toml"'))
    assert load_agent(src).tied_nodes("WalkCurve_L") == ()


def test_the_candidate_goes_into_every_tied_node(tmp_path, monkeypatch):
    import skilldsl.tasks.score as score
    src = _curve_agent(tmp_path / "src")
    seen = []
    real = score.run_trial

    def spy(*a, **kw):
        seen.append(kw.get("skills"))
        return real(*a, **kw)

    monkeypatch.setattr(score, "run_trial", spy)
    t, diags = TimeToScore.load(str(src), "WalkCurve_L", cap_s=2.0)
    assert not diags and t.tied == ("WalkCurve_R",) and t.describe()["tied"] == ["WalkCurve_R"]
    vals = {**t.space().mapping(t.space().defaults), "c_yaw": 9.0}
    t.evaluate(vals, 1)
    (skills,) = seen
    assert set(skills) == {"WalkCurve_L", "WalkCurve_R"}
    # each compiled from its own template: 9 degrees of hip yaw while the inner foot swings
    yaw = lambda c, k: [kf.targets[k] for kf in c.keyframes]    # noqa: E731
    left, right = skills["WalkCurve_L"], skills["WalkCurve_R"]
    assert yaw(left, "llj1")[0] == pytest.approx(-9.0) and yaw(left, "llj1")[2] == pytest.approx(0.0)
    assert yaw(right, "rlj1")[0] == pytest.approx(0.0) and yaw(right, "rlj1")[2] == pytest.approx(-9.0)


def test_the_next_agent_points_every_tied_node_at_the_answer(tmp_path, capsys):
    src = _curve_agent(tmp_path / "src")
    out = tmp_path / "run"
    rc = main(["optimize", str(src), "--skill", "WalkCurve_L", "--budget", "2", "--popsize", "2", "--avg", "1",
               "--cap", "2", "--workers", "1", "-q", "--out", str(out), "--out-agent", str(tmp_path / "next" / "C1.agent")])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "also go into WalkCurve_R" in cap.out
    g = load_agent(tmp_path / "next" / "C1.agent")
    s = json.loads((out / "summary.json").read_text())
    assert g.nodes["WalkCurve_L"].params == pytest.approx(s["params"]) == g.nodes["WalkCurve_R"].params
    assert g.nodes["WalkCurve_L"].params_file == g.nodes["WalkCurve_R"].params_file
    assert sorted(f.name for f in (tmp_path / "next").iterdir()) == ["C1.agent", "walk_curve_l.toml"]


def _walk_curve_agent(folder: Path) -> Path:
    """A0 whose walk and curving walks all read the walk's file (walk.toml): the curves are the
    walk's twelve PARAMs and a $c_yaw of their own, which the file does not set."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "walk.toml").write_text("[params]\nlhip1 = 41.0\n")
    return _a0_variant(folder, "W.agent", "USE WalkCurve_L, WalkCurve_R\n",
                       'SKILL WalkFront_S WITH "walk.toml"\nSKILL WalkCurve_L WITH "walk.toml"\n'
                       'SKILL WalkCurve_R WITH "walk.toml"\n', "WalkFront_S <-> WalkCurve_L, WalkCurve_R\n")


def test_nodes_with_more_params_on_the_same_file_are_tied_to_it_and_not_back(tmp_path):
    g = load_agent(_walk_curve_agent(tmp_path / "src"))
    assert g.tied_nodes("WalkFront_S") == ("WalkCurve_L", "WalkCurve_R")
    # a curve's candidate holds c_yaw, which the walk lacks: the walk is not tied to it
    assert g.tied_nodes("WalkCurve_L") == ("WalkCurve_R",)


def test_the_walks_candidate_goes_into_the_curves_and_keeps_their_own_params(tmp_path, monkeypatch):
    import skilldsl.tasks.score as score
    src = _walk_curve_agent(tmp_path / "src")
    seen = []
    real = score.run_trial

    def spy(*a, **kw):
        seen.append(kw.get("skills"))
        return real(*a, **kw)

    monkeypatch.setattr(score, "run_trial", spy)
    t, diags = TimeToScore.load(str(src), "WalkFront_S", cap_s=2.0)
    assert not diags and t.tied == ("WalkCurve_L", "WalkCurve_R")
    vals = {**t.space().mapping(t.space().defaults), "lhip1": 33.0}
    t.evaluate(vals, 1)
    (skills,) = seen
    assert set(skills) == {"WalkFront_S", "WalkCurve_L", "WalkCurve_R"}
    hip = lambda c: [kf.targets["llj3"] for kf in c.keyframes]    # noqa: E731
    assert hip(skills["WalkCurve_L"])[0] == pytest.approx(33.0) == hip(skills["WalkFront_S"])[0]
    # the curve's own $c_yaw is its template's default (3): the walk's file does not set it
    assert skills["WalkCurve_L"].keyframes[0].targets["llj1"] == pytest.approx(-3.0)
    # ... and the file's value where it does (the walk is warned, G105): kept, not reset
    src2 = _walk_curve_agent(tmp_path / "src2")
    (tmp_path / "src2" / "walk.toml").write_text("[params]\nlhip1 = 41.0\nc_yaw = 7.0\n")
    seen.clear()
    t2, _ = TimeToScore.load(str(src2), "WalkFront_S", cap_s=2.0)
    t2.evaluate(vals, 1)
    assert seen[0]["WalkCurve_L"].keyframes[0].targets["llj1"] == pytest.approx(-7.0)
    assert hip(seen[0]["WalkCurve_L"])[0] == pytest.approx(33.0)


def test_the_next_agent_points_the_curves_at_the_walks_answer(tmp_path, capsys):
    src = _walk_curve_agent(tmp_path / "src")
    rc = main(["optimize", str(src), "--skill", "WalkFront_S", "--budget", "2", "--popsize", "2", "--avg", "1",
               "--cap", "2", "--workers", "1", "-q", "--out", str(tmp_path / "run"),
               "--out-agent", str(tmp_path / "next" / "W1.agent")])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "also go into WalkCurve_L, WalkCurve_R" in cap.out
    g = load_agent(tmp_path / "next" / "W1.agent")
    assert not [d for d in g.diagnostics if d.severity == "error"]
    files = {g.nodes[n].params_file for n in ("WalkFront_S", "WalkCurve_L", "WalkCurve_R")}
    assert files == {tmp_path / "next" / "walk_front_s.toml"}
    assert g.nodes["WalkCurve_L"].params == g.nodes["WalkFront_S"].params


def test_a_skill_with_thresholds_in_another_folder_leaves_no_stale_behaviour_file(tmp_path, capsys):
    src = _local_agent(tmp_path / "src")
    (tmp_path / "src" / "mine.toml").write_text(Path("library/behaviours/drive_ball_to_goal.toml").read_text())
    src.write_text(src.read_text().replace(str(Path("library/behaviours").resolve()) + "/drive_ball_to_goal.toml", "mine.toml"))
    rc = main(["optimize", str(src), "--skill", "WalkFront_S", "--thresholds", "settle_s", "--budget", "2", "--popsize", "2",
               "--avg", "1", "--cap", "2", "--sigma0", "0.01", "--reeval", "1", "--workers", "1", "-q",
               "--out", str(tmp_path / "run"), "--out-agent", str(tmp_path / "next" / "A1.agent")])
    assert rc == 0, capsys.readouterr().err
    # the source's behaviour (mine.toml) was carried for the intermediate agent only: the new one reads behaviour_a1.toml
    assert sorted(f.name for f in (tmp_path / "next").iterdir()) == ["A1.agent", "behaviour_a1.toml", "mystop.skill",
                                                                    "walk_front_s.toml", "wb.toml"]
    g = load_agent(tmp_path / "next" / "A1.agent")
    assert not [d for d in g.diagnostics if d.severity == "error"]
    assert "under agent A1 (from agent" in (tmp_path / "next" / "walk_front_s.toml").read_text()
