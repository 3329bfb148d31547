"""Agent A with a 'stand until still' rule laid over its behaviour (issue 11): a Stand that the
behaviour would leave lasts on while the torso's angular speed is above THR rad/s, up to CAP s
in the Stand (--thr 0, the default: the behaviour as it is). Threshold overrides as JSON.

    python docs/results/issue11/still.py '{}' 1000-1039
    python docs/results/issue11/still.py '{"settle_s": 0.3, "step_settle_s": 0.3}' 1000-1039 --thr 0.5
"""
import argparse, json, math
from multiprocessing import Pool
import numpy as np
_A = {}

def _one(seed):
    from skilldsl.tasks.score import _scoring, run_trial
    agent, world, factory, kicks = _scoring(_A["agent"], False)
    vals = dict(factory.spec.values); vals.update(_A["over"])
    thr, cap = _A["thr"], _A["cap"]
    def fac(s, v=None):
        beh = factory(s, v)
        dec = beh.decide
        def decide(view):
            w = dec(view)
            if thr > 0 and view.skill == "Stand" and w != "Stand" and not view.lying and view.skill_time < cap:
                if float(np.linalg.norm(world.data.qvel[3:6])) > thr:
                    return "Stand"
            return w
        beh.decide = decide
        return beh
    r = run_trial(agent, world, fac, seed, kick_skills=kicks, behaviour_values=vals)
    return seed, r.time_s, r.falls, r.time_in.get("Stand", 0.0), r.outcome

def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("over"); ap.add_argument("seeds"); ap.add_argument("--agent", default="library/agents/A5.agent")
    ap.add_argument("--thr", type=float, default=0.0); ap.add_argument("--cap", type=float, default=2.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", help="write (seed, time, falls, Stand s, outcome) per trial here (JSON)")
    a = ap.parse_args()
    lo, hi = map(int, a.seeds.split("-"))
    _A.update(agent=a.agent, over=json.loads(a.over), thr=a.thr, cap=a.cap)
    with Pool(a.workers, initializer=_A.update, initargs=(dict(_A),)) as p:
        res = p.map(_one, range(lo, hi + 1))
    t = np.array([r[1] for r in res])
    print(f"{a.over} thr {a.thr} cap {a.cap}: {len(res)} trials {t.mean():.1f} ({t.std(ddof=1)/math.sqrt(len(t)):.1f}) s, "
          f"median {np.median(t):.1f}, goals {sum(r[4]=='goal' for r in res)}, falls {sum(r[2] for r in res)}, "
          f"Stand {np.mean([r[3] for r in res]):.1f} s a trial")
    if a.out:
        json.dump([list(r) for r in res], open(a.out, "w"))

if __name__ == "__main__":
    main()
