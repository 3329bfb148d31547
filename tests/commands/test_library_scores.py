"""The library's agents are the agents docs/results.md scores: each repeats the first trials of its
kept 500-trial score (Table 3's seeds, 1000 on) exactly, time, outcome, falls and kicks.

A library file edited without re-scoring (a parameter, a threshold, an edge) changes some trial,
and this says which agent and which trial. Slow: each trial is a whole game (opt-in, -m slow)."""
import csv
import json
from pathlib import Path

import pytest

from skilldsl.cli import main
from skilldsl.resources import library_path

KEPT = Path(__file__).resolve().parents[2] / "docs" / "results" / "issue11"
SCORES = {                     # the library agent: its kept Table 3 score (docs/results.md)
    "A0": KEPT / "first" / "score-A0",
    "A0sc": KEPT / "a0sc" / "score-A0sc",
    "A1": KEPT / "a0sc" / "score-A1sc",
    "A2": KEPT / "a2-dribble" / "score-A2dc",
    "A3": KEPT / "a2-dribble" / "line" / "score-A3d_start",
    "A4": KEPT / "a2-dribble" / "line" / "score-A4",
    "A5": KEPT / "a2-dribble" / "library-s1" / "score-A5",
}
TRIALS = 3
FIRST = {"A3": 36, "A4": 36}   # A4 plays as A3 but in 10 of the 500 trials, the first of them 1036


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _scored(path: Path) -> list[dict]:
    """A score folder's trials.jsonl as docs/results/issue11/keep.py writes it into trials.csv."""
    trials = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    return [{k: str(t[k]) for k in ("seed", "time_s", "outcome", "falls", "kicks")} for t in trials]


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCORES))
def test_a_library_agent_repeats_its_kept_score(name, tmp_path):
    kept = _rows(SCORES[name] / "trials.csv")
    assert len(kept) == 500 and kept[0]["seed"] == "1000"
    first = FIRST.get(name, 0)
    out = tmp_path / "score"
    assert main(["score", str(library_path("agents", f"{name}.agent")), "--runs", str(TRIALS),
                 "--seed", str(1000 + first), "--workers", "1", "--quiet", "--out", str(out)]) == 0
    assert _scored(out / "trials.jsonl") == kept[first:first + TRIALS]


def test_the_kept_scores_tell_the_library_agents_apart():
    """Each agent's checked trials differ from every other agent's kept trials there, so a library
    file swapped for another step's fails the test above."""
    rows = {name: _rows(d / "trials.csv") for name, d in SCORES.items() if (d / "trials.csv").is_file()}
    assert set(rows) == set(SCORES)
    for name, r in rows.items():
        first = FIRST.get(name, 0)
        mine = r[first:first + TRIALS]
        assert all(o[first:first + TRIALS] != mine for other, o in rows.items() if other != name), name
