"""examples/: every file lints, imports and checks as the docs say; the Python script runs."""

from pathlib import Path

import pytest

from skilldsl.interop import fcp
from skilldsl.interop.skl import load_skl
from skilldsl.lang import load_file
from skilldsl.lang.fmt import format_text

EX = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("path", sorted(EX.rglob("*.skill")), ids=lambda p: p.name)
def test_example_skills_lint_clean_and_are_formatted(path):
    mod = load_file(path)
    assert mod.diagnostics == [], [d.render() for d in mod.diagnostics]
    assert format_text(path.read_text()) == path.read_text()


def test_example_agent_checks_clean():
    from skilldsl.graph import load_agent, route
    from skilldsl.graph.checks import check
    agent = load_agent(EX / "agent" / "greeter.agent")
    diags = check(agent)
    assert diags == [], [d.render() for d in diags]
    assert route(agent, "Wave_R", "Bow") == ["Wave_R", "Stand", "Bow"]
    own = agent.compiled_skills()
    assert own["Wave_Fast"].keyframes[0].wait == 0.15 and own["Wave_L"].keyframes[0].wait == 0.3


def test_example_skl_and_its_parameter_files():
    params = [EX / "interop" / "defaultParams.txt", EX / "interop" / "defaultParams_t0.txt"]
    mod = load_skl(EX / "interop" / "kick.skl", params=params)
    assert mod.diagnostics == [], [d.render() for d in mod.diagnostics]
    k = mod.skills["KICK_LEFT_LEG"].compile()
    assert k.keyframes[0].targets["llj2"] == 11.7          # the type-0 file overrides the first
    assert set(mod.skills) == {"KICK_LEFT_LEG", "KICK_RIGHT_LEG"}
    first = load_skl(EX / "interop" / "kick.skl", params=params[:1]).skills["KICK_LEFT_LEG"].compile()
    assert first.keyframes[0].targets["llj2"] == 10
    typo = load_skl(EX.parent / "tests" / "interop" / "fixtures" / "typo.skl")
    assert [(d.code, d.span.line) for d in typo.diagnostics] == [("X002", 3), ("X004", 4), ("X030", 5)]


def test_example_behaviours_import_with_clamp_warnings_only():
    imp = fcp.import_behaviors([EX / "interop" / "behaviors"])
    assert imp.ok and {d.code for d in imp.diagnostics} == {"X255"}
    from skilldsl.lang import load_text
    assert load_text(imp.text).diagnostics == []


@pytest.mark.slow
def test_the_optimisation_script_runs(monkeypatch, tmp_path):
    import importlib.util
    spec = importlib.util.spec_from_file_location("optimize_kick", EX / "optimize_kick.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)                          # the __main__ guard: importing runs nothing
    summary = mod.main(["--out", str(tmp_path / "run")])
    assert summary["evaluations"] >= 8 and (tmp_path / "run" / "best_params.toml").is_file()
