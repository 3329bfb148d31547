"""Looking for a Turn_L that can stop. CMA-ES's answer turns at 282 deg/s but falls in 29 of 30 runs
when the turn hands over to Stand, and in 29 of 30 when it hands over to WalkFront_S.
Does the search hold fast turns that hand over safely? (Result, docs/results/issue9/turn/selection.json:
two stop into Stand safely, none into the walk; nothing was chosen and the answer stays installed.) Take
the 12 search candidates with the best 10-run means that never fell. Measure each on
selection runs no other figure uses:
- the turn rate over 30 runs of the task, `heldout.py --seed 1`'s seeds;
- the falls, over seeds 200-229 and without recovery, of [Stand 0.5, Turn_L 2, Stand 3] and
  of [Stand 0.5, Turn_L 2, WalkFront_S 5].
Keep the fastest candidate with at most 1 fall in each. It is then measured on held-out runs:
heldout.py --seed 0, and transitions.py on seeds 100-129.

    python docs/results/issue9/turn_select.py runs/i9-turn-15000 > selection.json

Its figures (docs/results/issue9/turn/selection.json) were measured at 71b2f6f, on the 10 s turn
task; since 2f1eafb that task stops the turn, so a rerun measures that instead.
"""
import json
import sys

import numpy as np

from candidates import SELECTION_SEEDS, search_candidates
from skilldsl.runtime import run_many
from skilldsl.sim import Simulator
from skilldsl.tasks import make_task

sim = Simulator()
task, _ = make_task("turn", "library/skills/turn.skill", "Turn_L")
out = []
for mean10, (gen, cand), params in search_candidates(sys.argv[1], 12):
    sk = task.compile_skills(params)          # the candidate Turn_L, the library's Stand and walk
    stop = run_many(sim, sk, [("Stand", 0.5), ("Turn_L", 2.0), ("Stand", 3.0)], list(range(200, 230)), recover=False)
    walk = run_many(sim, sk, [("Stand", 0.5), ("Turn_L", 2.0), ("WalkFront_S", 5.0)], list(range(200, 230)),
                    recover=False)
    ev = task.evaluate_many(params, SELECTION_SEEDS)
    row = {"generation": gen, "candidate": cand, "search_mean_10_runs": mean10,
           "selection_rate": float(np.mean([e.fitness for e in ev])), "selection_task_falls": sum(e.info["fell"] for e in ev),
           "stop_falls": sum(r.fell for r in stop), "to_walk_falls": sum(r.fell for r in walk), "params": params}
    print(json.dumps({k: v for k, v in row.items() if k != "params"}), file=sys.stderr, flush=True)
    out.append(row)
ok = [r for r in out if r["stop_falls"] <= 1 and r["to_walk_falls"] <= 1 and r["selection_task_falls"] <= 1]
chosen = max(ok, key=lambda r: r["selection_rate"]) if ok else None
print(json.dumps({"how": __doc__, "candidates": out, "chosen": chosen}, indent=1))
