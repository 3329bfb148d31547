"""Closed-loop trials of the library's A0 with some behaviour thresholds overridden: how the
thresholds of docs/behaviours.md were chosen (issue 10). Each row of sweep.md is one call.

    python docs/results/issue10/sweep.py '{"settle_s": 0.6}' 0-39 [--agent A0.agent] [--workers 2]

The overrides are a JSON object of thresholds (the rest keep the agent's behaviour file); the
seeds a range or a comma list. Prints goals, mean ± standard error of the time to score (a cap
counts 300 s), median, falls, kicks, mean seconds in Stand, the capped seeds, and the edges whose
skills fell most (falls / times the edge was taken).
"""

from __future__ import annotations

import argparse
import collections
import json
from multiprocessing import Pool

import numpy as np

_ARGS = {}


def _one(seed):
    from skilldsl.tasks.score import _scoring, run_trial
    agent, world, factory, kicks = _scoring(_ARGS["agent"], False)
    vals = dict(factory.spec.values)
    vals.update(_ARGS["over"])
    r = run_trial(agent, world, factory, seed, kick_skills=kicks, behaviour_values=vals)
    return (seed, r.outcome, r.time_s, r.falls, r.kicks, r.time_in.get("Stand", 0.0),
            {k: v for k, v in r.edge_falls.items() if v}, dict(r.transitions))


def _init(args):
    _ARGS.update(args)


def seeds_of(text: str) -> list[int]:
    if "-" in text:
        a, b = (int(x) for x in text.split("-"))
        return list(range(a, b + 1))
    return [int(x) for x in text.split(",")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("overrides", help='thresholds as JSON, e.g. \'{"settle_s": 0.6}\'')
    ap.add_argument("seeds", help="0-39 or 3,7,11")
    ap.add_argument("--agent", default="library/agents/A0.agent")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    args = {"agent": a.agent, "over": json.loads(a.overrides)}
    from skilldsl.tasks.score import ScoreSetupError, _scoring
    try:
        _scoring(a.agent, False)              # a broken agent is reported here, not by every worker
    except ScoreSetupError as e:
        raise SystemExit(f"{a.agent}: {e}")
    with Pool(a.workers, initializer=_init, initargs=(args,)) as pool:
        rs = pool.map(_one, seeds_of(a.seeds), chunksize=1)
    t = np.array([r[2] for r in rs])
    goals = sum(r[1] == "goal" for r in rs)
    print(json.dumps(args["over"]), f"goals {goals}/{len(rs)} mean {t.mean():.1f} ± {t.std(ddof=1) / len(t) ** .5:.1f} "
          f"median {np.median(t):.1f} falls {sum(r[3] for r in rs)} kicks {sum(r[4] for r in rs)} "
          f"stand {np.mean([r[5] for r in rs]):.0f}s caps {[r[0] for r in rs if r[1] != 'goal']}")
    falls, taken = collections.Counter(), collections.Counter()
    for r in rs:
        falls.update(r[6])
        taken.update(r[7])
    print("   falls by edge:", ", ".join(f"{a}->{b} {f}/{taken[(a, b)]}" for (a, b), f in falls.most_common(8)))


if __name__ == "__main__":
    main()
