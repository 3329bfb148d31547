"""What the issue-9 selection scripts share: a run folder's search candidates, ranked.

    from candidates import search_candidates, SELECTION_SEEDS
    for mean10, (gen, cand), params in search_candidates("runs/i9-side-15000", 8, keep=never_fell): ...

The selection runs are those of `skilldsl evaluate --seed 1` (derive_seed(1, 4, i)), which no
search, re-evaluation or held-out figure (`--seed 0`, `--seed 7`) uses.
"""
import collections
import json

import numpy as np

from skilldsl.optimize.harness import derive_seed

SELECTION_SEEDS = [derive_seed(1, 4, i) for i in range(30)]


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
