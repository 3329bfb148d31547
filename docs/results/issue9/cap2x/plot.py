"""Issue 9: the skills re-optimised with the servo's speed cap doubled, beside the same runs on
the league's cap. Reads the kept small files of each run folder (curve.csv) and of its held-out
re-evaluation, and draws one panel per skill: the population's mean fitness per generation and
the held-out answer (mean and standard error over 30 runs).

    python docs/results/issue9/cap2x/plot.py            # writes docs/results/issue9/cap2x/cap2x.png

The run folders are those docs/results.md lists under "Re-optimised under a doubled speed cap".
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
ISSUE9 = HERE.parent

# skill: (unit, 1x run folder, its held-out file, 2x run folder, its held-out file); the
# league-cap WalkFront is the paper benchmark's run on the clear start (the same command otherwise)
PANELS = {
    "WalkFront_S (walk_front)": ("m in 15 s", ISSUE9.parent / "issue15/bench-paper-clear",
                                 ISSUE9.parent / "issue15/bench-paper-clear/heldout.txt",
                                 HERE / "walkfront", HERE / "walkfront/heldout.txt"),
    "Kick_L (kick, from the installed kick)": ("m", HERE / "kick-1x", HERE / "kick-1x/heldout.json",
                                               HERE / "kick-2x", HERE / "kick-2x/heldout.json"),
}

_EVAL_HEAD = re.compile(r"([-\d.]+) ± ([-\d.]+) \S+ over (\d+) runs.*fell in (\d+) of")


def heldout(path: Path) -> tuple[float, float, int, int]:
    """(mean, standard error, runs, falls) from a held-out file: `skilldsl evaluate`'s text or
    heldout.py's JSON."""
    text = path.read_text()
    if path.suffix == ".json":
        d = json.loads(text)
        return d["mean"], d["stderr"], d["runs"], d["falls"]
    m = _EVAL_HEAD.search(text.splitlines()[0])
    if m is None:
        raise SystemExit(f"{path}: first line is not `skilldsl evaluate`'s summary")
    return float(m[1]), float(m[2]), int(m[3]), int(m[4])


def curve(folder: Path) -> tuple[list[int], list[float]]:
    with open(folder / "curve.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return [int(r["evaluations"]) for r in rows], [float(r["mean"]) for r in rows]


def main() -> None:
    fig, axes = plt.subplots(1, len(PANELS), figsize=(5 * len(PANELS), 4.2))
    for ax, (title, (unit, f1, h1, f2, h2)) in zip(axes, PANELS.items()):
        for label, folder, held, colour in (("league cap 6.14 rad/s", f1, h1, "tab:blue"),
                                            ("cap doubled, 12.28 rad/s", f2, h2, "tab:red")):
            if not (folder / "curve.csv").exists() or not held.exists():
                continue
            x, y = curve(folder)
            mean, se, runs, falls = heldout(held)
            ax.plot(x, y, color=colour, lw=1.5, label=f"{label}: population mean")
            ax.errorbar([x[-1] * 1.04], [mean], yerr=[se], fmt="o", color=colour, capsize=4,
                        label=f"held out {mean:.2f} ({se:.2f}), {falls}/{runs} fell")
        ax.set_title(title)
        ax.set_xlabel("simulations")
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=8, loc="upper left")
    fig.suptitle("CMA-ES 15,000 simulations (50 × 30 × 10), seed 0: the league's speed cap against a doubled one")
    fig.tight_layout()
    out = HERE / "cap2x.png"
    tmp = out.with_suffix(".png.tmp")
    fig.savefig(tmp, dpi=110, format="png")
    tmp.replace(out)
    print(out.relative_to(Path.cwd()) if out.is_relative_to(Path.cwd()) else out)


if __name__ == "__main__":
    main()
