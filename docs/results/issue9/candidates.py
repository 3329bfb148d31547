"""What the issue-9 selection scripts share: a run folder's search candidates, ranked.

    from candidates import search_candidates, SELECTION_SEEDS
    for mean10, (gen, cand), params in search_candidates("runs/i9-side-15000", 8, keep=never_fell): ...
    measured = measure_candidates(task, "runs/i9-side-stop-15000", 12)   # each on the 30 selection runs

The selection runs are those of `skilldsl evaluate --seed 1` (evaluation_seeds(1, 30)), which no
search, re-evaluation or held-out figure (`--seed 0`, `--seed 7`) uses.
"""
import collections
import json
import sys

import numpy as np

from skilldsl.optimize.harness import evaluation_seeds

SELECTION_SEEDS = evaluation_seeds(1, 30)


def never_fell(runs) -> bool:
    return not any(r["info"]["fell"] for r in runs)


def search_candidates(run: str, n: int, keep=never_fell):
    """The n search candidates of `run` (a run folder) with the best mean fitness over their
    search runs, among those whose runs pass `keep`: [(mean, (generation, candidate), params)]."""
    groups = collections.defaultdict(list)
    with open(f"{run}/evaluations.jsonl") as f:
        for line in f:
            r = json.loads(line)
            if r["phase"] == "search":
                groups[(r["gen"], r["cand"])].append(r)
    ranked = [(float(np.mean([r["fitness"] for r in v])), k, v[0]["params"]) for k, v in groups.items() if keep(v)]
    return sorted(ranked, key=lambda c: -c[0])[:n]


def measure_candidates(task, run: str, n: int) -> list:
    """The n best never-falling search candidates of `run`, each measured on the 30 selection
    runs of `task`: [{gen, cand, search_mean10, mean, stderr, falls, veers, params}], with a line
    of progress on stderr for each. A veer is a heading change beyond 45 degrees."""
    out = []
    for mean10, (gen, cand), params in search_candidates(run, n):
        evs = task.evaluate_many(params, SELECTION_SEEDS)
        f = [e.fitness for e in evs]
        falls = sum(e.info["fell"] for e in evs)
        veers = sum(abs(e.info["turn_deg"]) > 45 for e in evs)
        out.append({"gen": gen, "cand": cand, "search_mean10": mean10, "mean": float(np.mean(f)),
                    "stderr": float(np.std(f, ddof=1) / np.sqrt(len(f))), "falls": int(falls),
                    "veers": int(veers), "params": params})
        print(f"gen {gen} cand {cand}: search {mean10:.3f}, selection {np.mean(f):.3f}, falls {falls}, "
              f"veers {veers}", file=sys.stderr)
    return out


def fastest_passing(measured: list):
    """The fastest measured candidate with at most 1 fall and at most 1 veer in 30, or None."""
    ok = [c for c in measured if c["falls"] <= 1 and c["veers"] <= 1]
    return max(ok, key=lambda c: c["mean"]) if ok else None
