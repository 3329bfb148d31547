"""The smallest move of each A0 skill in closed loop: from a settled Stand, n passes of the skill,
then Stand again until the robot is still. A behaviour can switch a LOOP skill only at the end of
a pass, so these are the steps its thresholds must be set against (docs/behaviours.md).

    python docs/results/issue10/quanta.py [--seeds 8] [--skills Side_L,Side_R] [--agent A.agent]
                                          [--out docs/results/issue10/quanta.json]

Prints, per skill and pass count, the mean (sd) of the whole move (robot frame at the start:
forward, left, yaw) and of the coast (the part that happens after the last pass, in the Stand).
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from skilldsl.files import atomic_write
from skilldsl.resources import library_path
from skilldsl.runtime.machine import SkillMachine
from skilldsl.tasks.score import load_scoring

SKILLS = "Turn_L,Turn_R,Side_L,Side_R,WalkFront_S"
SETTLE_S, AFTER_S = 1.5, 1.5


def _pose(world):
    p, yaw = world.torso_pose()
    return np.array([p[0], p[1], yaw])


def _rel(a, b):
    """b in a's frame: forward, left (m), yaw change (deg)."""
    c, s = math.cos(math.radians(a[2])), math.sin(math.radians(a[2]))
    dx, dy = b[0] - a[0], b[1] - a[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, (b[2] - a[2] + 180) % 360 - 180])


def one(agent, world, skill, passes, seed):
    world.reset(seed, x=0.0, y=0.0, yaw=0.0)
    world.place_ball((6.0, 5.0))                  # out of the way
    m = SkillMachine(agent, world, seed=seed, limit_s=20)
    st = {"n": 0, "start": None, "end": None, "t_end": None}

    def decide(v):
        if v.time < SETTLE_S:
            return "Stand"
        if st["start"] is None and v.skill == "Stand":
            st["start"] = _pose(world)
            return skill
        if v.skill == skill:
            st["n"] += 1
            if st["n"] >= passes:
                st["end"], st["t_end"] = _pose(world), v.time
                return "Stand"
            return skill
        return "Stand"

    trace = m.run(decide, until_s=SETTLE_S + 0.4 * passes + AFTER_S + 0.5)
    fin = _pose(world)
    if st["end"] is None:
        return None, bool(trace.falls)
    return (_rel(st["start"], fin), _rel(st["end"], fin)), bool(trace.falls)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--passes", default="1,2,3")
    ap.add_argument("--skills", default=SKILLS, help=f"comma-separated (default {SKILLS})")
    ap.add_argument("--out", help="write the table as JSON here")
    ap.add_argument("--agent", help="the agent whose skills are measured (default: the library's A0)")
    a = ap.parse_args(argv)
    agent, world, _, _ = load_scoring(a.agent or str(library_path("agents", "A0.agent")))
    rows = []
    print(f"{'skill':12s} {'passes':>6s}  {'forward m':>14s} {'left m':>14s} {'yaw deg':>12s}   coast: {'fwd':>6s} {'left':>6s} {'yaw':>6s}  falls")
    for skill in a.skills.split(","):
        for n in (int(x) for x in a.passes.split(",")):
            tot, coast, falls = [], [], 0
            for seed in range(a.seeds):
                r, fell = one(agent, world, skill, n, seed)
                falls += fell
                if r is not None and not fell:
                    tot.append(r[0])
                    coast.append(r[1])
            T, C = np.array(tot), np.array(coast)
            row = {"skill": skill, "passes": n, "runs": a.seeds, "falls": falls,
                   "move_mean": T.mean(0).round(3).tolist(), "move_sd": T.std(0).round(3).tolist(),
                   "coast_mean": C.mean(0).round(3).tolist()}
            rows.append(row)
            mm, sd, cm = row["move_mean"], row["move_sd"], row["coast_mean"]
            print(f"{skill:12s} {n:6d}  {mm[0]:+7.3f} ({sd[0]:.3f}) {mm[1]:+7.3f} ({sd[1]:.3f}) {mm[2]:+6.1f} ({sd[2]:4.1f})"
                  f"          {cm[0]:+6.3f} {cm[1]:+6.3f} {cm[2]:+6.1f}  {falls}/{a.seeds}")
    if a.out:
        atomic_write(a.out, json.dumps({"command": "python docs/results/issue10/quanta.py " + " ".join(argv or []),
                                        "rows": rows}, indent=1))


if __name__ == "__main__":
    import sys
    main(sys.argv[1:])
