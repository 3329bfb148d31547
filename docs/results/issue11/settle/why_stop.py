"""Why the forward walks stop (issue 11): for each decision that leaves a forward walk, the
behaviour's wish (before _settle), its state before and after that decision, and the skill (and
state) the Stand after the stop led to. Counts per trial.

    python docs/results/issue11/settle/why_stop.py docs/results/issue11/curve/a5cp/A5cp.agent '{}' 3000-3039
"""
import json, sys, collections
from multiprocessing import Pool
_A = {}
WALKS = {"WalkFront_S", "WalkFront_F", "WalkCurve_L", "WalkCurve_R"}
def _one(seed):
    from skilldsl.tasks.score import _scoring, run_trial
    agent, world, factory, kicks = _scoring(_A["agent"], False)
    vals = dict(factory.spec.values); vals.update(_A["over"])
    rows = []; cur = {}
    def fac(s, v=None):
        beh = factory(s, v); rule = beh._rule; settle = beh._settle
        def decide_on(view, p):
            beh.percept = p
            before = beh.state
            want = rule(view, p)
            w = settle(view, want)
            if view.skill in WALKS and w not in WALKS:
                cur.clear(); cur.update(seed=seed, t=view.time, walk=view.skill, want=want, state=before + ">" + beh.state, after=None)
                rows.append(cur.copy()); cur["i"] = len(rows) - 1
            elif view.skill == "Stand" and "i" in cur and rows[cur["i"]]["after"] is None and w != "Stand":
                rows[cur["i"]]["after"] = w + ":" + beh.state
            return w
        beh.decide_on = decide_on; return beh
    r = run_trial(agent, world, fac, seed, kick_skills=kicks, behaviour_values=vals)
    return rows
if __name__ == "__main__":
    agent, over, lo, hi = sys.argv[1], json.loads(sys.argv[2]), *map(int, sys.argv[3].split("-"))
    _A.update(agent=agent, over=over)
    with Pool(2, initializer=_A.update, initargs=(dict(_A),)) as p:
        rows = [x for r in p.map(_one, range(lo, hi + 1)) for x in r]
    n = hi - lo + 1
    c = collections.Counter((x["want"], x["state"], x["after"]) for x in rows)
    print(f"{len(rows)} walk exits in {n} trials")
    by = collections.Counter(x["want"] for x in rows)
    print("by wish: " + ", ".join(f"{k} {v/n:.2f}" for k, v in by.most_common()))
    again = sum(1 for x in rows if x["after"] and x["after"].split(":")[0] in WALKS)
    print(f"the Stand after the stop led to a forward walk again: {again/n:.2f}/trial")
    for k, v in c.most_common(30):
        print(f"{v/n:5.2f}/trial  want {k[0]:12s} state {k[1]:18s} then {k[2]}")
