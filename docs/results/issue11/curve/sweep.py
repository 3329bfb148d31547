"""Variants of agent A5c (docs/results/issue11/curve/a5c, or the agent folder --base) scored on the
same trials: each variant is the agent's folder copied with some values changed (`c_yaw` goes into curve.toml, any other
name into the behaviour file's [params]), then `skilldsl score` on it.

    python docs/results/issue11/curve/sweep.py '{"c5": {"c_yaw": 5}, "t40": {"turn_on_deg": 40, "turn_off_deg": 25}}' \\
        --seed 1000 --runs 100 --out runs/curve-sweep [--ref docs/results/issue11/walkstop/score-A5sw/trials.csv]

Prints per variant the time to score, mean (standard error), goals and falls, and with --ref the
difference paired by seed against that run's trials (trials.csv or a run folder; it may be the
folder of the first variant, read once that has run). A variant whose folder already holds a
finished score is not run again.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

A5C = Path(__file__).resolve().parent / "a5c"


def times(path: Path) -> dict[int, float]:
    if path.is_dir():
        rows = [json.loads(line) for line in (path / "trials.jsonl").read_text().splitlines() if line.strip()]
        return {int(r["seed"]): float(r["time_s"]) for r in rows}
    with open(path) as f:
        return {int(r["seed"]): float(r["time_s"]) for r in csv.DictReader(f)}


def paired(a: dict, b: dict) -> tuple[int, float, float]:
    common = sorted(set(a) & set(b))
    d = [a[s] - b[s] for s in common]
    n = len(d)
    m = sum(d) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1)) if n > 1 else 0.0
    return n, m, sd / math.sqrt(n)


def variant(folder: Path, values: dict, base: Path = A5C) -> Path:
    """A copy of the agent folder `base` (one .agent file, the behaviour file it names) in
    `folder`, with `values` written in; returns the copy's agent file."""
    folder.mkdir(parents=True, exist_ok=True)
    for f in base.iterdir():
        if f.is_file():
            shutil.copy(f, folder / f.name)
    (agent,) = sorted(folder.glob("*.agent"))
    behaviour = re.search(r'^BEHAVIOUR \S+ WITH "([^"/]+)"', agent.read_text(), flags=re.M).group(1)
    for name, v in values.items():
        target = folder / ("curve.toml" if name == "c_yaw" else behaviour)
        text = target.read_text()
        line = f"{name} = {float(v)!r}"
        if re.search(rf"^{name} = ", text, flags=re.M):
            text = re.sub(rf"^{name} = .*$", line, text, flags=re.M)
        else:
            text = text.replace("[params]\n", f"[params]\n{line}\n", 1)
        target.write_text(text)
    return agent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("variants", help='JSON: {"name": {"value name": number, ...}, ...}')
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True, help="a folder per variant is made here")
    ap.add_argument("--ref", help="trials.csv or a run folder to pair against")
    ap.add_argument("--base", type=Path, default=A5C, help="the agent folder the variants copy (default: a5c)")
    a = ap.parse_args(argv)
    ref = None
    for name, values in json.loads(a.variants).items():
        folder = Path(a.out) / name
        score = folder / "score"
        if not (score / "summary.json").exists():
            agent = variant(folder / "agent", values, a.base)
            subprocess.run([sys.executable, "-m", "skilldsl", "score", str(agent), "--runs", str(a.runs),
                            "--seed", str(a.seed), "--workers", str(a.workers), "--out", str(score), "--quiet"],
                           check=True, stdout=subprocess.DEVNULL)
        s = json.loads((score / "summary.json").read_text())
        line = f"{name:10s} {json.dumps(values):50s} {s['mean_s']:6.1f} ({s['stderr_s']:.1f}) s  goals {s['goals']}  falls {s['falls']}"
        if a.ref:
            ref = ref or times(Path(a.ref))      # read once it exists: --ref may be the first variant's run
            n, m, se = paired(times(score), ref)
            line += f"  paired ({n}): {m:+.1f} ({se:.1f}) s"
        print(line, flush=True)


if __name__ == "__main__":
    main()
