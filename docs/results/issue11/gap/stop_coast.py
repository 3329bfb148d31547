"""The coast after WalkStop variants: yaw and sideways drift in the Stand after n passes of A5's
walk, for values of stop_sq.skill's parameters (issue 11).

    python docs/results/issue11/gap/stop_coast.py '{"base": {}, "ly-4": {"sq_lyaw": -4}}' [--seeds 12] [--passes 1,3,6]

stop_sq.skill (in gap/sq4/) is library/skills/stop.skill with four more PARAMs, all 0 by
default (so "base" is the library's stop): each hip's yaw-pitch (`$sq_lyaw`, `$sq_ryaw`), a
left-minus-right hip pitch (`$sq_dhip`) and a roll difference (`$sq_droll`). Each variant's
values go into a copy of gap/sq4 under runs/gap-stop/NAME/ (the folder is never written). Per
variant and pass count: the mean (sd) of the coast's yaw (degrees, + left) and of its sideways
drift (m, + left) over the seeds, and the falls (docs/results/issue10/quanta.py's measure).
"""

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "issue10"))
import quanta  # noqa: E402

from skilldsl.tasks.score import load_scoring  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("variants", help='JSON: name -> {parameter: value}')
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--passes", default="1,3,6")
    a = ap.parse_args(argv)
    for name, vals in json.loads(a.variants).items():
        d = Path("runs/gap-stop") / name
        if d.exists():
            shutil.rmtree(d)
        shutil.copytree(HERE / "sq4", d)
        (d / "stop.toml").write_text("[params]\n" + "".join(f"{k} = {float(v)!r}\n" for k, v in vals.items()))
        agent, world, _, _ = load_scoring(str(d / "A5q.agent"))
        out = []
        for n in map(int, a.passes.split(",")):
            ys, ls, falls = [], [], 0
            for s in range(a.seeds):
                r, fell = quanta.one(agent, world, "WalkFront_S", n, s)
                falls += fell
                if r is not None and not fell:
                    ys.append(r[1][2])
                    ls.append(r[1][1])
            out.append(f"{n} passes: yaw {np.mean(ys):+5.1f} ({np.std(ys):3.1f}) side {np.mean(ls):+.3f} m, {falls} fell")
        print(f"{name:12s} " + " | ".join(out), flush=True)


if __name__ == "__main__":
    main()
