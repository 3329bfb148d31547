"""The kick's ball over time (what limits the kick): plans [("Stand", 1), (kick, t)] for t on a
0.04 s grid (one seed, the kick task's ball), the ball's displacement at each t, its peak speed,
the distance at the task's 4 s against 12 s (is the ball still rolling when the task stops?).

    python docs/results/issue9/kick_ball.py library/skills/kick.skill Kick_L [--seed 100]
"""
import argparse
import json

import numpy as np

from skilldsl.runtime import run_plan
from skilldsl.sim import Simulator
from skilldsl.sim.load import compile_file, library_skills
from skilldsl.tasks.skills import Kick

ap = argparse.ArgumentParser()
ap.add_argument("skillfile")
ap.add_argument("skill")
ap.add_argument("--seed", type=int, default=100)
a = ap.parse_args()
sim = Simulator()
sk = library_skills()
sk.update(compile_file(a.skillfile)[0])
ball = Kick.ball_for(a.skill)
ts = np.round(np.arange(0.04, 4.0001, 0.04), 2)
xs = []
for t in ts:
    r = run_plan(sim, sk, [("Stand", 1.0), (a.skill, float(t))], a.seed, recover=False, ball=ball)
    xs.append(r.ball_displacement.tolist())
xs = np.array(xs)
v = np.linalg.norm(np.diff(xs, axis=0), axis=1) / 0.04
r12 = run_plan(sim, sk, [("Stand", 1.0), (a.skill, 12.0)], a.seed, recover=False, ball=ball)
k = int(np.argmax(v))
print(json.dumps({"skill": a.skill, "seed": a.seed, "skill_seconds": sk[a.skill].duration,
                  "ball_peak_speed_mps": float(v[k]), "at_s": float(ts[k + 1]),
                  "ball_at_4s_m": xs[-1].tolist(), "ball_at_12s_m": r12.ball_displacement.tolist(),
                  "speed_at_4s_mps": float(v[-1]),
                  "rolling_decel_mps2": float((v[min(k + 5, len(v) - 1)] - v[-1]) / max(ts[-1] - ts[min(k + 6, len(ts) - 1)], 1e-9)), "kicker_fell": bool(r12.fell)}, indent=1))
