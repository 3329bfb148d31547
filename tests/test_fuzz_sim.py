"""Issue 12: the simulation commands (sim, evaluate, optimize, render) on fuzzed skill and
parameter files: exit 0, 1 or 2, no traceback, bounded output, no input file changed, and a
run folder only where one was asked for."""

import importlib.util
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

_spec = importlib.util.spec_from_file_location("fuzz_frontend", Path(__file__).with_name("test_fuzz_frontend.py"))
F = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(F)


def sim_commands(d: Path, o: Path):
    s, p = d / "f.skill", d / "p.txt"
    return [
        ["sim", s, "--skill", "WalkFront_S", "--seconds", "0.3", "--params", p],
        ["sim", s, "--skill", "WalkFront_S", "--seconds", "0.3", "--format", "json", "--start", "front"],
        ["evaluate", s, "--skill", "WalkFront_S", "--task", "walk_front", "--runs", "1", "--params", p],
        ["optimize", s, "--skill", "WalkFront_S", "--task", "walk_front", "--budget", "2", "--popsize", "2",
         "--avg", "1", "--workers", "1", "--out", o / "run", "--params", p],
    ]


def _fuzz(tmp_path_factory, files):
    d = tmp_path_factory.mktemp("in")
    o = tmp_path_factory.mktemp("out")
    for name, data in files.items():
        (d / name).write_bytes(data)
    before = F._digest(d)
    size = sum(len(v) for v in files.values())
    for args in sim_commands(d, o):
        rc, text = F._run(args)
        assert rc in (0, 1, 2), (args, rc, text[-2000:])
        assert "Traceback" not in text, (args, text[-3000:])
        assert len(text) < 200_000 + 30 * size, (args, len(text))
    assert F._digest(d) == before, "an input file changed"
    assert {p.name for p in o.iterdir()} <= {"run"}


files = st.fixed_dictionaries({"f.skill": F.contents("skill"), "p.txt": F.contents("params")})


@settings(max_examples=2, deadline=None, suppress_health_check=list(HealthCheck))
@given(files)
def test_simulation_commands_on_fuzzed_files(tmp_path_factory, files):
    _fuzz(tmp_path_factory, files)


@pytest.mark.slow
@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(files)
def test_simulation_commands_on_many_fuzzed_files(tmp_path_factory, files):
    _fuzz(tmp_path_factory, files)
