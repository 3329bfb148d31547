"""Choosing a WalkFront_S from the 45,000-simulation run, whose answer (CMA-ES's distribution
mean) fell in 9 of 30 held-out runs (not a result). Take the 12 search candidates with the best
10-run means that never fell; measure each on 30 selection runs of walk_front (the seeds of
`skilldsl evaluate --seed 1`, used by no other figure): mean, falls, veers (|heading| > 45 deg).
Keep the fastest with at most 1 fall and at most 1 veer and write its values to OUT.toml; it is
then measured on held-out runs (`skilldsl evaluate ... --params OUT.toml --seed 7`).

    python docs/results/issue9/walkfront_select.py runs/walkfront-45000 docs/results/issue9/walkfront-45000/selected.toml > docs/results/issue9/walkfront-45000/selection.json
"""
import json
import sys

import numpy as np

from candidates import SELECTION_SEEDS, search_candidates
from skilldsl.lang.paramfile import write_params_toml
from skilldsl.tasks import make_task

run, out_toml = sys.argv[1], sys.argv[2]
task, _ = make_task("walk_front", "library/skills/walk.skill", "WalkFront_S")
out = []
for mean10, (gen, cand), params in search_candidates(run, 12):
    evs = task.evaluate_many(params, SELECTION_SEEDS)
    f = [e.fitness for e in evs]
    falls = sum(e.info["fell"] for e in evs)
    veers = sum(abs(e.info["turn_deg"]) > 45 for e in evs)
    out.append({"gen": gen, "cand": cand, "search_mean10": mean10, "mean": float(np.mean(f)),
                "stderr": float(np.std(f, ddof=1) / np.sqrt(len(f))), "falls": int(falls), "veers": int(veers),
                "params": params})
    print(f"gen {gen} cand {cand}: search {mean10:.3f} m, selection {np.mean(f):.3f} m, falls {falls}, veers {veers}",
          file=sys.stderr)
ok = [c for c in out if c["falls"] <= 1 and c["veers"] <= 1]
best = max(ok, key=lambda c: c["mean"]) if ok else None
if best is not None:
    write_params_toml(out_toml, best["params"],
                      header=f"WalkFront_S: {run} generation {best['gen']}, candidate {best['cand']}, chosen by walkfront_select.py")
print(json.dumps({"run": run, "candidates": out, "chosen": best}, indent=1))
