"""Every check: one agent file that triggers it, one that does not."""

from pathlib import Path

import pytest

from skilldsl.graph import check, lint_agent, load_agent

FIXTURES = Path(__file__).parent / "fixtures"
BASE = (FIXTURES / "base.agent").read_text()

HEADER = 'AGENT T\nUSE "skills.skill"\nINITIAL Stand\n'


def codes(path, **kw):
    return [d.code for d in check(load_agent(path), **kw)]


def but_falls(diags):
    """The diagnostics but G194 (no fall rule for the front or back): for agents about other things."""
    return [d for d in diags if d.code != "G194"]


def test_base_agent_is_clean():
    assert check(load_agent(FIXTURES / "base.agent")) == []


# (code, agent text that triggers it, a close variant that does not)
CASES = {
    "G001": (HEADER + "Stand -> Walk\nWalk -> Stand\nStand Walk\n",
             HEADER + "Stand -> Walk\nWalk -> Stand\nStand -> Walk, Turn_L\nTurn_L -> Stand\n"),
    "G101": (HEADER + "Stand -> Walk, Wlak\nWalk -> Stand\n",
             HEADER + "Stand -> Walk\nWalk -> Stand\n"),
    "G102": (HEADER + "SKILL Fast = Walk\nSKILL Fast = Walk\nStand <-> Walk, Fast\n",
             HEADER + "SKILL Fast = Walk\nStand <-> Walk, Fast\n"),
    "G003": ('AGENT T\nUSE "skils.skill"\nINITIAL Stand\nStand -> Stand\n',
             'AGENT T\nUSE "skills.skill"\nINITIAL Stand\nStand -> Stand\nStand <-> Walk, Turn_L, Turn_R, Kick\n'),
    "G004": (HEADER + 'SKILL Walk WITH "wlak_f.toml"\nStand <-> Walk\n',
             HEADER + 'SKILL Walk WITH "walk_f.toml"\nStand <-> Walk\n'),
    "G103": (HEADER + "Stand <-> Walk\nWalk -> Stand\n",
             HEADER + "Stand <-> Walk\nWalk -> Walk\n"),
    "G104": ('AGENT T\nUSE "skills.skill"\nStand -> Walk\nWalk -> Stand\n',
             HEADER + "Stand -> Walk\nWalk -> Stand\n"),
    "G110": (HEADER + "Stand -> Walk\nWalk -> Stand\nTurn_L -> Stand\n",
             HEADER + "Stand -> Walk\nWalk -> Stand\nTurn_L <-> Stand\n"),
    "G111": (HEADER + "Stand -> Walk, Turn_L\nWalk -> Stand\nTurn_L -> Turn_L\n",
             HEADER + "Stand -> Walk, Turn_L\nWalk -> Stand\nTurn_L -> Turn_L, Stand\n"),
    "G112": (HEADER + "Stand -> Walk, Kick\nWalk -> Stand\n",
             HEADER + "Stand -> Walk, Kick\nWalk -> Stand\nKick -> Stand\n"),
    "G120": (HEADER + "Stand <-> Walk\nStand -> Kick\nWalk -> Kick\nKick -> Stand\nREQUIRE Kick FROM Stand\n",
             HEADER + "Stand <-> Walk\nStand -> Kick\nKick -> Stand\nREQUIRE Kick FROM Stand\n"),
    "G121": (HEADER + "SKILL Fast = Walk\nStand <-> Walk\nWalk <-> Fast\nFast -> Stand\n"
                      "REQUIRE Fast ONLY_VIA Walk\n",
             HEADER + "SKILL Fast = Walk\nStand <-> Walk\nWalk <-> Fast\nREQUIRE Fast ONLY_VIA Walk\n"),
    "G130": (HEADER + 'USE "jump.skill"\nStand <-> Walk, Turn_L, Turn_R, Kick\n',
             HEADER + 'USE "jump.skill"\nStand <-> Walk, Turn_L, Turn_R, Kick, Jump\n'),
    "G140": (HEADER + 'USE "jump.skill"\nStand <-> Walk, Jump\n',
             HEADER + "Stand <-> Walk, Kick\n"),
    "G150": (HEADER + "Stand <-> Walk, Turn_L, Turn_R\nWalk -> Turn_L\n",
             HEADER + "Stand <-> Walk, Turn_L, Turn_R\nWalk -> Turn_L, Turn_R\n"),
}


@pytest.mark.parametrize("code", sorted(CASES))
def test_check_triggers_and_passes(write_agent, code):
    bad, good = CASES[code]
    found = codes(write_agent(bad, "bad.agent"))
    assert code in found, found
    assert code not in codes(write_agent(good, "good.agent"))


def test_unknown_skill_is_located_with_a_suggestion(write_agent):
    p = write_agent(HEADER + "Stand -> Walk, Wlak\nWalk -> Stand\nStand -> Wlak\n")
    [d] = [d for d in check(load_agent(p)) if d.code == "G101"]
    assert (d.span.line, d.span.column) == (4, 16)
    assert "'Walk'" in d.hint and "also on line 6" in d.message
    assert d.is_error


def test_require_names_the_offending_edge_at_its_line(write_agent):
    bad, _ = CASES["G120"]
    [d] = [d for d in check(load_agent(write_agent(bad))) if d.code == "G120"]
    assert d.span.line == 6 and "Walk -> Kick" in d.message and "line 8" in d.message


def test_only_via_reports_both_directions(write_agent):
    p = write_agent(HEADER + "SKILL Fast = Walk\nStand <-> Walk, Fast\nWalk <-> Fast\nREQUIRE Fast ONLY_VIA Walk\n")
    msgs = sorted(d.message for d in check(load_agent(p)) if d.code == "G121")
    assert len(msgs) == 2
    assert any("Stand -> Fast" in m for m in msgs) and any("Fast -> Stand" in m for m in msgs)


def test_pose_jump_threshold_is_configurable(write_agent):
    bad, _ = CASES["G140"]
    p = write_agent(bad)
    [d] = [d for d in check(load_agent(p)) if d.code == "G140" and "Stand -> Jump" in d.message]
    assert "llj4" in d.message and "80.0 deg" in d.message
    assert "G140" not in codes(p, max_jump=85)
    assert "G140" not in codes(p, max_jump=None)
    assert "G140" in codes(p, max_jump=10)


def test_anytime_edges_compare_every_pose(write_agent):
    # Kick's last pose equals Stand's first at the default crouch, but its middle frame lifts rlj3 by 20 deg
    p = write_agent(HEADER + "Stand <-> Walk\nStand -> Kick\nKick -> Stand ANYTIME\n")
    at_end = write_agent(HEADER + "Stand <-> Walk\nStand -> Kick\nKick -> Stand\n", "end.agent")
    assert "G140" in codes(p, max_jump=15)
    assert "G140" not in codes(at_end, max_jump=15)


def test_mirror_pairs_from_skill_files_and_names(write_agent):
    g = load_agent(FIXTURES / "base.agent")
    assert g.mirror_pairs() == [("Turn_L", "Turn_R")]


def test_one_shot_dead_end_is_not_also_a_trap(write_agent):
    bad, _ = CASES["G112"]
    assert codes(write_agent(bad)).count("G111") == 0


def test_missing_use_file_and_params_file(write_agent):
    p = write_agent('AGENT T\nUSE "nothere/*.skill"\nINITIAL Stand\nSKILL Stand WITH "none.toml"\nStand -> Stand\n')
    found = codes(p)
    assert "G003" in found and "G101" in found


def test_params_file_with_unknown_names_warns(write_agent, agent_dir):
    (agent_dir / "odd.toml").write_text("[params]\nhipp = 3\n")
    p = write_agent(HEADER + 'SKILL Fast = Walk WITH "odd.toml"\nStand <-> Walk\nWalk <-> Fast\n')
    [d] = [d for d in check(load_agent(p)) if d.code == "G105"]
    assert "$hipp" in d.message and "'hip'" in (d.hint or "")


def test_alias_gets_its_own_values(write_agent):
    g = load_agent(FIXTURES / "base.agent")
    fast, slow = g.nodes["Walk_F"], g.nodes["Walk"]
    assert fast.own_params and not slow.own_params and fast.template == "Walk"
    assert fast.compiled.keyframes[0].targets["llj3"] == 40.0
    assert slow.compiled.keyframes[0].targets["llj3"] == 30.0
    assert fast.compiled.name == "Walk_F" and fast.loop


def test_fires_default_by_skill_kind(write_agent):
    g = load_agent(FIXTURES / "base.agent")
    assert g.fires("Walk", "Stand") == "cycle_end"
    assert g.fires("Kick", "Stand") == "finish"
    g2 = load_agent(write_agent(HEADER + "Stand <-> Walk\nWalk -> Stand ANYTIME\n"))
    assert "G103" in codes(write_agent(HEADER + "Stand <-> Walk\nWalk -> Stand ANYTIME\n"))
    assert g2.fires("Walk", "Stand") == "cycle_end"   # the first listing wins; the repeat is G103


def test_unreadable_agent_file_is_a_diagnostic(tmp_path):
    [d] = lint_agent(tmp_path / "missing.agent")
    assert d.code == "G002" and d.is_error


def test_syntax_errors_on_several_lines_are_all_reported(write_agent):
    p = write_agent(HEADER + "Stand -> \nStand -> Walk\nWalk -> Stand\nREQUIRE Walk FORM Stand\n")
    ds = [d for d in check(load_agent(p)) if d.code == "G001"]
    assert [d.span.line for d in ds] == [4, 7]


@pytest.mark.parametrize("name", ["A0", "A1", "A2", "A3", "A4", "A5"])
def test_the_library_agents_only_warning_is_the_back_walks_ankle_jump(name):
    """WalkBack_S starts with the left ankle near 74 deg (the seed that stops, which A3-A5
    run): from the last pose of a turn that is a jump of more than 60 deg, and the
    check says so (docs/agents.md, 'The library agents'). So does the start of A4's and A5's
    WalkBack_F after WalkBack_S (its optimised ankle starts 65.3 deg from WalkBack_S's last pose).
    Nothing else is flagged, and nothing is an error."""
    from skilldsl.resources import library_path
    ds = lint_agent(library_path("agents", f"{name}.agent"))
    edges = sorted(d.message.split(":")[0] for d in ds)
    back_fast = ["WalkBack_S -> WalkBack_F"] if name in ("A4", "A5") else []
    assert edges == ["Turn_L -> WalkBack_S", "Turn_R -> WalkBack_S", *back_fast]
    assert all(d.code == "G140" and not d.is_error and "joint llj5" in d.message for d in ds)


def test_unknown_library_skill_hints_use(write_agent):
    p = write_agent("AGENT T\nUSE Stand\nINITIAL Stand\nStand <-> Kick_L\n")
    [d] = [d for d in check(load_agent(p)) if d.code == "G101"]
    assert "USE Kick_L" in d.hint


def test_library_skills_by_name(write_agent):
    g = load_agent(write_agent("AGENT T\nUSE Stand, Turn_L, Turn_R\nINITIAL Stand\nStand <-> Turn_L, Turn_R\n"))
    assert but_falls(check(g)) == [] and g.nodes["Turn_R"].loaded.mirror_of == "Turn_L"
    bad = load_agent(write_agent("AGENT T\nUSE Stnad\nINITIAL Stand\n", "bad.agent"))
    [d] = [d for d in bad.diagnostics if d.code == "G003"]
    assert "'Stand'" in d.hint


def test_ut_tab_parameter_files(write_agent, agent_dir):
    (agent_dir / "walk_f.txt").write_text("# UT Austin Villa style\nhip\t55\n")
    g = load_agent(write_agent(HEADER + 'SKILL Fast = Walk WITH "walk_f.txt"\nStand <-> Walk\nWalk <-> Fast\n'))
    assert g.nodes["Fast"].compiled.keyframes[0].targets["llj3"] == 55.0
    assert g.nodes["Fast"].values()["hip"] == 55.0
    ps = g.nodes["Fast"].param_space()
    assert ps["hip"].default == 55.0 and ps["hip"].lo == -25.0


def test_compiled_skills_for_the_runtime():
    g = load_agent(FIXTURES / "base.agent")
    skills = g.compiled_skills()
    assert set(skills) == set(g.nodes) and skills["Walk_F"].name == "Walk_F"


def test_jump_no_larger_than_the_targets_own_wrap_is_not_flagged(write_agent, agent_dir):
    # Walk_F (hip 100) wraps llj3 20 -> 100 and rlj3 100 -> 20 by itself: entering it from Walk
    # (a jump of 80 deg) is no rougher than its own cycle. Walk's own wrap is 10 deg, so
    # Walk_F -> Walk (80 deg) is flagged.
    (agent_dir / "wide.toml").write_text("[params]\nhip = 100\n")
    p = write_agent(HEADER + 'SKILL Walk_F = Walk WITH "wide.toml"\nStand <-> Walk\nWalk <-> Walk_F\n'
                    "Walk_F -> Walk_F\n")
    msgs = [d.message for d in check(load_agent(p)) if d.code == "G140"]
    assert not any(m.startswith("Walk -> Walk_F") for m in msgs)
    assert not any(m.startswith("Walk_F -> Walk_F") for m in msgs)
    assert any(m.startswith("Walk_F -> Walk:") and "80.0 deg" in m for m in msgs), msgs


def test_same_library_file_by_name_and_by_path_is_not_a_duplicate(write_agent):
    from skilldsl.resources import library_path
    skills = library_path("skills", "stand.skill")
    p = write_agent(f'AGENT T\nUSE Stand\nUSE "{skills}"\nINITIAL Stand\nStand -> Stand\n')
    assert but_falls(check(load_agent(p))) == []


def test_one_robot_per_agent(write_agent, agent_dir):
    (agent_dir / "t4.skill").write_text("ROBOT nao TYPE 4\nSKILL Hop\nKEYFRAME 1\nsetTarget llj3 20\nwait 0.1\n")
    bad = write_agent(HEADER + 'USE "t4.skill"\nStand <-> Walk, Turn_L, Turn_R, Kick, Hop\n')
    [d] = [d for d in check(load_agent(bad)) if d.code == "G107"]
    assert "type 4" in d.message and d.span.line == 4
