"""When a dribble ends: which of its conditions failed, and what the robot did next (issue 11).

    python docs/results/issue11/gap/dribble_ends.py library/agents/A5.agent 3000-3039

A dribble goes on while the ball is ahead (0 < x <= 1.5 dribble_dist), within 1.5
dribble_lateral of the robot's centre line ("lat"), and heading and robot-ball line within 1.5
dribble_heading_deg of the kick direction ("head", "line"; drive.py). For each dribble that
ended, the conditions that failed, then the state and skill the behaviour chose, per trial.
"""
import sys, collections, math
from multiprocessing import Pool
AG = sys.argv[1]; lo, hi = map(int, sys.argv[2].split('-'))
def one(seed):
    from skilldsl.tasks.score import _scoring, run_trial
    from skilldsl.behaviours.drive import AIM, _wrap
    agent, world, factory, kicks = _scoring(AG, False)
    log = []
    def fac(s, v=None):
        beh = factory(s, v); dec = beh.decide
        def decide(view):
            was = beh.state
            w = dec(view)
            if was == 'dribble' and beh.state != 'dribble' and not view.lying:
                p, P = beh.percept, beh.p
                if p.ball is not None:
                    bx, by = p.ball
                    fbx, fby = beh._rel(p, bx, by)
                    ux, uy = AIM[0] - bx, AIM[1] - by; nn = math.hypot(ux, uy); ux, uy = ux/nn, uy/nn
                    e_u = _wrap(math.degrees(math.atan2(uy, ux)) - p.yaw_deg)
                    line = _wrap(math.degrees(math.atan2(by - p.y, bx - p.x)) - math.degrees(math.atan2(uy, ux)))
                    k = 1.5
                    why = []
                    if not fbx > 0: why.append('behind')
                    if fbx > P['dribble_dist'] * k: why.append('far')
                    if abs(fby) > P['dribble_lateral'] * k: why.append('lat')
                    if abs(e_u) > P['dribble_heading_deg'] * k: why.append('head')
                    if abs(line) > P['dribble_heading_deg'] * k: why.append('line')
                    log.append(('+'.join(why) or 'other', beh.state, w))
            return w
        beh.decide = decide; return beh
    r = run_trial(agent, world, fac, seed, kick_skills=kicks)
    return seed, r.time_s, log
with Pool(2) as p: res = p.map(one, range(lo, hi + 1))
n = len(res); C = collections.Counter(x for r in res for x in r[2])
print('dribble ends a trial:', sum(C.values()) / n)
W = collections.Counter(x[0] for r in res for x in r[2])
for k, c in W.most_common(): print(f'  {k:14s} {c/n:.2f}')
for k, c in C.most_common(25): print(f'  {k[0]:14s} -> {k[1]:9s} {k[2]:12s} {c/n:.2f}')
