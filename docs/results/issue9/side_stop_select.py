"""Choosing A0's Side_L from the side-stop run (the task that stops the side walk): CMA-ES's answer
fell in 8 of 30 held-out runs (not a result). Take the 12 search candidates with the best 10-run
means that never fell; measure each on 30 selection runs of the same task (the seeds of
`skilldsl evaluate --seed 1`, used by no other figure): mean, falls, veers (|heading| > 45 deg).
Keep the fastest with at most 1 fall and at most 1 veer; it is then measured on held-out runs
(`skilldsl evaluate ... --seed 7`).

    python docs/results/issue9/side_stop_select.py runs/i9-side-stop-15000 > docs/results/issue9/side_stop/selection.json
"""
import json
import sys

import numpy as np

from candidates import SELECTION_SEEDS, search_candidates
from skilldsl.tasks import make_task

task, _ = make_task("walk_side", "library/skills/side.skill", "Side_L")
out = []
for mean10, (gen, cand), params in search_candidates(sys.argv[1], 12):
    evs = task.evaluate_many(params, SELECTION_SEEDS)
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
