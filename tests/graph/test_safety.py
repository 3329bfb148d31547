"""Issue 12, agent files: USE/WITH confined to the agent's folder and the library, bounded globs,
no echo of files that are not skilldsl sources, no silent pass of empty or cyclic agents, and
writers that never destroy their inputs."""

import json
import os
import shutil
import time
from pathlib import Path

import pytest

from skilldsl.cli import main
from skilldsl.graph import check, load_agent

FIXTURES = Path(__file__).parent / "fixtures"
SECRET = "root:x:0:0:SECRET-LINE"


def run(*args):
    return main([str(a) for a in args])


def codes(diags):
    return [d.code for d in diags]


@pytest.fixture
def tree(tmp_path):
    """tmp/agents/ holds the fixtures and a.agent's place; tmp/outside/ is another folder."""
    agents = tmp_path / "agents"
    agents.mkdir()
    for f in FIXTURES.iterdir():
        if f.is_file():
            shutil.copy(f, agents / f.name)
    out = tmp_path / "outside"
    out.mkdir()
    shutil.copy(FIXTURES / "skills.skill", out / "skills.skill")
    (out / "secret.txt").write_text(SECRET + "\n")
    (out / "p.toml").write_text("hip = 3\n")
    return tmp_path


def agent(tree, body: str, name="a.agent") -> Path:
    p = tree / "agents" / name
    p.write_text(body)
    return p


BASE = "AGENT T\nUSE {use}\nINITIAL Stand\nStand -> Stand\n"


def _all_text(capsys):
    out = capsys.readouterr()
    return out.out + out.err


# -- 5: confinement ----------------------------------------------------------------------------

@pytest.mark.parametrize("use", ['"../outside/skills.skill"', '"../outside/*.skill"', '"../**/*.skill"',
                                 '"/**/*.skill"'])
def test_use_outside_the_agent_folder_is_refused(tree, use, capsys):
    a = agent(tree, BASE.format(use=use))
    diags = check(load_agent(a))
    assert "G005" in codes(diags)
    assert run("graph", "check", a) == 1


def test_use_outside_is_allowed_with_an_explicit_option(tree, capsys):
    a = agent(tree, BASE.format(use='"../outside/skills.skill"'))
    assert "G005" not in codes(check(load_agent(a, allow=[tree / "outside"])))
    assert run("graph", "check", "--allow-path", tree / "outside", a) in (0, 1)
    assert "G005" not in _all_text(capsys)
    assert run("lint", "--allow-path", tree / "outside", a) in (0, 1)
    assert "G005" not in _all_text(capsys)


def test_with_outside_the_agent_folder_is_refused_and_not_echoed(tree, capsys):
    a = agent(tree, BASE.format(use='"skills.skill"') + f'SKILL Stand WITH "{tree / "outside" / "secret.txt"}"\n')
    assert "G005" in codes(check(load_agent(a)))
    run("graph", "check", a)
    run("lint", a)
    assert "SECRET-LINE" not in _all_text(capsys)


@pytest.mark.parametrize("target", ["/etc/passwd", "../outside/secret.txt"])
def test_use_of_a_file_that_is_not_a_skill_file_is_not_echoed(tree, target, capsys):
    shutil.copy(tree / "outside" / "secret.txt", tree / "agents" / "notes.txt")
    for use in (f'"{target}"', '"notes.txt"', '"*.txt"'):
        a = agent(tree, BASE.format(use=use))
        assert run("graph", "check", a) == 1
        run("lint", a)
        text = _all_text(capsys)
        assert "SECRET-LINE" not in text and "root:" not in text


def test_with_a_file_that_is_not_a_parameter_file_is_refused(tree, capsys):
    (tree / "agents" / "notes.conf").write_text(SECRET + "\n")
    a = agent(tree, BASE.format(use='"skills.skill"') + 'SKILL Stand WITH "notes.conf"\n')
    assert "G006" in codes(check(load_agent(a)))
    run("graph", "check", a)
    assert "SECRET-LINE" not in _all_text(capsys)


def test_library_skills_and_library_agents_still_load():
    from skilldsl.resources import library_path
    for f in sorted(library_path("agents").glob("*.agent")):
        diags = check(load_agent(f))
        assert not [d for d in diags if d.code in ("G005", "G006", "G007")], f


# -- 7: bounded globs --------------------------------------------------------------------------

def test_glob_does_not_follow_symlink_loops(tree):
    loop = tree / "agents" / "loopd"
    loop.mkdir()
    shutil.copy(FIXTURES / "skills.skill", loop / "skills.skill")
    (loop / "self").symlink_to(loop)
    (loop / "up").symlink_to(tree / "agents")
    a = agent(tree, BASE.format(use='"loopd/**/*.skill"'))
    t0 = time.monotonic()
    g = load_agent(a)
    assert time.monotonic() - t0 < 5
    assert "Stand" in g.loaded and "G102" not in codes(g.diagnostics)


def test_glob_does_not_follow_a_symlinked_folder_out_of_the_tree(tree):
    (tree / "agents" / "ext").symlink_to(tree / "outside")
    a = agent(tree, BASE.format(use='"ext/*.skill"'))
    diags = check(load_agent(a))
    assert "Stand" not in load_agent(a).loaded
    assert set(codes(diags)) & {"G003", "G005"}


def test_glob_loads_a_bounded_number_of_files(tree, monkeypatch):
    import skilldsl.graph.load as load
    monkeypatch.setattr(load, "MAX_USE_FILES", 3)
    for i in range(5):
        shutil.copy(FIXTURES / "jump.skill", tree / "agents" / f"j{i}.skill")
    a = agent(tree, BASE.format(use='"j*.skill"'))
    assert "G007" in codes(check(load_agent(a)))


def test_glob_is_bounded(tree, monkeypatch):
    import skilldsl.graph.load as load
    monkeypatch.setattr(load, "MAX_GLOB_ENTRIES", 50)
    deep = tree / "agents" / "many"
    for i in range(60):
        (deep / f"d{i}").mkdir(parents=True)
    a = agent(tree, BASE.format(use='"many/**/*.skill"'))
    assert "G007" in codes(check(load_agent(a)))


# -- silent wrong answers ------------------------------------------------------------------------

def test_an_empty_agent_fails_check(tree, capsys):
    a = agent(tree, "")
    assert run("graph", "check", a) == 1
    b = agent(tree, "# nothing here\nAGENT Nothing\n", "b.agent")
    assert run("graph", "check", b) == 1


def test_an_agent_without_initial_fails_check(tree, capsys):
    a = agent(tree, "AGENT T\nUSE Stand\n")
    diags = check(load_agent(a))
    assert "G104" in codes(diags)
    assert run("graph", "check", a) == 1


def test_an_alias_cycle_fails_check_and_does_not_route(tree, capsys):
    a = agent(tree, BASE.format(use='"skills.skill"') + "SKILL A = B\nSKILL B = A\nStand -> A\nA -> B\nB -> Stand\n")
    diags = check(load_agent(a))
    assert "G108" in codes(diags)
    assert run("graph", "check", a) == 1
    assert run("graph", "route", a, "Stand", "B") != 0


# -- tracebacks --------------------------------------------------------------------------------

def test_deeply_nested_stats_file(tree, capsys):
    a = agent(tree, (FIXTURES / "base.agent").read_text())
    s = tree / "stats.json"
    s.write_text("[" * 100000)
    assert run("graph", "render", a, "--stats", s) == 2
    assert "G170" in _all_text(capsys)


# -- Severe 3: outputs never destroy inputs ----------------------------------------------------

@pytest.mark.parametrize("which", ["agent", "skills.skill", "walk_f.toml"])
def test_graph_render_onto_an_input_is_refused(tree, which, capsys):
    a = agent(tree, (FIXTURES / "base.agent").read_text())
    target = a if which == "agent" else tree / "agents" / which
    before = target.read_text()
    assert run("graph", "render", a, "-o", target) == 2
    assert target.read_text() == before


def test_graph_render_onto_the_stats_file_is_refused(tree):
    a = agent(tree, (FIXTURES / "base.agent").read_text())
    s = tree / "stats.json"
    s.write_text(json.dumps({"transitions": []}))
    assert run("graph", "render", a, "--stats", s, "-o", s) == 2
    assert json.loads(s.read_text()) == {"transitions": []}


def test_decouple_onto_its_inputs_is_refused_even_with_force(tree, capsys):
    a = agent(tree, (FIXTURES / "base.agent").read_text())
    before = a.read_text()
    assert run("decouple", a, "Walk", "--fast", "Walk_FF", "-o", a, "--force") == 2
    assert a.read_text() == before
    p = tree / "agents" / "walk_f.toml"
    pb = p.read_text()
    assert run("decouple", a, "Walk", "--fast", "Walk_FF", "-o", tree / "agents" / "new.agent",
               "--params", p, "--force") == 2
    assert p.read_text() == pb


def test_graph_render_output_honours_the_umask(tree):
    a = agent(tree, (FIXTURES / "base.agent").read_text())
    old = os.umask(0o022)
    try:
        assert run("graph", "render", a, "-o", tree / "a.dot") == 0
    finally:
        os.umask(old)
    assert (tree / "a.dot").stat().st_mode & 0o777 == 0o644


# -- 6: bounded output -------------------------------------------------------------------------

def test_a_long_agent_line_gives_bounded_output(tree, capsys):
    line = "Stand -> " + ", ".join(f"X{i}" for i in range(3000))
    a = agent(tree, "AGENT B\nUSE Stand\nINITIAL Stand\n" + line + "\n")
    assert run("graph", "check", a) == 1
    out = _all_text(capsys)
    assert len(out) < 50 * 1024 and "more diagnostic(s) not shown" in out
    run("lint", a)
    assert len(_all_text(capsys)) < 50 * 1024


def test_decouple_into_another_folder_carries_what_it_reads(tree, capsys):
    a = agent(tree, (FIXTURES / "base.agent").read_text())
    (tree / "b").mkdir()
    new = tree / "b" / "new.agent"
    assert run("decouple", a, "Walk", "--fast", "Walk_FF", "-o", new) == 0
    err = capsys.readouterr().err
    assert "carried beside it" in err and "skills.skill" in err
    # the files it reads from ../agents/ are copied beside it: it loads in its own folder
    assert sorted(f.name for f in (tree / "b").iterdir()) == ["getups.skill", "new.agent", "skills.skill",
                                                              "walk_f.toml", "walk_ff.toml"]
    assert '"../' not in new.read_text()
    assert run("graph", "check", new) == 0
    # a carried copy never replaces a different file of that name
    (tree / "c").mkdir()
    (tree / "c" / "walk_f.toml").write_text("[params]\n")
    assert run("decouple", a, "Walk", "--fast", "Walk_FF", "-o", tree / "c" / "new.agent") == 2
    assert "walk_f.toml exists and differs" in capsys.readouterr().err
    assert sorted(f.name for f in (tree / "c").iterdir()) == ["walk_f.toml"]


@pytest.mark.parametrize("use", ['"evil.skill"', '"*.skill"'])
def test_a_linked_skill_file_pointing_out_of_the_tree_is_refused(tree, use, capsys):
    (tree / "agents" / "evil.skill").symlink_to(tree / "outside" / "secret.txt")
    a = agent(tree, BASE.format(use=use))
    assert "G005" in codes(check(load_agent(a)))
    run("graph", "check", a)
    assert "SECRET-LINE" not in _all_text(capsys)


GLOBS = ["*.skill", "**/*.skill", "b/**/*.skill", "b/*/*.skill", "**", "b/**", "*/d/*", "[ab]*", "[!a]*.skill",
         "x[[]1].skill", "?.skill", "**/d/**/*.skill", "g/**/j.skill", "[]", "[!]", "*[", "b/**/**/e.skill"]


@pytest.mark.parametrize("pattern", GLOBS)
def test_bounded_glob_matches_what_glob_matches_without_links(tmp_path, pattern):
    import glob
    from skilldsl.graph.load import bounded_glob
    for p in ["a.skill", "b/c.skill", "b/d/e.skill", "b/d/f.txt", "x[1].skill", "g/h/i/j.skill", "k.skill.bak",
              ".hidden.skill", "b/.h/z.skill"]:
        (tmp_path / p).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / p).write_text("x")
    want = {p for p in glob.glob(str(tmp_path / pattern), recursive=True) if os.path.isfile(p)}
    got = {str(p) for p in bounded_glob(str(tmp_path / pattern)) if p.is_file()}
    assert got == want


def test_render_refuses_to_overwrite_the_agents_behaviour_file(tmp_path, capsys):
    agent = tmp_path / "a.agent"
    beh = tmp_path / "drive.toml"
    beh.write_text('behaviour = "DriveBallToGoal"\n')
    agent.write_text('AGENT A\nUSE Stand\nINITIAL Stand\nBEHAVIOUR DriveBallToGoal WITH "drive.toml"\nStand -> Stand\n')
    before = beh.read_bytes()
    assert main(["graph", "render", str(agent), "--format", "json", "-o", str(beh)]) == 2
    assert "one of the inputs" in capsys.readouterr().err
    assert beh.read_bytes() == before
