"""How far a sidling walk steps sideways while it walks: from a settled Stand, WalkFront_S for 3
passes, then SKILL for N passes (entered at a pass's end, as the behaviour switches), measured in
the robot's frame at the start of SKILL's first pass (curve/rate.py's protocol and pose).

    python docs/results/issue11/sidle/rate.py --agent docs/results/issue11/sidle/A5sd.agent \
        [--skills WalkFront_S,WalkSidle_L,WalkSidle_R] [--passes 6] [--seeds 8] [--s-roll 2,4,6] [--out rate.json]

--s-roll compiles the sidles with these values of $s_roll (their other values as the agent gives
them). Prints per skill the mean yaw change, forward and sideways move, speeds and falls.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from skilldsl.files import atomic_write
from skilldsl.tasks.score import load_scoring

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "curve"))
from rate import one  # noqa: E402  (the curves' protocol)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agent", required=True)
    ap.add_argument("--skills", default="WalkFront_S,WalkSidle_L,WalkSidle_R")
    ap.add_argument("--passes", type=int, default=6)
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--s-roll", default="", help="comma-separated values of $s_roll (default: the agent's)")
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    agent, world, _, _ = load_scoring(a.agent)
    rows = []
    values = [float(c) for c in a.s_roll.split(",") if c.strip()] or [None]
    print(f"{'skill':12s} {'s_roll':>6s}  {'yaw deg':>13s} {'forward m':>9s} {'left m':>13s}  {'m/s':>5s} {'left m/s':>8s}  falls")
    for skill in a.skills.split(","):
        for c in (values if skill != "WalkFront_S" else [None]):
            node = agent.nodes[skill]
            skills = None
            if c is not None:
                skills = {skill: node.loaded.template.compile({**node.values(), "s_roll": c})}
            runs = [one(agent, world, skill, a.passes, seed, skills) for seed in range(a.seeds)]
            ok = [r for r in runs if r is not None]
            if not ok:
                print(f"{skill:12s} {c!s:>6s}  every run fell")
                continue
            T = np.array([r[0] for r in ok])
            dt = float(np.mean([r[1] for r in ok]))
            cv = node.values().get("s_roll") if c is None and skill != "WalkFront_S" else c
            row = {"skill": skill, "s_roll": cv, "passes": a.passes, "runs": a.seeds, "falls": a.seeds - len(ok),
                   "yaw_deg": round(float(T[:, 2].mean()), 2), "forward_m": round(float(T[:, 0].mean()), 3),
                   "left_m": round(float(T[:, 1].mean()), 3), "left_sd": round(float(T[:, 1].std()), 3),
                   "seconds": round(dt, 3)}
            rows.append(row)
            print(f"{skill:12s} {'-' if cv is None else format(cv, 'g'):>6s}  {row['yaw_deg']:+6.1f}       "
                  f" {row['forward_m']:+9.3f} {row['left_m']:+7.3f} ({row['left_sd']:.3f})  {row['forward_m'] / dt:5.3f}"
                  f" {row['left_m'] / dt:+8.3f}  {row['falls']}/{a.seeds}")
    if a.out:
        atomic_write(a.out, json.dumps({"command": "python docs/results/issue11/sidle/rate.py " + " ".join(argv or sys.argv[1:]),
                                        "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
