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

from candidates import fastest_passing, measure_candidates
from skilldsl.tasks import make_task

task, _ = make_task("walk_side", "library/skills/side.skill", "Side_L")
out = measure_candidates(task, sys.argv[1], 12)
print(json.dumps({"candidates": out, "chosen": fastest_passing(out)}, indent=1))
