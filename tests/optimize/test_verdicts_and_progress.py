"""Issue 13: honest verdicts (veering, no better than the seed), the learning-curve figure's
axes, progress for every phase (and a callback for Python), and the BrokenProcessPool hint."""

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from skilldsl.optimize import optimize
from skilldsl.optimize.harness import HEADING_LIMIT_DEG, heading_limit, stats, verdict
from skilldsl.tasks.base import Evaluation
from skilldsl.tasks.quadratic import NoisyQuadratic


def _runs(turns, fell=()):
    return [{"fitness": 4.0, "info": {"fell": i in fell, "turn_deg": t, "lateral_m": 0.1 * t}}
            for i, t in enumerate(turns)]


def test_an_answer_that_veers_in_more_than_one_of_ten_runs_is_not_a_result():
    s = stats(_runs([5, 100, 107, -3, 0, 1, 2, 3, 4, 5]), heading_limit_deg=45.0, detail=True)
    assert s["veers"] == 2 and s["heading_limit_deg"] == 45.0
    assert [r["turn_deg"] for r in s["per_run_gait"]][1:3] == [100, 107]
    v = verdict(s)
    assert v.startswith("NOT A RESULT") and "veers" in v and "45°" in v and "2 of 10" in v
    one = stats(_runs([5, 100, 0, 0, 0, 0, 0, 0, 0, 0]), heading_limit_deg=45.0)
    assert verdict(one).startswith("ok") and "1 of 10" in verdict(one)
    assert verdict(stats(_runs([100] * 10))) == "ok"          # no limit given: turning is not judged


def test_walks_have_a_heading_limit_and_turns_do_not():
    class W:
        name = "walk_front"

    class T:
        name = "turn"

    class Own:
        name = "turn"
        heading_limit_deg = 10

    assert heading_limit(W()) == HEADING_LIMIT_DEG and heading_limit(T()) is None and heading_limit(Own()) == 10


def test_an_answer_no_better_than_the_seed_says_so():
    seed = {"mean": 4.2, "stderr": 0.03, "runs": 10, "falls": 0}
    worse = {"mean": 3.9, "stderr": 0.03, "runs": 10, "falls": 0}
    assert verdict(worse, seed=seed).startswith("NO BETTER THAN THE SEED")
    assert "4.2" in verdict(worse, seed=seed) and "3.9" in verdict(worse, seed=seed)
    assert verdict(seed, seed=seed).startswith("NO BETTER THAN THE SEED")        # equal is not better
    fell = {**worse, "falls": 5}
    assert verdict(fell, seed=seed).startswith("NOT A RESULT") and "no better than the seed" in verdict(fell, seed=seed)
    close = {"mean": 4.21, "stderr": 0.03, "runs": 10, "falls": 0}
    assert verdict(close, seed=seed).startswith("ok") and "not clearly better" in verdict(close, seed=seed)
    assert verdict({"mean": 5.0, "stderr": 0.03, "runs": 10, "falls": 0}, seed=seed) == "ok"
    assert verdict({"mean": float("nan"), "stderr": 0.0, "runs": 0}).startswith("NOT A RESULT")


class SeedIsBest(NoisyQuadratic):
    """The seed (all zeros) is the optimum and there is no noise: no search can beat it."""

    def evaluate(self, values, seed):
        x = np.array([values[f"p{i}"] for i in range(self.n)], dtype=float)
        return Evaluation(-float(np.sum(x ** 2)))


def test_a_run_whose_answer_is_no_better_than_its_seed_is_marked(tmp_path, capsys):
    t = SeedIsBest()
    res = optimize(t, t.space(), budget=24, popsize=4, avg=2, seed=0, workers=1, reeval_runs=2, out=tmp_path / "r")
    s = res.summary
    assert s["better_than_seed"] is False and s["verdict"].startswith("NO BETTER THAN THE SEED")
    toml = (tmp_path / "r" / "best_params.toml").read_text()
    assert toml.startswith("# NOT BETTER THAN THE SEED")
    assert (tmp_path / "r" / "best_params.txt").read_text().startswith("# NOT BETTER THAN THE SEED")
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["better_than_seed"] is False


def test_the_learning_curve_has_one_unit_per_labelled_axis():
    from skilldsl.optimize.outputs import curve_figure
    curve = [{"generation": g, "evaluations": 10 * g, "best": 1.0 + g, "best_stderr": 0.1, "mean": g,
              "mean_stderr": 0.1, "fall_rate": 0.1, "flight_fraction": 0.2, "pitch_mean_deg": 5.0 + g}
             for g in range(1, 5)]
    fig = curve_figure(curve, unit="m")
    axes = fig.get_axes()
    assert len(axes) == 3                                     # fitness; % below; degrees on a twin
    assert all(ax.get_ylabel() for ax in axes)
    top, pct, deg = axes
    assert "%" in pct.get_ylabel() and "deg" in deg.get_ylabel()
    assert all("%" in ln.get_label() for ln in pct.get_lines())
    assert all("deg" in ln.get_label() for ln in deg.get_lines())
    assert pct.get_legend() is not None and len(pct.get_legend().get_texts()) == 3


def test_progress_callback_sees_every_phase_labelled():
    events = []
    t = NoisyQuadratic()
    optimize(t, t.space(), budget=24, popsize=4, avg=2, seed=0, workers=1, reeval_runs=3, progress=events.append)
    phases = [e for e in events if e["event"] == "phase"]
    assert [p["phase"] for p in phases] == ["seed", "search", "final"]
    assert all(p["label"] for p in phases) and phases[0]["total"] == 3 and phases[1]["total"] == 24
    seed_progress = [e["done"] for e in events if e["event"] == "progress" and e["phase"] == "seed"]
    assert seed_progress and seed_progress[-1] == 3                 # the seed's bar moves too
    assert len([e for e in events if e["event"] == "generation"]) == 3
    assert events[0]["event"] == "start" and events[-1]["event"] == "done"


def test_the_search_bar_counts_the_seeds_runs_and_the_log_keeps_one_line_a_generation():
    """With common seeds the search's bar holds the seed's runs on each generation's trials too,
    reaches its total, and what is logged (not a terminal: a generation's line, a message) is one
    line however long, the generation's with the mean against the seed."""
    import io
    from rich.console import Console
    from skilldsl.optimize.progress import RichProgress
    events = []
    t = NoisyQuadratic()
    optimize(t, t.space(), budget=24, popsize=4, avg=2, seed=0, workers=1, reeval_runs=3, common_seeds=True,
             progress=events.append)
    search = [e for e in events if e["event"] == "phase" and e["phase"] == "search"][0]
    assert search["total"] == 24 + 3 * 2
    done = [e["done"] for e in events if e["event"] == "progress" and e["phase"] == "search"]
    assert done[-1] == 30
    buf = io.StringIO()
    bar = RichProgress("run", console=Console(file=buf, width=60))
    optimize(t, t.space(), budget=24, popsize=4, avg=2, seed=0, workers=1, reeval_runs=3, common_seeds=True,
             finalists=1, progress=bar)
    lines = [ln for ln in buf.getvalue().splitlines() if ln.startswith("gen ") and " evals " in ln]
    assert len(lines) == 3 and all("mean - seed" in ln and len(ln) > 60 for ln in lines)
    chosen = [ln for ln in buf.getvalue().splitlines() if ln.startswith("selected finalist")]
    assert len(chosen) == 1 and len(chosen[0]) > 60 and chosen[0].rstrip().endswith(")")   # a message, whole


NO_GUARD = textwrap.dedent("""
    from skilldsl.optimize import RunError, optimize
    from skilldsl.tasks.quadratic import NoisyQuadratic
    t = NoisyQuadratic()
    try:
        optimize(t, t.space(), budget=24, popsize=4, avg=2, workers=2, reeval_runs=2)
    except RunError as e:
        print("RunError:", e)
""")


def test_a_script_without_a_main_guard_is_told_so(tmp_path):
    script = tmp_path / "myscript.py"
    script.write_text(NO_GUARD)
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert "RunError:" in p.stdout, p.stdout + p.stderr
    assert "BrokenProcessPool" in p.stdout and 'if __name__ == "__main__":' in p.stdout
    assert "myscript.py" in p.stdout
