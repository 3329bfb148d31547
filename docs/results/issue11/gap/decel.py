"""A prototype hand-over (issue 11): after WalkFront_F, the behaviour's next choices are held to
WalkFront_S for DECEL seconds before any other skill (the fast walk coasts down in the slow one).
Patches the behaviour per trial; prints the mean time to score and the falls.

    python docs/results/issue11/gap/decel.py docs/results/issue11/gap/fa0.6/A5.agent 3000-3039 0.64
"""
import sys, json, collections, math
from multiprocessing import Pool
import numpy as np
AG = sys.argv[1]; lo, hi = map(int, sys.argv[2].split('-')); DECEL = float(sys.argv[3])
def one(seed):
    from skilldsl.tasks.score import _scoring, run_trial
    agent, world, factory, kicks = _scoring(AG, False)
    st = {'t_f': None}
    def fac(s, v=None):
        beh = factory(s, v); dec = beh.decide
        def decide(view):
            w = dec(view)
            if view.lying: return w
            if view.skill == 'WalkFront_F':
                st['t_f'] = view.time if w != 'WalkFront_F' else None
                if w not in ('WalkFront_F',) and DECEL > 0: return 'WalkFront_S'
            elif st['t_f'] is not None and view.skill == 'WalkFront_S' and view.time - st['t_f'] < DECEL and w not in ('WalkFront_F',):
                return 'WalkFront_S'
            else:
                if view.skill != 'WalkFront_S': st['t_f'] = None
            return w
        beh.decide = decide; return beh
    r = run_trial(agent, world, fac, seed, kick_skills=kicks)
    return seed, r.time_s, r.falls
with Pool(2) as p: res = p.map(one, range(lo, hi + 1))
t = np.array([r[1] for r in res])
print(f'{AG} decel {DECEL}: {t.mean():.1f} ({t.std(ddof=1)/len(t)**.5:.1f}) falls {sum(r[2] for r in res)}')
