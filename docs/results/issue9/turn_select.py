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
"""
import collections
import json
import re
import sys

import numpy as np

from skilldsl.optimize.harness import derive_seed
from skilldsl.runtime import run_many
from skilldsl.sim import Simulator
from skilldsl.sim.load import compile_file, library_skills
from skilldsl.tasks import make_task

run = sys.argv[1]
rows = [json.loads(line) for line in open(f"{run}/evaluations.jsonl")]
groups = collections.defaultdict(list)
for r in rows:
    if r["phase"] == "search":
        groups[(r["gen"], r["cand"])].append(r)
cands = sorted(((float(np.mean([r["fitness"] for r in v])), k, v[0]["params"]) for k, v in groups.items()
                if not any(r["info"]["fell"] for r in v)), key=lambda c: -c[0])[:12]
sim = Simulator()
lib = library_skills()
template = open("library/skills/turn.skill").read()
out = []
for mean10, (gen, cand), params in cands:
    text = template
    for name, value in params.items():
        text = re.sub(rf"PARAM \${name} = \S+", f"PARAM ${name} = {value!r}", text)
    path = "/tmp/turn_select_candidate.skill"
    open(path, "w").write(text)
    sk = {**lib, **compile_file(path)[0]}
    stop = run_many(sim, sk, [("Stand", 0.5), ("Turn_L", 2.0), ("Stand", 3.0)], list(range(200, 230)), recover=False)
    walk = run_many(sim, sk, [("Stand", 0.5), ("Turn_L", 2.0), ("WalkFront_S", 5.0)], list(range(200, 230)),
                    recover=False)
    task, _ = make_task("turn", path, "Turn_L")
    sp = task.space()
    ev = task.evaluate_many(sp.mapping(sp.defaults), [derive_seed(1, 4, i) for i in range(30)])
    row = {"generation": gen, "candidate": cand, "search_mean_10_runs": mean10,
           "selection_rate": float(np.mean([e.fitness for e in ev])), "selection_task_falls": sum(e.info["fell"] for e in ev),
           "stop_falls": sum(r.fell for r in stop), "to_walk_falls": sum(r.fell for r in walk), "params": params}
    print(json.dumps({k: v for k, v in row.items() if k != "params"}), file=sys.stderr, flush=True)
    out.append(row)
ok = [r for r in out if r["stop_falls"] <= 1 and r["to_walk_falls"] <= 1 and r["selection_task_falls"] <= 1]
chosen = max(ok, key=lambda r: r["selection_rate"]) if ok else None
print(json.dumps({"how": __doc__, "candidates": out, "chosen": chosen}, indent=1))
