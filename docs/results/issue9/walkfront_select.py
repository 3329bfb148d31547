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

from candidates import fastest_passing, measure_candidates
from skilldsl.lang.paramfile import write_params_toml
from skilldsl.tasks import make_task

run, out_toml = sys.argv[1], sys.argv[2]
task, _ = make_task("walk_front", "library/skills/walk.skill", "WalkFront_S")
out = measure_candidates(task, run, 12)
best = fastest_passing(out)
if best is not None:
    write_params_toml(out_toml, best["params"],
                      header=f"WalkFront_S: {run} generation {best['gen']}, candidate {best['cand']}, chosen by walkfront_select.py")
print(json.dumps({"run": run, "candidates": out, "chosen": best}, indent=1))
