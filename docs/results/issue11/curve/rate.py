"""How much a curving walk turns while it walks: from a settled Stand, WalkFront_S for 3 passes,
then SKILL for N passes (entered at a pass's end, as the behaviour switches), measured from the
start of SKILL's first pass to the end of its last, in the robot's frame at the start.

    python docs/results/issue11/curve/rate.py --agent A.agent [--skills WalkFront_S,WalkCurve_L,WalkCurve_R]
        [--passes 6] [--seeds 8] [--c-yaw 3,5,10] [--out rate.json]
    python docs/results/issue11/curve/rate.py --agent docs/results/issue11/sidle/A5sd.agent \
        --skills WalkFront_S,WalkSidle_L,WalkSidle_R --param s_roll --values 4,6,8

--c-yaw compiles the agent's curves with these values of $c_yaw (its other values as the agent
gives them); without it the agent's own. --param NAME --values ... does the same for another
PARAM of the skills (the sidles' $s_roll). Prints per skill (and value) the mean (sd) yaw change,
forward and sideways move (with its sd), the speeds and the falls (a run that fell is left out of
the means).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from skilldsl.files import atomic_write
from skilldsl.runtime.machine import SkillMachine
from skilldsl.tasks.score import load_scoring

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "issue10"))
from quanta import _pose, _rel  # noqa: E402  (the same pose and frame as the quanta of the other skills)

SETTLE_S, STRAIGHT, PASS_S = 1.5, 3, 0.32


def one(agent, world, skill, passes, seed, skills=None):
    world.reset(seed, x=0.0, y=0.0, yaw=0.0)
    world.place_ball((6.0, 5.0))                  # out of the way
    m = SkillMachine(agent, world, seed=seed, limit_s=30, skills=skills)
    st = {"walk": 0, "n": 0, "start": None, "end": None, "t0": 0.0, "t1": 0.0}

    def decide(v):
        if v.time < SETTLE_S:
            return "Stand"
        if st["end"] is not None:
            return "WalkFront_S"
        if st["start"] is None:
            if v.skill == "WalkFront_S":
                st["walk"] += 1
                if st["walk"] >= STRAIGHT:
                    st["start"], st["t0"] = _pose(world), v.time
                    return skill
            return "WalkFront_S"
        if v.skill == skill:
            st["n"] += 1
            if st["n"] >= passes:
                st["end"], st["t1"] = _pose(world), v.time
                return "WalkFront_S"
        return skill

    tr = m.run(decide, until_s=SETTLE_S + PASS_S * (STRAIGHT + passes + 3))
    if st["end"] is None or tr.falls:
        return None
    return _rel(st["start"], st["end"]), st["t1"] - st["t0"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agent", required=True)
    ap.add_argument("--skills", default="WalkFront_S,WalkCurve_L,WalkCurve_R")
    ap.add_argument("--passes", type=int, default=6)
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--c-yaw", default="", help="comma-separated values of $c_yaw for the curves (default: the agent's)")
    ap.add_argument("--param", default="c_yaw", help="the PARAM that --values sets (default c_yaw)")
    ap.add_argument("--values", default="", help="comma-separated values of --param (as --c-yaw does for c_yaw)")
    ap.add_argument("--out", help="write the rows as JSON here")
    a = ap.parse_args(argv)
    agent, world, _, _ = load_scoring(a.agent)
    rows = []
    name = a.param
    c_values = [float(c) for c in (a.values or a.c_yaw).split(",") if c.strip()] or [None]
    print(f"{'skill':12s} {name:>6s}  {'yaw deg':>13s} {'forward m':>9s} {'left m':>15s}  {'m/s':>5s} {'deg/s':>6s}  falls")
    for skill in a.skills.split(","):
        for c in (c_values if skill != "WalkFront_S" else [None]):
            skills, node = None, agent.nodes[skill]
            if c is not None:
                skills = {skill: node.loaded.template.compile({**node.values(), name: c})}
            runs = [one(agent, world, skill, a.passes, seed, skills) for seed in range(a.seeds)]
            ok = [r for r in runs if r is not None]
            T = np.array([r[0] for r in ok])
            dt = float(np.mean([r[1] for r in ok]))
            cy = node.values().get(name) if c is None and skill != "WalkFront_S" else c
            row = {"skill": skill, name: cy, "passes": a.passes, "runs": a.seeds, "falls": a.seeds - len(ok),
                   "yaw_deg": round(float(T[:, 2].mean()), 2), "yaw_sd": round(float(T[:, 2].std()), 2),
                   "forward_m": round(float(T[:, 0].mean()), 3), "left_m": round(float(T[:, 1].mean()), 3),
                   "left_sd": round(float(T[:, 1].std()), 3), "seconds": round(dt, 3)}
            rows.append(row)
            print(f"{skill:12s} {'-' if cy is None else format(cy, 'g'):>6s}  {row['yaw_deg']:+6.1f} ({row['yaw_sd']:4.1f})"
                  f" {row['forward_m']:+9.3f} {row['left_m']:+7.3f} ({row['left_sd']:.3f})  {row['forward_m'] / dt:5.3f}"
                  f" {row['yaw_deg'] / dt:+6.1f}  {row['falls']}/{a.seeds}")
    if a.out:
        atomic_write(a.out, json.dumps({"command": "python docs/results/issue11/curve/rate.py " + " ".join(argv or sys.argv[1:]),
                                        "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
