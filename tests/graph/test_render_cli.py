import json
import shutil
from pathlib import Path

import pytest

from skilldsl.cli import main
from skilldsl.graph import load_agent
from skilldsl.graph.render import RenderError, load_stats, render, to_svg
from skilldsl.resources import library_path

A2 = library_path("agents", "A2.agent")
A1 = library_path("agents", "A1.agent")


@pytest.fixture(scope="module")
def a2():
    return load_agent(A2)


def test_dot_marks_initial_own_params_mirrors(a2):
    dot = render(a2, "dot")
    assert '__start -> "Stand"' in dot and 'peripheries=2' in dot.split('"Stand" [')[1].split("\n")[0]
    wf = dot.split('"WalkFront_F" [')[1].split("\n")[0]
    wb = dot.split('"WalkBack_S" [')[1].split("\n")[0]
    assert "penwidth=3.5" in wf and "penwidth" not in wb
    assert '"Turn_L" -> "Turn_R" [dir=none, style=dotted' in dot
    tl = dot.split('"Turn_L" [')[1].split("\n")[0]
    tr = dot.split('"Turn_R" [')[1].split("\n")[0]
    assert tl.split("fillcolor=")[1][:9] == tr.split("fillcolor=")[1][:9] != '"#ffffff"'


def test_every_transition_is_drawn_once(a2):
    dot = render(a2, "dot")
    for a, b in a2.edges:
        there = f'"{a}" -> "{b}"' in dot or f'"{b}" -> "{a}" [dir=both' in dot
        assert there, (a, b)


def test_mermaid_and_markdown(a2):
    mm = render(a2, "mermaid")
    assert mm.count("-->") == len(a2.edges) + 1     # + the start arrow
    assert "class s1_WalkFront_S,s2_WalkCurve_L,s3_WalkCurve_R,s4_WalkFront_F own" in mm   # the curves read the walk's file
    md = render(a2, "md")
    assert "| **Stand** (initial) |" in md and "own: `walk_front_f.toml`" in md
    assert md.count("\n| ") == len(a2.nodes) + 1
    assert "REQUIRE WalkFront_F ONLY_VIA WalkFront_S" in md


def test_html_is_self_contained(a2):
    page = render(a2, "html")
    assert page.startswith("<!DOCTYPE html>") and "<svg" in page
    assert "<script" not in page and "http://" not in page.replace("http://www.w3.org", "")
    assert "WalkFront_F" in page


def test_html_without_graphviz_uses_the_builtin_layout(a2, monkeypatch):
    import skilldsl.graph.render as r
    monkeypatch.setattr(r, "dot_available", lambda: None)
    page = r.to_html(a2)
    assert "<svg" in page and 'stroke-width="4"' in page
    with pytest.raises(RenderError) as exc:
        r.to_svg(a2)
    assert "apt-get install graphviz" in exc.value.diagnostic.message


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_svg_through_graphviz(a2):
    svg = to_svg(a2)
    assert "<svg" in svg and "WalkFront_F" in svg


def test_stats_on_edges(a2, tmp_path):
    f = tmp_path / "stats.json"
    f.write_text(json.dumps({"agent": "A2", "transitions": [
        {"from": "WalkFront_S", "to": "WalkFront_F", "count": 200, "falls": 20},
        {"from": "Stand", "to": "Kick_L", "count": 50, "fall_rate": 0.0},
        {"from": "Kick_L", "to": "WalkFront_S", "count": 1}]}))
    stats, diags = load_stats(f, a2)
    assert [d.code for d in diags] == ["G171"]          # Kick_L -> WalkFront_S is no transition of A2
    assert stats[("WalkFront_S", "WalkFront_F")]["fall_rate"] == pytest.approx(0.1)
    dot = render(a2, "dot", stats)
    assert 'label="200 / 10.0% falls"' in dot and 'color="#cc0000"' in dot
    assert 'label="50 / 0.0% falls"' in dot


def test_bad_stats_files(a2, tmp_path):
    f = tmp_path / "s.json"
    f.write_text("{not json")
    assert load_stats(f, a2)[1][0].code == "G170"
    f.write_text(json.dumps({"transitions": [{"from": "Stand", "to": "Kick_L", "count": "many"}]}))
    assert load_stats(f, a2)[1][0].code == "G170"
    assert load_stats(tmp_path / "none.json", a2)[1][0].code == "G170"


# -- command line -------------------------------------------------------------------------------

def test_cli_check_exit_codes(capsys, write_agent):
    assert main(["graph", "check", str(A1), str(A2)]) == 0
    bad = write_agent('AGENT T\nUSE "skills.skill"\nINITIAL Stand\nStand -> Walk\n')
    assert main(["graph", "check", str(bad)]) == 1
    out = capsys.readouterr().out
    assert "G111" in out and "error(s)" in out
    assert main(["graph", "check", str(bad), "--format", "json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["errors"] >= 1 and data["diagnostics"][0]["file"] == str(bad)
    assert main(["graph", "check", "/nonexistent/x.agent"]) == 2


def test_cli_route(capsys):
    assert main(["graph", "route", str(A2), "WalkFront_F", "Turn_L"]) == 0
    assert capsys.readouterr().out.strip() == "WalkFront_F -> WalkFront_S -> Turn_L"
    assert main(["graph", "route", str(A2), "WalkFront_F", "Trun_L"]) == 1
    assert "did you mean" in capsys.readouterr().err
    assert main(["graph", "route", str(A2), "Stand", "Kick_L", "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["route"] == ["Stand", "Kick_L"]


def test_cli_render_and_decouple(capsys, tmp_path):
    out = tmp_path / "a2.md"
    assert main(["graph", "render", str(A2), "-o", str(out)]) == 0      # format from the suffix
    assert out.read_text().startswith("### Agent A2")
    assert main(["graph", "render", str(A2), "--format", "mermaid"]) == 0
    assert capsys.readouterr().out.startswith("%% A2")
    assert main(["graph", "render", str(A2), "--stats", str(tmp_path / "missing.json")]) == 2
    assert main(["decouple", str(A1), "WalkFront_S", "--fast", "WalkFront_F", "-o", str(tmp_path / "A2.agent")]) == 0
    assert main(["graph", "check", str(tmp_path / "A2.agent")]) == 0
    assert main(["decouple", str(A1), "WalkFront_S", "--fast", "WalkFront_F", "-o", str(tmp_path / "A2.agent")]) == 2
    assert main(["decouple", str(A1), "Nope", "--fast", "X", "-o", str(tmp_path / "B.agent")]) == 1


def test_lint_accepts_agent_files(capsys, write_agent):
    assert main(["lint", str(A2)]) == 0
    bad = write_agent('AGENT T\nUSE "skills.skill"\nINITIAL Stand\nStand -> Wlak\n')
    assert main(["lint", str(bad)]) == 1
    assert "G101" in capsys.readouterr().out


def test_front_end_does_not_import_heavy_packages():
    import subprocess
    import sys
    code = ("import sys; from skilldsl.graph import load_agent, check; from skilldsl.graph.render import render;"
            f"g = load_agent({str(A2)!r}); check(g); render(g, 'md');"
            "bad = [m for m in ('mujoco', 'cma', 'matplotlib') if m in sys.modules]; print(bad); sys.exit(bool(bad))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_json_is_the_graph_as_data(a2):
    data = json.loads(render(a2, "json"))
    assert data["agent"] == "A2" and data["initial"] == "Stand"
    assert len(data["transitions"]) == len(a2.edges)
    fast = next(s for s in data["skills"] if s["name"] == "WalkFront_F")
    assert fast["template"] == "WalkFront_S" and fast["own_params"] and fast["loop"]
    assert {"from": "Kick_L", "to": "Stand", "fires": "finish", "line": a2.edges[("Kick_L", "Stand")].line} in data["transitions"]
    assert ["Turn_L", "Turn_R"] in data["mirror_pairs"]
