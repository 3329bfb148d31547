"""Where A5's Stands go, and which of them its next skill needs (issue 11).

Every Stand in agent A's time-to-score trials under some threshold overrides: the skill before
it, the skill after it, its length, the torso's motion at the decision that left it (angular
speed |omega| of the free joint, rad/s; horizontal speed; tilt), and whether the robot fell within
1.5 s of that decision. Prints the Stands per (before, after) pair with the fall rate of what
followed, and the fall rate of Stand -> WalkFront_S by |omega| at the decision.

    python docs/results/issue11/stands.py '{"settle_s": 0.3, "step_settle_s": 0.3}' 1000-1039 --out runs/stands-03.json
    python docs/results/issue11/stands.py '{}' 1000-1039 --out runs/stands-a5.json
    python docs/results/issue11/stands.py --table runs/stands-03.json        # the tables again, no simulation
"""

import argparse, json, math, collections
from multiprocessing import Pool
import numpy as np
_A = {}

def _one(seed):
    from skilldsl.tasks.score import _scoring, run_trial
    agent, world, factory, kicks = _scoring(_A["agent"], False)
    vals = dict(factory.spec.values); vals.update(_A["over"])
    rows = []; prev = {"skill": None}; win = []
    def fac(s, v=None):
        beh = factory(s, v); dec = beh.decide
        def decide(view):
            w = dec(view)
            d = world.data
            if view.skill == "Stand":
                win.append(float(np.linalg.norm(d.qvel[3:6])))
                if w != "Stand" and not view.lying:
                    q = d.qpos[3:7]
                    # torso z axis tilt from vertical
                    w0, x, y, z = q
                    zz = 1 - 2 * (x * x + y * y)
                    tilt = math.degrees(math.acos(max(-1, min(1, zz))))
                    rows.append(dict(seed=seed, t=view.time, prev=prev["skill"], next=w, stand=view.skill_time,
                                     ang=win[-1], angmax=max(win[-2:]), lin=float(np.linalg.norm(d.qvel[0:2])), tilt=tilt))
            else:
                if win: win.clear()
                prev["skill"] = view.skill
            return w
        beh.decide = decide; return beh
    r = run_trial(agent, world, fac, seed, kick_skills=kicks, behaviour_values=vals)
    fl = [f[0] for f in r.fall_log]
    for row in rows:
        row["fell"] = any(row["t"] <= ft <= row["t"] + 1.5 for ft in fl)
    return seed, r.time_s, r.falls, rows

def table(rows, trials):
    c = collections.defaultdict(lambda: [0, 0, 0.0])
    for x in rows:
        k = (x["prev"], x["next"]); c[k][0] += 1; c[k][1] += x["fell"]; c[k][2] += x["stand"]
    print(f"{len(rows)} Stands left by a decision, {sum(x['fell'] for x in rows)} followed by a fall within 1.5 s")
    for k, (n, f, s) in sorted(c.items(), key=lambda kv: -kv[1][0]):
        print(f"{str(k[0]):12s} -> {k[1]:12s} {n:5d} stands ({n/trials:.1f}/trial), mean {s/n:.2f} s, next fell {f:3d} ({100*f/n:.1f}%)")
    w = [x for x in rows if x["next"] == "WalkFront_S"]
    if w:
        v = np.array([x["ang"] for x in w]); f = np.array([x["fell"] for x in w])
        print("Stand -> WalkFront_S by the torso's angular speed at the decision (rad/s):")
        for lo_, hi_ in ((0, 0.3), (0.3, 0.5), (0.5, 0.75), (0.75, 1.0), (1.0, 99)):
            m = (v >= lo_) & (v < hi_)
            print(f"   {lo_:4.2f}-{hi_:5.2f}: {m.sum():4d} starts, fell {f[m].sum():3d} ({100 * f[m].mean() if m.sum() else 0:.1f}%)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("over", nargs="?", default="{}", help='threshold overrides as JSON, e.g. \'{"settle_s": 0.3}\'')
    ap.add_argument("seeds", nargs="?", default="1000-1039", help="a range, e.g. 1000-1039")
    ap.add_argument("--agent", default="library/agents/A5.agent")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", help="write every Stand's row here (JSON)")
    ap.add_argument("--table", metavar="JSON", help="print the tables of a saved --out file, no simulation")
    a = ap.parse_args()
    if a.table:
        d = json.load(open(a.table))
        table(d["rows"], d["trials"])
        return
    lo, hi = map(int, a.seeds.split("-"))
    _A.update(agent=a.agent, over=json.loads(a.over))
    with Pool(a.workers, initializer=_A.update, initargs=(dict(_A),)) as p:
        res = p.map(_one, range(lo, hi + 1))
    t = np.array([r[1] for r in res])
    print(f"{a.over}: {len(res)} trials {t.mean():.1f} ({t.std(ddof=1)/math.sqrt(len(t)):.1f}) s, falls {sum(r[2] for r in res)}")
    rows = [x for r in res for x in r[3]]
    if a.out:
        json.dump({"agent": a.agent, "over": json.loads(a.over), "seeds": a.seeds, "trials": len(res),
                   "times": [r[1] for r in res], "rows": rows}, open(a.out, "w"))
    table(rows, len(res))

if __name__ == "__main__":
    main()
