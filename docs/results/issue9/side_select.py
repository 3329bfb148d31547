"""Choosing a Side_L that keeps its heading. CMA-ES's answer (0.43 m/s) veered by more than 45
deg in 9 of its 10 re-evaluation runs (the walk_side task scores metres sideways only). The
search also holds candidates that did not. Take the 8 search candidates with the best 10-run
means among those that never fell and never turned more than 20 deg in their 10 search runs.
Measure each on 30 selection runs of the task, `heldout.py --seed 1`'s seeds, which no other
figure uses. Keep the fastest with at most 1 fall and at most 1 veer (|heading| > 45 deg).
It is then measured on the 30 held-out runs: heldout.py --seed 0.

    python docs/results/issue9/side_select.py runs/i9-side-15000 > selection.json
"""
import collections
import json
import re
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
                if not any(r["info"]["fell"] for r in v) and max(abs(r["info"]["turn_deg"]) for r in v) <= 20),
               key=lambda c: -c[0])[:8]
template = open("library/skills/side.skill").read()
out = []
for mean10, (gen, cand), params in cands:
    text = template
    for name, value in params.items():
        text = re.sub(rf"PARAM \${name} = \S+", f"PARAM ${name} = {value!r}", text)
    path = "/tmp/side_select_candidate.skill"
    open(path, "w").write(text)
    task, _ = make_task("walk_side", path, "Side_L")
    sp = task.space()
    ev = task.evaluate_many(sp.mapping(sp.defaults), [derive_seed(1, 4, i) for i in range(30)])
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
