"""Choosing A0's Side_L from the side-stop run (the task that stops the side walk): CMA-ES's answer
fell in 8 of 30 held-out runs (not a result). Take the 12 search candidates with the best 10-run
means that never fell; measure each on 30 selection runs of the same task (the seeds of
`skilldsl evaluate --seed 1`, used by no other figure): mean, falls, veers (|heading| > 45 deg).
Keep the fastest with at most 1 fall and at most 1 veer; it is then measured on held-out runs
(`skilldsl evaluate ... --seed 7`).

    python docs/results/issue9/side_stop_select.py runs/i9-side-stop-15000 > docs/results/issue9/side_stop/selection.json
"""
import collections
import json
import sys

import numpy as np

from skilldsl.optimize.harness import derive_seed
from skilldsl.tasks import make_task

run = sys.argv[1]
rows = [json.loads(line) for line in open(f"{run}/evaluations.jsonl")]
groups = collections.defaultdict(list)
for r in rows:
    if r["phase"] == "search":
        groups[(r["gen"], r["cand"])].append(r)
cands = sorted(((float(np.mean([r["fitness"] for r in v])), k, v[0]["params"]) for k, v in groups.items()
                if not any(r["info"]["fell"] for r in v)), key=lambda c: -c[0])[:12]
task, _ = make_task("walk_side", "library/skills/side.skill", "Side_L")
seeds = [derive_seed(1, 4, i) for i in range(30)]
out = []
for mean10, (gen, cand), params in cands:
    evs = task.evaluate_many(params, seeds)
    f = [e.fitness for e in evs]
    falls = sum(e.info["fell"] for e in evs)
    veers = sum(abs(e.info["turn_deg"]) > 45 for e in evs)
    out.append({"gen": gen, "cand": cand, "search_mean10": mean10, "mean": float(np.mean(f)),
                "stderr": float(np.std(f, ddof=1) / np.sqrt(len(f))), "falls": int(falls), "veers": int(veers),
                "params": params})
    print(f"gen {gen} cand {cand}: {np.mean(f):.3f} m, falls {falls}, veers {veers}", file=sys.stderr)
ok = [c for c in out if c["falls"] <= 1 and c["veers"] <= 1]
best = max(ok, key=lambda c: c["mean"]) if ok else None
print(json.dumps({"candidates": out, "chosen": best}, indent=1))
