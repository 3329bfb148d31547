"""Choosing a Side_L that keeps its heading. CMA-ES's answer (0.43 m/s) veered by more than 45
deg in 9 of its 10 re-evaluation runs (the walk_side task scores metres sideways only). The
search also holds candidates that did not. Take the 8 search candidates with the best 10-run
means among those that never fell and never turned more than 20 deg in their 10 search runs.
Measure each on 30 selection runs of the task, `heldout.py --seed 1`'s seeds, which no other
figure uses. Keep the fastest with at most 1 fall and at most 1 veer (|heading| > 45 deg).
It is then measured on the 30 held-out runs: heldout.py --seed 0.

    python docs/results/issue9/side_select.py runs/i9-side-15000 > selection.json

Its figures (docs/results/issue9/side/selection.json) were measured at 64c551e, on the 15 s
walk_side task; since 3e518cd that task stops the side walk, so a rerun measures that instead.
"""
import json
import sys

import numpy as np

from candidates import SELECTION_SEEDS, search_candidates
from skilldsl.tasks import make_task

straight = lambda runs: not any(r["info"]["fell"] for r in runs) and max(abs(r["info"]["turn_deg"]) for r in runs) <= 20  # noqa: E731
task, _ = make_task("walk_side", "library/skills/side.skill", "Side_L")
out = []
for mean10, (gen, cand), params in search_candidates(sys.argv[1], 8, keep=straight):
    ev = task.evaluate_many(params, SELECTION_SEEDS)
    row = {"generation": gen, "candidate": cand, "search_mean_10_runs": mean10,
           "selection_mean_m": float(np.mean([e.fitness for e in ev])),
           "selection_falls": sum(bool(e.info["fell"]) for e in ev),
           "selection_veers": sum(abs(e.info["turn_deg"]) > 45 for e in ev),
           "selection_turn_deg_mean": float(np.mean([e.info["turn_deg"] for e in ev])), "params": params}
    print(json.dumps({k: v for k, v in row.items() if k != "params"}), file=sys.stderr, flush=True)
    out.append(row)
ok = [r for r in out if r["selection_falls"] <= 1 and r["selection_veers"] <= 1]
chosen = max(ok, key=lambda r: r["selection_mean_m"]) if ok else None
print(json.dumps({"how": __doc__, "candidates": out, "chosen": chosen}, indent=1))
