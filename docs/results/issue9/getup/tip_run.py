"""GetUp_Back's tip (keyframes 2-3, symmetric) tuned by CMA-ES on the getup task, on a pool of
falls during side steps, where the library's tip leaves the robot on its left side (docs/skills.md,
"Get-ups from real falls"). The `getup` task's pool options are not on the command line, so this
script makes the task and calls the harness.

    python docs/results/issue9/getup/tip_run.py --out runs/getup-tip [--budget 9000] [--resume]
    python -m skilldsl.tasks.falls --seeds 100-129 --skills docs/results/issue9/getup/getup_tip.skill --params runs/getup-tip/best_params.toml
"""
import argparse
import sys

from skilldsl.optimize import optimize
from skilldsl.optimize.progress import default_progress
from skilldsl.tasks import make_task

SKILL_FILE = "docs/results/issue9/getup/getup_tip.skill"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--budget", type=int, default=9000)
    ap.add_argument("--popsize", type=int, default=12)
    ap.add_argument("--avg", type=int, default=30)
    ap.add_argument("--pool-seeds", default="1000-1199")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--resume", action="store_true")
    a = ap.parse_args()
    task, diags = make_task("getup", SKILL_FILE, "GetUp_Back", pool_seeds=a.pool_seeds, cases=("Side_L", "Side_R"))
    if task is None:
        sys.exit("\n".join(d.render() for d in diags))
    res = optimize(task, task.space(), algo="cma", budget=a.budget, popsize=a.popsize, avg=a.avg, seed=a.seed,
                   workers=a.workers, out=a.out, resume=a.resume, finalists=3, reeval_runs=100,
                   progress=default_progress("getup tip", False), command=" ".join(["python"] + sys.argv))
    print(res.summary["verdict"], res.summary["final"]["mean"], res.summary["final"].get("falls"))


if __name__ == "__main__":
    main()
