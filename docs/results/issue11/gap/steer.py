"""A prototype dribble that steers by the ball's side (issue 11): while dribbling, the curve is
chosen on the heading error plus K degrees per metre of the ball's offset from the robot's centre
line (a ball to the right curves right), instead of the heading error alone (drive.py's
dribble_curve_deg rule). Patches one behaviour object per trial; the library is not changed.

    python docs/results/issue11/gap/steer.py library/agents/A5.agent 3000-3199 200 1 runs/gap-steer/steer-200

Arguments: agent, seeds LO-HI, K (deg/m; 0 is the library's rule exactly), a factor on
dribble_lateral (1: A5's), and a folder for trials.jsonl (seed, time_s, falls) for pair.py.
"""
import sys, json, math
from multiprocessing import Pool
import numpy as np
AG = sys.argv[1]; lo, hi = map(int, sys.argv[2].split('-')); K = float(sys.argv[3]); LATX = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
OUT = sys.argv[5] if len(sys.argv) > 5 else None
def one(seed):
    from skilldsl.behaviours import drive
    from skilldsl.tasks.score import _scoring, run_trial
    orig_curve = drive.DriveBallToGoal._curve
    def fac0(beh):
        pos = beh._position
        def _position(view, p, b, u, lat):
            beh._steer_fby = beh._rel(p, *b)[1]
            return pos(view, p, b, u, lat)
        beh._position = _position
        def _curve(off, limit):
            if limit == beh.p['dribble_curve_deg']:
                off = off + K * beh._steer_fby
            return orig_curve(beh, off, limit)
        beh._curve = _curve
        if LATX != 1.0:
            beh.p = dict(beh.p); beh.p['dribble_lateral'] *= LATX
        return beh
    agent, world, factory, kicks = _scoring(AG, False)
    r = run_trial(agent, world, lambda s, v=None: fac0(factory(s, v)), seed, kick_skills=kicks)
    return dict(seed=seed, time_s=r.time_s, falls=r.falls)
with Pool(2) as p: res = p.map(one, range(lo, hi + 1))
t = np.array([r['time_s'] for r in res])
print(f'K {K} latx {LATX}: {t.mean():.1f} ({t.std(ddof=1)/len(t)**.5:.1f}) falls {sum(r["falls"] for r in res)}')
if OUT:
    import os; os.makedirs(OUT, exist_ok=True)
    open(OUT + '/trials.jsonl', 'w').write(''.join(json.dumps(r) + '\n' for r in res))
