"""The paper's thesis, tested (issue 11): A0 with the WalkFront_S found by optimising the walk on
its own (the walk_front task) against A1 (WalkFront_S optimised inside A0, under time to score),
at the same budget, over the same trials.

    python docs/results/issue11/thesis.py --iso runs/thesis-iso-b1000 \\
        --a1 runs/progression-b1000/A1.agent --runs 100 --seed 1000 --out runs/thesis-b1000

--iso is the isolated run's folder (its best_params.toml); --a1 the progression's A1 agent.
Writes A0iso.agent (the library's A0 with the isolated walk) into --out, scores it and A1 with
`skilldsl score` on the same seeds (trial i has seed --seed + i), and prints both and their
paired difference; thesis.json in --out has the figures. `--name A0int --task
walk_front_interleaved` does the same for a walk optimised on another task (the agent
A0int.agent, score-A0int/, thesis-A0int.json). `--start AGENT` puts the walk into another first
agent than the library's A0 (`--start library/agents/A0sc.agent --name A0sciso`: the nodes that
read WalkFront_S's file, the curves, take the walk too).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from skilldsl.files import atomic_write
from table3 import _kept, paired     # this folder's Table 3 script (run as a script, its folder is on sys.path)


def _score(agent: Path, runs: int, seed: int, workers: int, out: Path) -> dict:
    cmd = [sys.executable, "-m", "skilldsl", "score", str(agent), "--runs", str(runs), "--seed", str(seed),
           "--workers", str(workers), "--out", str(out), "--quiet"]
    if (out / "summary.json").exists():
        cmd.append("--resume")
    if subprocess.run(cmd).returncode != 0:
        sys.exit(f"thesis.py: scoring {agent} into {out} failed (its message above); with --a1-kept DIR the A1 "
                 "half pairs against a kept score instead of scoring A1")
    trials = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines() if line.strip()]
    return {"command": " ".join(cmd[1:]).replace("-m skilldsl", "skilldsl", 1),
            "summary": json.loads((out / "summary.json").read_text()),
            "times": {int(t["seed"]): float(t["time_s"]) for t in trials}}


def _a1(a, out: Path) -> dict:
    """A1's half: scored into out/score-A1, or with --a1-kept the kept score (the same runs and seeds)."""
    if not a.a1_kept:
        return _score(Path(a.a1), a.runs, a.seed, a.workers, out / "score-A1")
    got = _kept(Path(a.a1_kept), a.a1, a.runs, a.seed, any_digest=True)
    if got is None:
        sys.exit(f"thesis.py: {a.a1_kept} holds no kept score of --runs {a.runs} --seed {a.seed} "
                 "(summary.json and trials.csv, written by keep.py)")
    summary, times = got
    return {"command": f"kept in {a.a1_kept}", "summary": summary, "times": times}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iso", required=True, help="the isolated walk_front run folder (best_params.toml)")
    ap.add_argument("--a1", required=True, help="A1.agent from the progression")
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--name", default="A0iso", help="the agent's name (default A0iso)")
    ap.add_argument("--start", help="the agent the walk goes into (default: the library's A0)")
    ap.add_argument("--task", default="walk_front", help="the task the --iso run optimised (default walk_front)")
    ap.add_argument("--a1-kept", metavar="DIR", help="pair against A1's score kept by keep.py in DIR (summary.json, "
                    "trials.csv; its agent files may have changed since) instead of scoring --a1")
    a = ap.parse_args(argv)
    from skilldsl.graph.decouple import with_params
    from skilldsl.lang.paramfile import read_params
    from skilldsl.resources import library_path
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    values, diags = read_params(Path(a.iso) / "best_params.toml")
    if any(d.severity == "error" for d in diags):
        sys.exit(f"{a.iso}/best_params.toml: " + "; ".join(d.message for d in diags))
    iso_agent = out / f"{a.name}.agent"
    if not iso_agent.exists():
        # A0iso keeps the name it always had; any other name gets its own parameter file, so two
        # agents written into one --out never share (and overwrite) walk_front_s.toml
        own = None if a.name == "A0iso" else out / f"{a.name}_walk_front_s.toml"
        start = Path(a.start) if a.start else library_path("agents", "A0.agent")
        with_params(start, "WalkFront_S", values, iso_agent, params=own,
                    note=f"WalkFront_S optimised alone ({a.task} task): {a.iso}",
                    comment=f"{start.stem} with the WalkFront_S optimised on its own ({a.task}), from {a.iso}")
    res = {"iso": _score(iso_agent, a.runs, a.seed, a.workers, out / f"score-{a.name}"),
           "a1": _a1(a, out)}
    diff = paired(res["iso"]["times"], res["a1"]["times"]) or {"mean": float("nan"), "stderr": float("nan"), "n": 0}
    mean, se = diff["mean"], diff["stderr"]
    rows = {}
    for k in ("iso", "a1"):
        s = res[k]["summary"]
        rows[k] = {key: s[key] for key in ("mean_s", "stderr_s", "median_s", "goals", "caps", "stuck", "falls")}
        rows[k]["command"] = res[k]["command"]
        print(f"{k:4s}: {s['mean_s']:.1f} ± {s['stderr_s']:.1f} s, median {s['median_s']:.1f}, "
              f"goals {s['goals']}/{s['runs']}, falls {s['falls']}")
    print(f"{a.name} - A1, paired over {diff['n']} seeds: {mean:+.1f} ± {se:.1f} s "
          f"({'A1' if mean > 0 else a.name} faster)")
    doc = {"iso_run": a.iso, "iso_task": a.task, "name": a.name, "start": a.start or "library/agents/A0.agent",
           "a1_agent": a.a1, "runs": a.runs, "seed": a.seed, "agents": rows, "paired_difference_s": diff}
    atomic_write(out / ("thesis.json" if a.name == "A0iso" else f"thesis-{a.name}.json"), json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
