"""Keep a progression's small files, so that a fresh checkout can continue it (issue 11).

    python docs/results/issue11/keep.py runs/progression-b5000 docs/results/issue11/b5000/progression
    python docs/results/issue11/keep.py runs/table3-b5000/score-A0 docs/results/issue11/b5000/score-A0

The second form keeps a `skilldsl score` folder: its summary, stats, run record and times.png,
and, instead of the bulky trials.jsonl, trials.csv (one line a trial: seed, time_s, outcome,
falls, kicks), enough to pair its trials with another agent's by seed.

A progression folder (`skilldsl progression --out DIR`) holds, besides each step's bulky
evaluations.jsonl and checkpoint.json, everything a finished step leaves: progression.json,
the agents (A1.agent, ...), their parameter and behaviour files, and each step's summary,
curve and best parameters. This copies those (every file under 1 MB except the log and the
checkpoint) into DEST, keeping the layout. DEST is then itself a progression folder: copied back
to the same path (`cp -r DEST runs/progression-b5000`), `skilldsl progression ... --resume` skips the finished
steps and starts the first unfinished one. A half-finished step cannot be carried this way (its
resume needs the log): its run folder is left out, and the step starts again from its beginning.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from skilldsl.files import atomic_write

SKIP = {"evaluations.jsonl", "checkpoint.json"}
LIMIT = 1_000_000


def _copy(f: Path, to: Path) -> Path:
    """Copy f to `to` through a temporary file beside it (a reader never sees half a file)."""
    to.parent.mkdir(parents=True, exist_ok=True)
    tmp = to.with_name(to.name + ".part")
    shutil.copyfile(f, tmp)
    tmp.replace(to)
    return to


def keep(src: Path, dest: Path) -> list[Path]:
    if not (src / "progression.json").is_file():
        raise SystemExit(f"{src}: not a progression folder (no progression.json)")
    if dest.resolve() == src.resolve() or src.resolve() in dest.resolve().parents:
        raise SystemExit(f"{dest}: inside the folder it copies; choose another")
    try:
        state = json.loads((src / "progression.json").read_text())
        finished = {Path(r["run"]).name for r in state["steps"]}
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise SystemExit(f"{src}/progression.json: unreadable ({e})") from None
    kept = []
    for f in sorted(src.rglob("*")):
        if not f.is_file() or f.is_symlink() or f.name in SKIP or ".tmp" in f.name:
            continue
        rel = f.relative_to(src)
        if len(rel.parts) > 1 and rel.parts[0] not in finished:
            continue                  # a step still running (or never finished): its resume needs the log
        if f.stat().st_size > LIMIT:
            print(f"left out (over 1 MB): {f}", file=sys.stderr)
            continue
        kept.append(_copy(f, dest / rel))
    return kept


def keep_score(src: Path, dest: Path) -> list[Path]:
    import csv
    import io
    if not (src / "summary.json").is_file() or not (src / "trials.jsonl").is_file():
        raise SystemExit(f"{src}: not a finished score folder (summary.json and trials.jsonl)")
    dest.mkdir(parents=True, exist_ok=True)
    kept = []
    for name in ("summary.json", "stats.json", "run.json", "times.png"):
        f = src / name
        if f.is_file() and not f.is_symlink() and f.stat().st_size <= LIMIT:
            kept.append(_copy(f, dest / name))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["seed", "time_s", "outcome", "falls", "kicks"])
    for line in (src / "trials.jsonl").read_text().splitlines():
        if line.strip():
            t = json.loads(line)
            w.writerow([t["seed"], t["time_s"], t.get("outcome", ""), t.get("falls", ""), t.get("kicks", "")])
    atomic_write(dest / "trials.csv", buf.getvalue())
    kept.append(dest / "trials.csv")
    return kept


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src", help="the progression folder (--out of skilldsl progression), or a score folder")
    ap.add_argument("dest", help="where its small files go")
    a = ap.parse_args(argv)
    src = Path(a.src)
    kept = keep(src, Path(a.dest)) if (src / "progression.json").exists() else keep_score(src, Path(a.dest))
    print(f"kept {len(kept)} files ({sum(p.stat().st_size for p in kept) / 1000:.0f} kB) in {a.dest}")


if __name__ == "__main__":
    main()
