"""The paired learning curve of a common-seeds run made before the seed reference existed (issue 11).

Since 2026-12-24 `optimize --common-seeds` runs the seed on each generation's trials and puts the
population's mean and best minus the seed, paired, into curve.csv and curve.png
(docs/optimize.md, "The learning curve under common seeds"). The library's A2-A5 steps ran
before that. This script runs the seed on each finished generation's trials of such a run
(the same seeds: key (5, generation, run) of the run's master seed), pairs them with the
candidates' fitnesses in its evaluations.jsonl, and writes the curve with the reference into
a new folder (never into the run folder):

    python docs/results/issue11/reference_curve.py runs/prog-a5m2/A5-behaviour --agent runs/prog-a5m2/A4.agent \\
        --node behaviour --workers 2 --out docs/results/issue11/a2-dribble/prog-a5m2/A5-reference

The seed's values are the run's own (its "seed" phase records); `--agent` and `--node` are the
task's, as its checkpoint's config names them (checked). Writes curve.csv and curve.png (the
columns and panel of a run with the reference, and each generation's trial share), reference.jsonl (the seed's trials: generation,
run, seed, fitness) and summary.json (the generations' paired means, the command). `--replot` draws
curve.png again from --out's curve.csv, simulating nothing.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from collections import defaultdict
from pathlib import Path

from skilldsl.files import atomic_write
from skilldsl.optimize.checkpoint import load as load_checkpoint
from skilldsl.optimize.executors import make_executor
from skilldsl.optimize.harness import against_reference, derive_seed, dispatch, stats, trial_share
from skilldsl.optimize.outputs import COMMON_FIELDS, CURVE_FIELDS, REFERENCE_FIELDS, plot_curve


def _records(path: Path):
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            try:
                r = json.loads(line)
            except ValueError:
                continue
            if isinstance(r, dict):
                yield r


def _plot(rows, run: Path, out: Path, a) -> None:
    summary = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    plot_curve(rows, out / "curve.png", unit=summary.get("unit", "s"), title=f"{run.name}: {a.node} in {Path(a.agent).stem}",
               final=summary.get("final"), seed_fitness=summary.get("seed_fitness"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="a finished or interrupted common-seeds run folder")
    ap.add_argument("--agent", required=True, help="the agent the run's task scored (its config's agent)")
    ap.add_argument("--node", required=True, help="the node it optimised (a skill node, or behaviour)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True, help="a new folder for the curve (not the run folder)")
    ap.add_argument("--replot", action="store_true", help="only draw curve.png again from --out's curve.csv")
    a = ap.parse_args(argv)
    run, out = Path(a.run), Path(a.out)
    if out.resolve() == run.resolve():
        print("error: --out must be another folder than the run's", file=sys.stderr)
        return 2
    if a.replot:
        with open(out / "curve.csv", newline="") as fh:
            rows = [{k: (float(v) if v not in ("", None) else None) for k, v in row.items()} for row in csv.DictReader(fh)]
        _plot(rows, run, out, a)
        print(f"written: {out}/curve.png")
        return 0
    state = load_checkpoint(run / "checkpoint.json")
    cfg = state["config"]
    if not cfg.get("common_seeds"):
        print(f"error: {run} did not run on common seeds: its candidates have no trials in common", file=sys.stderr)
        return 2
    task_cfg = cfg["task"]
    if task_cfg.get("agent") != a.agent or task_cfg.get("skill") != a.node:
        print(f"error: {run} scored {task_cfg.get('skill')} in {task_cfg.get('agent')}, not {a.node} in {a.agent}",
              file=sys.stderr)
        return 2
    master, avg, pop, gens = int(cfg["seed"]), int(cfg["avg"]), int(cfg["popsize"]), int(state["gen"])
    seed_values, per = None, defaultdict(lambda: defaultdict(dict))
    for r in _records(run / "evaluations.jsonl"):
        if r.get("phase") == "seed" and seed_values is None:
            seed_values = r["params"]
        elif r.get("phase") == "search" and r.get("gen", gens) < gens:
            per[r["gen"]][r["cand"]][r["run"]] = {"fitness": r.get("fitness")}
    if seed_values is None:
        print(f"error: {run}/evaluations.jsonl has no seed records", file=sys.stderr)
        return 2

    from skilldsl.tasks.score import TimeToScore
    task = TimeToScore(a.agent, a.node, cap_s=float(task_cfg.get("cap_s", 300.0)), truth=bool(task_cfg.get("truth")),
                       thresholds=tuple(task_cfg.get("thresholds") or ()))
    jobs = [(seed_values, derive_seed(master, 5, g, r)) for g in range(gens) for r in range(avg)]
    print(f"{run}: the seed on {gens} generations x {avg} trials ({len(jobs)} simulations)", flush=True)
    handle = make_executor(a.workers)
    with handle:
        res = dispatch(task, jobs, handle, time_limit=None)
    rows = []
    with open(run / "curve.csv", newline="") as fh:
        curve = [{k: (float(v) if v not in ("", None) else None) for k, v in row.items()} for row in csv.DictReader(fh)]
    penalty = float(task_cfg.get("penalty", -300.0))
    for g in range(gens):
        cand = [[per[g][c][r] for r in range(avg)] for c in range(pop)]
        ref = res[g * avg:(g + 1) * avg]
        means = [stats(c, penalty)["mean"] for c in cand]
        best = max(range(pop), key=lambda c: means[c])
        row = dict(curve[g])
        row.update(against_reference(cand, ref, best, penalty), trial_share=trial_share(cand, penalty))
        rows.append(row)
    out.mkdir(parents=True, exist_ok=True)
    fields = CURVE_FIELDS + COMMON_FIELDS + REFERENCE_FIELDS
    lines = [",".join(fields)] + [",".join("" if r.get(k) is None else repr(r[k]) for k in fields) for r in rows]
    atomic_write(out / "curve.csv", "\n".join(lines) + "\n")
    atomic_write(out / "reference.jsonl", "".join(
        json.dumps({"gen": g, "run": r, "seed": jobs[g * avg + r][1], "fitness": res[g * avg + r]["fitness"]}) + "\n"
        for g in range(gens) for r in range(avg)))
    _plot(rows, run, out, a)
    last = rows[-5:]
    tail = sum(r["mean_minus_seed"] for r in last) / len(last)
    report = {"run": str(run), "agent": a.agent, "node": a.node, "generations": gens, "avg": avg,
              "reference_simulations": len(jobs),
              "mean_minus_seed": [r["mean_minus_seed"] for r in rows],
              "mean_minus_seed_stderr": [r["mean_minus_seed_stderr"] for r in rows],
              "best_minus_seed": [r["best_minus_seed"] for r in rows],
              "last5_mean_minus_seed": tail,
              "trial_share": [r["trial_share"] for r in rows],
              "command": "python docs/results/issue11/reference_curve.py " + " ".join(argv or sys.argv[1:])}
    atomic_write(out / "summary.json", json.dumps(report, indent=1) + "\n")
    for r in rows:
        print(f"gen {int(r['generation']):3d}  mean {r['mean']:8.2f}  seed there {r['seed_ref']:8.2f}  "
              f"mean - seed {r['mean_minus_seed']:+7.2f} ({r['mean_minus_seed_stderr']:.2f})  "
              f"best - seed {r['best_minus_seed']:+7.2f}  trial share {r['trial_share'] or 0:.2f}")
    print(f"last 5 generations: the population's mean minus the seed {tail:+.2f} (fitness; +: faster than the seed)")
    print(f"written: {out}/curve.csv, curve.png, reference.jsonl, summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
