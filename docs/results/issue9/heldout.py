"""Held-out re-evaluation of a skill on its task: the runs of `skilldsl evaluate --runs N --seed S`
(the same seeds, evaluation_seeds(S, runs): never used by `skilldsl optimize --seed S`'s search,
seed or final phases), with every run's figures, including the kick's lateral ball error.

    python docs/results/issue9/heldout.py library/skills/kick.skill Kick_L kick [--params P] [--runs 30] [--robot FILE.toml]

Prints one JSON object: mean, stderr, falls, and for kicks the ball's lateral displacement.
"""
import argparse
import json
import math

import numpy as np

from skilldsl.lang.paramfile import read_many
from skilldsl.optimize.harness import evaluation_seeds
from skilldsl.tasks import make_task


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("skillfile")
    ap.add_argument("skill")
    ap.add_argument("task")
    ap.add_argument("--params", action="append", default=[])
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--robot", help="a robot profile of your own (skilldsl optimize --robot)")
    a = ap.parse_args()
    values, _ = read_many(a.params) if a.params else ({}, [])
    task, diags = make_task(a.task, a.skillfile, a.skill, params=values,
                            **({"robot_file": a.robot} if a.robot else {}))
    if task is None:
        raise SystemExit("\n".join(map(str, diags)))
    sp = task.space()
    x = sp.mapping(sp.defaults)
    seeds = evaluation_seeds(a.seed, a.runs)
    ev = task.evaluate_many(x, seeds)
    f = np.array([e.fitness for e in ev])
    se = lambda v: float(np.std(v, ddof=1) / math.sqrt(len(v)))
    out = {"skill": a.skill, "task": a.task, "params": a.params, "runs": a.runs, "seed": a.seed, "robot": a.robot,
           "unit": task.unit, "mean": float(f.mean()), "stderr": se(f), "min": float(f.min()),
           "falls": sum(bool(e.info["fell"]) for e in ev), "per_run": [round(float(v), 4) for v in f]}
    if a.task in ("walk_front", "walk_back", "walk_side"):
        out["speed_mps"] = out["mean"] / task.seconds
        out["speed_mps_stderr"] = out["stderr"] / task.seconds
        out["veers_45deg"] = sum(abs(e.info["turn_deg"]) > 45 for e in ev)
        out["forward_m_mean"] = float(np.mean([e.info["forward_m"] for e in ev]))
    if a.task == "turn":
        out["displacement_m_mean"] = float(np.mean([math.hypot(e.info["forward_m"], e.info["lateral_m"]) for e in ev]))
    if a.task == "kick":
        dy = np.array([e.info.get("ball_dy", 0.0) for e in ev])
        out.update({"ball_lateral_m_mean": float(dy.mean()), "ball_lateral_m_stderr": se(dy),
                    "ball_lateral_m_mean_abs": float(np.abs(dy).mean()),
                    "ball_lateral_m_per_run": [round(float(v), 3) for v in dy]})
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
