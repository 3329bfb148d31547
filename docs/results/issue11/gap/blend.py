"""WalkFront_F blended towards the 1.041 m/s walk of Table 1 (issue 11): writes gap/faA/ for each
A, the library's A5 with walk_front_f.toml = (1 - A) x the library's WalkFront_F + A x the
15,000-simulation walk (docs/results/issue15/bench-paper-clear/best_params.toml), parameter by
parameter. Refuses to write over a folder that exists.

    python docs/results/issue11/gap/blend.py 0.6 0.7 0.8 --out runs/gap-blend
    skilldsl evaluate library/skills/walk.skill --skill WalkFront_S --task walk_front --params runs/gap-blend/fa0.6/walk_front_f.toml --runs 10 --seed 7
    skilldsl score runs/gap-blend/fa0.6/A5.agent --runs 100 --seed 3000 --workers 2 --out runs/gap-blend/score-fa0.6
"""

import argparse
import shutil
import sys
import tomllib
from pathlib import Path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("alpha", nargs="+", type=float)
    ap.add_argument("--out", default="runs/gap-blend")
    a = ap.parse_args(argv)
    F = tomllib.loads(Path("library/agents/walk_front_f.toml").read_text())["params"]
    X = tomllib.loads(Path("docs/results/issue15/bench-paper-clear/best_params.toml").read_text())["params"]
    for al in a.alpha:
        d = Path(a.out) / f"fa{al:g}"
        if d.exists():
            print(f"{d} exists: not written", file=sys.stderr)
            return 2
        d.mkdir(parents=True)
        for f in ("walk_front_s.toml", "walk_back_f.toml"):
            shutil.copy(f"library/agents/{f}", d)
        shutil.copy("library/behaviours/drive_ball_to_goal_a5.toml", d)
        txt = Path("library/agents/A5.agent").read_text()
        txt = txt.replace('"../behaviours/drive_ball_to_goal_a5.toml"', '"drive_ball_to_goal_a5.toml"')
        (d / "A5.agent").write_text(txt.replace("AGENT A5\n", f"AGENT A5fa{str(al).replace('.', '')}\n"))
        (d / "walk_front_f.toml").write_text("[params]\n" + "".join(f"{k} = {(1 - al) * F[k] + al * X[k]}\n" for k in F))
        print(f"written {d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
