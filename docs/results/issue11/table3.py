"""Table 3 for our agents: time to score of A0 ... A5 over the same trials, beside the paper's,
as a table (table3.md, table3.json) and a bar chart with standard-error bars (table3.png).

    python docs/results/issue11/table3.py --agents library/agents/A0.agent runs/progression-b1000/A1.agent ... \\
        --runs 100 --seed 1000 --out runs/table3-b1000 [--workers 2] [--note "budget 1000 per step"]

Each agent is scored with `skilldsl score AGENT --runs N --seed S --out OUT/score-NAME` (resumed
when its folder exists, so a rerun only adds what is missing); trial i has seed S + i for every
agent. The files go into --out. The table pairs every agent's trials with the first agent's by
seed (the difference's mean and standard error).

--kept DIR reuses scores kept by keep.py (DIR/score-NAME: summary.json and trials.csv) instead
of scoring again, where they are of the same agent files (the summary's agent_digest), runs and
seed; a fresh checkout then scores only the agents not kept.

--reuse NAME=DIR takes the kept score in DIR for agent NAME (the stem of one of --agents) even
where its agent files have changed since (the same runs and seed are still required). The table
says so in that row: use it only where the change cannot reach the agent's play, and say why
(the v2 progression: walk.skill's WalkBack_S was re-seeded, which A0-A2 never play).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path

from skilldsl.files import atomic_write

PAPER = {"A0": (63.52, 1.05), "A5": (34.49, 0.89)}   # the paper's Table 3 (500 trials; A1-A4 "between")


def paired(x: dict, y: dict) -> dict | None:
    """Mean and standard error of x - y over the seeds both have."""
    seeds = sorted(set(x) & set(y))
    if len(seeds) < 2:
        return None
    d = [x[k] - y[k] for k in seeds]
    m = sum(d) / len(d)
    se = math.sqrt(sum((v - m) ** 2 for v in d) / (len(d) - 1) / len(d))
    return {"mean": m, "stderr": se, "n": len(d)}


def _kept(folder: Path, agent: str, runs: int, seed: int, any_digest: bool = False):
    """(summary, {seed: time}) of a kept score of this agent, runs and seed; None if there is none
    or it is of something else (with any_digest, of other agent files is accepted and marked in
    the summary as "digest_differs")."""
    import csv
    if not (folder / "summary.json").is_file() or not (folder / "trials.csv").is_file():
        return None
    from skilldsl.commands.score import agent_digest
    from skilldsl.graph.load import load_agent
    s = json.loads((folder / "summary.json").read_text())
    opts = s.get("options", {})
    if opts.get("runs") != runs or opts.get("seed") != seed:
        print(f"{folder}: kept for --runs {opts.get('runs')} --seed {opts.get('seed')}: scoring again")
        return None
    if s.get("agent_digest") != agent_digest(load_agent(Path(agent))):
        if not any_digest:
            print(f"{folder}: kept for other agent files (agent_digest): scoring again")
            return None
        s["digest_differs"] = True
    with open(folder / "trials.csv", newline="") as fh:
        times = {int(r["seed"]): float(r["time_s"]) for r in csv.DictReader(fh)}
    return s, times


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", nargs="+", required=True)
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--note", default="")
    ap.add_argument("--kept", default=None, metavar="DIR",
                    help="folder of kept scores (DIR/score-NAME/summary.json + trials.csv) to reuse")
    ap.add_argument("--reuse", action="append", default=[], metavar="NAME=DIR",
                    help="the kept score in DIR for agent NAME, even of since-changed agent files")
    a = ap.parse_args(argv)
    reuse = {}
    for r in a.reuse:
        name, sep, d = r.partition("=")
        if not sep or not d:
            ap.error(f"--reuse {r!r}: expected NAME=DIR")
        reuse[name] = Path(d)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    times = {}
    for agent in a.agents:
        name = Path(agent).stem
        folder = out / f"score-{name}"
        cmd = ["skilldsl", "score", agent, "--runs", str(a.runs), "--seed", str(a.seed),
               "--workers", str(a.workers), "--out", str(folder), "--quiet"]
        if name in reuse:
            kept = _kept(reuse[name], agent, a.runs, a.seed, any_digest=True)
            if kept is None:
                sys.exit(f"--reuse {name}={reuse[name]}: no kept score of --runs {a.runs} --seed {a.seed} there")
            src = str(reuse[name])
        else:
            kept = _kept(Path(a.kept) / f"score-{name}", agent, a.runs, a.seed) if a.kept else None
            src = f"{a.kept}/score-{name}"
        if kept is not None:
            s, times[name] = kept
            print(f"{name}: kept score reused ({src})" + (" of earlier agent files" if s.get("digest_differs") else ""))
        else:
            run = [sys.executable, "-m", "skilldsl"] + cmd[1:]
            if (folder / "summary.json").exists():
                run.append("--resume")
            subprocess.run(run, check=True)
            s = json.loads((folder / "summary.json").read_text())
            times[name] = {int(t["seed"]): float(t["time_s"]) for t in map(json.loads, filter(
                str.strip, (folder / "trials.jsonl").read_text().splitlines()))}
        rows.append({"agent": name, "file": agent, "mean_s": s["mean_s"], "stderr_s": s["stderr_s"],
                     "median_s": s["median_s"], "runs": s["runs"], "goals": s["goals"],
                     "not_scored": s["runs"] - s["goals"], "stuck": s.get("stuck", 0), "falls": s["falls"],
                     "wall_s": s.get("wall_seconds"), "git_commit": s.get("git_commit"), "command": " ".join(cmd)})
        if s.get("digest_differs"):
            rows[-1]["reused_from"] = src
            rows[-1]["command"] += f"  (kept score of earlier agent files, commit {str(s.get('git_commit'))[:7]}: {src})"
    first = rows[0]["agent"]
    for prev, r in zip(rows, rows[1:]):
        r["paired_vs_first"] = paired(times[r["agent"]], times[first])
        r["paired_vs_previous"] = paired(times[r["agent"]], times[prev["agent"]])
    lines = [f"| agent | paper (500 trials) | ours: mean (se) s | median s | goals | caps (of them stuck) | falls "
             f"| minus {first}, paired (se) s | minus the row above, paired (se) s | command |",
             "|---|---|---|---|---|---|---|---|---|---|"]

    def fmt(d):
        return f"{d['mean']:+.1f} ({d['stderr']:.1f}) over {d['n']}" if d else "–"
    for r in rows:
        p = PAPER.get(r["agent"])
        ps = f"{p[0]:.2f} ({p[1]:.2f})" if p else ("between A0 and A5" if r["agent"] in ("A1", "A2", "A3", "A4") else "–")
        lines.append(f"| {r['agent']} | {ps} | {r['mean_s']:.1f} ({r['stderr_s']:.1f}) | {r['median_s']:.1f} | "
                     f"{r['goals']}/{r['runs']} | {r['not_scored']} ({r['stuck']}) | {r['falls']} | "
                     f"{fmt(r.get('paired_vs_first'))} | "
                     f"{fmt(r.get('paired_vs_previous'))} | `{r['command']}` |")
    md = "\n".join(lines) + "\n" + (f"\n{a.note}\n" if a.note else "")
    atomic_write(out / "table3.md", md)
    atomic_write(out / "table3.json", json.dumps({"runs": a.runs, "seed": a.seed, "note": a.note, "rows": rows}, indent=1))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    names = [r["agent"] for r in rows]
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.bar(x - 0.2, [r["mean_s"] for r in rows], 0.4, yerr=[r["stderr_s"] for r in rows], capsize=4,
           label=f"ours ({a.runs} trials each)", color="tab:blue")
    pv = [PAPER.get(n, (np.nan, np.nan)) for n in names]
    ax.bar(x + 0.2, [p[0] for p in pv], 0.4, yerr=[p[1] for p in pv], capsize=4,
           label="the paper (500 trials each)", color="tab:gray")
    ax.set_xticks(x, names)
    ax.set_ylabel("time to score (s), mean ± standard error")
    import textwrap
    ax.set_title("Table 3: time to score, A0 to A5" + ("\n" + textwrap.fill(a.note, 90) if a.note else ""), fontsize=9)
    ax.legend()
    fig.tight_layout()
    tmp = out / "table3.png.tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out / "table3.png")
    print(md)


if __name__ == "__main__":
    main()
