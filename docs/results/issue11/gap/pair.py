"""Paired by seed: each agent's time to score against a reference's, on the trials both ran (issue 11).

    python docs/results/issue11/gap/pair.py REF_SCORE SCORE [SCORE ...]

Each SCORE is a `skilldsl score` folder (trials.jsonl, or the trials.csv keep.py leaves) or a
folder of trials.jsonl written by steer.py. Prints the two means, the paired difference (this
minus the reference; negative: faster) with its standard error, and the falls on those trials.
"""

import csv
import json
import math
import sys
from pathlib import Path


def load(d):
    d = Path(d)
    if (d / "trials.jsonl").exists():
        rows = [json.loads(line) for line in (d / "trials.jsonl").read_text().splitlines() if line.strip()]
        return {int(r["seed"]): (float(r["time_s"]), int(r.get("falls", 0))) for r in rows}
    with open(d / "trials.csv", newline="") as fh:
        return {int(r["seed"]): (float(r["time_s"]), int(r.get("falls") or 0)) for r in csv.DictReader(fh)}


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    ref = load(argv[0])
    for d in argv[1:]:
        b = load(d)
        k = sorted(set(ref) & set(b))
        x, y = [ref[s][0] for s in k], [b[s][0] for s in k]
        dd = [q - p for p, q in zip(x, y)]
        m = lambda v: sum(v) / len(v)
        se = lambda v: math.sqrt(sum((t - m(v)) ** 2 for t in v) / (len(v) - 1) / len(v))
        print(f"{d}: {len(k)} trials, reference {m(x):.1f} ({se(x):.1f}) s, this {m(y):.1f} ({se(y):.1f}) s, "
              f"paired {m(dd):+.1f} ({se(dd):.1f}) s; falls {sum(ref[s][1] for s in k)} against {sum(b[s][1] for s in k)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
