"""Issue 9: Figure 3(a)'s answers re-measured on the clear start. The algorithms searched on
walk_front as it was before 512607f (the robot facing the opponent's goal, whose net stopped
every walk that kept within the goal's width 9.5 m on); here each repetition's answer
(best_params.toml of docs/results/issue9/fig3-5ms/ALGO/repN) is re-evaluated on the task as it is
now, over the held-out runs of `skilldsl evaluate --runs 30 --seed 7`.

    python docs/results/issue9/fig3_clear.py      # writes fig3-5ms/clear_start.json and clear_start.png

Per algorithm: the mean of its repetitions' means and the standard error across repetitions
(as compare-algorithms reports them), beside the figures compare-algorithms recorded.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skilldsl.lang.paramfile import read_many  # noqa: E402
from skilldsl.optimize.harness import evaluation_seeds  # noqa: E402
from skilldsl.resources import library_path  # noqa: E402
from skilldsl.tasks import make_task  # noqa: E402

HERE = Path(__file__).resolve().parent / "fig3-5ms"
RUNS, SEED = 30, 7


def main() -> None:
    old = json.loads((HERE / "results.json").read_text())
    seeds = evaluation_seeds(SEED, RUNS)
    out = {"command": "python docs/results/issue9/fig3_clear.py", "runs": RUNS, "seed": SEED,
           "task": "walk_front", "start_at": None, "algorithms": []}
    for a in old["algorithms"]:
        per_rep, falls = [], 0
        for rep in range(a["reps"]):
            p = HERE / a["algo"] / f"rep{rep}" / "best_params.toml"
            values, _ = read_many([str(p)])
            task, diags = make_task("walk_front", str(library_path("skills", "walk.skill")), "WalkFront_S",
                                    params=values)
            if task is None:
                raise SystemExit("\n".join(map(str, diags)))
            out["start_at"] = list(task.start_at)
            sp = task.space()
            ev = task.evaluate_many(sp.mapping(sp.defaults), seeds)
            f = np.array([e.fitness for e in ev])
            per_rep.append(float(f.mean()))
            falls += sum(bool(e.info["fell"]) for e in ev)
        se = float(np.std(per_rep, ddof=1) / math.sqrt(len(per_rep))) if len(per_rep) > 1 else float("nan")
        out["algorithms"].append({"algo": a["algo"], "reps": a["reps"], "mean": float(np.mean(per_rep)), "stderr": se,
                                  "per_rep": per_rep, "falls": falls, "runs": RUNS * a["reps"],
                                  "before": {"mean": a["mean"], "stderr": a["stderr"], "per_rep": a["per_rep"],
                                             "falls": a["falls"], "runs": a["runs"]}})
        print(f"{a['algo']:4s} {np.mean(per_rep):6.2f} ({se:.2f}) m, {falls} of {RUNS * a['reps']} fell;"
              f" recorded on the goal-facing start {a['mean']:.2f} ({a['stderr']:.2f}) m")
    tmp = HERE / "clear_start.json.tmp"
    tmp.write_text(json.dumps(out, indent=1) + "\n")
    os.replace(tmp, HERE / "clear_start.json")

    algos = [a["algo"].upper() for a in out["algorithms"]]
    xs = np.arange(len(algos))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.bar(xs - 0.2, [a["before"]["mean"] for a in out["algorithms"]], 0.4,
           yerr=[a["before"]["stderr"] for a in out["algorithms"]], capsize=4, color="0.7",
           label="as recorded (facing the goal; 10 runs a repetition)")
    ax.bar(xs + 0.2, [a["mean"] for a in out["algorithms"]], 0.4, yerr=[a["stderr"] for a in out["algorithms"]],
           capsize=4, color="tab:blue", label=f"clear start ({RUNS} held-out runs a repetition)")
    ax.axhline(9.5, color="tab:red", lw=0.8, ls="--")
    ax.text(len(algos) - 0.5, 9.6, "goal net, facing the goal", color="tab:red", ha="right", fontsize=8)
    ax.set_xticks(xs, algos)
    ax.set_ylabel("m forward in 15 s (mean of 3 repetitions)")
    ax.set_title("Figure 3(a), 15,000 simulations: the answers re-measured on the clear start")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    tmp = HERE / "clear_start.png.tmp"
    fig.savefig(tmp, dpi=110, format="png")
    os.replace(tmp, HERE / "clear_start.png")


if __name__ == "__main__":
    main()
