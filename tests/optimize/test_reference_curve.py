"""docs/results/issue11/reference_curve.py: the seed run afterwards on a common-seeds run's
generations gives the curve the harness gives live with the seed reference."""

import csv
import importlib.util
import json
from pathlib import Path

import pytest

from skilldsl.cli import main

ROOT = Path(__file__).resolve().parents[2]
ARGS = ["optimize", "library/agents/A0.agent", "--skill", "WalkFront_S", "--budget", "8", "--popsize", "2",
        "--avg", "2", "--cap", "3", "--reeval", "1", "--common-seeds", "--workers", "1", "-q", "--sigma0", "0.3"]


def _script():
    spec = importlib.util.spec_from_file_location("reference_curve", ROOT / "docs/results/issue11/reference_curve.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _curve(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_the_script_repeats_the_live_reference(tmp_path, capsys):
    live, old = tmp_path / "live", tmp_path / "old"
    assert main(ARGS + ["--out", str(live)]) == 0, capsys.readouterr().err
    assert main(ARGS + ["--no-seed-reference", "--out", str(old)]) == 0, capsys.readouterr().err
    assert "mean_minus_seed" not in (old / "curve.csv").read_text()
    out = tmp_path / "curve"
    rc = _script().main([str(old), "--agent", "library/agents/A0.agent", "--node", "WalkFront_S",
                         "--workers", "1", "--out", str(out)])
    assert rc == 0
    got, want = _curve(out / "curve.csv"), _curve(live / "curve.csv")
    assert len(got) == len(want) == 2
    for g, w in zip(got, want):
        for k in ("seed_ref", "mean_minus_seed", "best_minus_seed", "mean_minus_seed_stderr"):
            assert float(g[k]) == pytest.approx(float(w[k]), abs=1e-9), k
    ref = [json.loads(line) for line in (out / "reference.jsonl").read_text().splitlines()]
    live_ref = [json.loads(line) for line in (live / "evaluations.jsonl").read_text().splitlines()
                if '"reference"' in line]
    assert [r["seed"] for r in ref] == [r["seed"] for r in live_ref]
    assert (out / "curve.png").stat().st_size > 0
    assert json.loads((out / "summary.json").read_text())["reference_simulations"] == 4


def test_the_script_refuses_what_it_cannot_pair(tmp_path, capsys):
    own = tmp_path / "own"
    assert main([a for a in ARGS if a != "--common-seeds"] + ["--out", str(own)]) == 0
    mod = _script()
    assert mod.main([str(own), "--agent", "library/agents/A0.agent", "--node", "WalkFront_S", "--out",
                     str(tmp_path / "c")]) == 2
    assert "common seeds" in capsys.readouterr().err
    assert mod.main([str(own), "--agent", "library/agents/A0.agent", "--node", "WalkFront_S", "--out", str(own)]) == 2
    assert "another folder" in capsys.readouterr().err
    crn = tmp_path / "crn"
    assert main(ARGS + ["--no-seed-reference", "--out", str(crn)]) == 0
    assert mod.main([str(crn), "--agent", "library/agents/A1.agent", "--node", "WalkFront_S", "--out",
                     str(tmp_path / "c")]) == 2
    assert "not WalkFront_S in library/agents/A1.agent" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()
