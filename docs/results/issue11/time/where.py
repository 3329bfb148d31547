"""Where an agent's time to score goes (issue 11): by the ball's progress, by the behaviour's
state, and what moves the ball away from the centre line.

    python docs/results/issue11/time/where.py AGENT.agent [AGENT.agent ...] --seeds 3000-3199 \
        --out docs/results/issue11/time [--workers 2]

For each agent, its time-to-score trials on the seeds (the paper's protocol, as `skilldsl score`
plays them), recording per trial:
- when the ball first reaches x = 1, 2, ..., 8 and 8.5 m (the goal line is at 9 m), the ball's
  |y| there, and the rest of the trial after 8.5 m (the "endgame"); the ball's x 10, 20, 30, 40
  and 60 s into the trial (9 once scored);
- the seconds in each state of DriveBallToGoal (approach, position, turn, align, dribble, ...);
- every skill played, with the ball's move while it played: the moves that take the ball 0.3 m
  or more farther from the field's centre line are counted by skill and by the state it began in.

Writes OUT/where-NAME.json (per trial; an agent whose file is there is not simulated again, so
a second call with one more agent only runs that one), OUT/where.json (the tables) and
OUT/where.png (the time per metre of each agent; the endgame against the ball's |y| at 8.5 m).
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import sys
from multiprocessing import Pool
from pathlib import Path

import numpy as np

MARKS = (1, 2, 3, 4, 5, 6, 7, 8, 8.5)
AT_S = (10, 20, 30, 40, 60)            # the ball's x at these times (9 once scored)
OUTWARD_M = 0.3
_AGENT = {}


def _trial(seed: int) -> dict:
    from skilldsl.tasks.score import PATH_PERIOD, _scoring, run_trial
    agent, world, factory, kicks = _scoring(_AGENT["path"], False)
    states: collections.Counter = collections.Counter()
    segs = []
    last = {"t": None, "state": None, "skill": None, "ball": None, "began": None}

    def fac(s, v=None):
        beh = factory(s, v)
        decide = beh.decide

        def watch(view):
            want = decide(view)
            if last["t"] is not None:
                states[last["state"]] += view.time - last["t"]
            last["t"], last["state"] = view.time, beh.state
            if view.skill != last["skill"]:
                b = world.ball_position()[:2]
                if last["skill"] is not None:
                    segs.append((last["skill"], last["began"], float(last["ball"][0]), float(last["ball"][1]),
                                 float(b[0]), float(b[1])))
                last["skill"], last["ball"], last["began"] = view.skill, b.copy(), beh.state
            return want
        beh.decide = watch
        return beh

    r = run_trial(agent, world, fac, seed, kick_skills=kicks, record_paths=True)
    bx, by = r.ball_path[:, 0], r.ball_path[:, 1]
    first, ys = [], []
    for x in MARKS:
        i = np.nonzero(bx >= x)[0]
        first.append(float(i[0] * PATH_PERIOD) if len(i) else None)
        ys.append(float(by[i[0]]) if len(i) else None)
    at = [9.0 if r.outcome == "goal" and r.time_s <= t else float(bx[min(int(round(t / PATH_PERIOD)), len(bx) - 1)])
          for t in AT_S]
    outward = collections.Counter()
    for skill, began, x0, y0, x1, y1 in segs:
        if abs(y1) - abs(y0) >= OUTWARD_M:
            outward[f"{skill} ({began})"] += 1
    return {"seed": seed, "time_s": r.time_s, "outcome": r.outcome, "falls": r.falls, "first_s": first,
            "y_m": ys, "ball_x_at": at, "states_s": {k: round(v, 3) for k, v in states.items()}, "outward": dict(outward)}


def _init(path: str) -> None:
    _AGENT["path"] = path


def run_agent(path: str, seeds: range, workers: int) -> list[dict]:
    with Pool(workers, initializer=_init, initargs=(path,)) as pool:
        return pool.map(_trial, seeds)


def tables(rows: list[dict]) -> dict:
    n = len(rows)
    T = np.array([r["time_s"] for r in rows])
    per_metre, prev = [], np.zeros(n)
    for j, x in enumerate(MARKS):
        f = np.array([r["first_s"][j] if r["first_s"][j] is not None else r["time_s"] for r in rows])
        per_metre.append({"to_x_m": x, "mean_s": round(float((f - prev).mean()), 2)})
        prev = f
    end = T - prev
    y85 = np.array([abs(r["y_m"][-1]) if r["y_m"][-1] is not None else np.nan for r in rows])
    bands = []
    for lo, hi in ((0.0, 0.5), (0.5, 1.0), (1.0, 1.5), (1.5, 99.0)):
        m = (y85 >= lo) & (y85 < hi)
        bands.append({"abs_y_m": [lo, hi], "trials": int(m.sum()),
                      "endgame_mean_s": round(float(end[m].mean()), 1) if m.any() else None,
                      "endgame_median_s": round(float(np.median(end[m])), 1) if m.any() else None,
                      "endgame_s_a_trial": round(float(end[m].sum() / n), 2)})
    states = collections.Counter()
    outward = collections.Counter()
    for r in rows:
        states.update(r["states_s"])
        outward.update(r["outward"])
    X = np.array([r["ball_x_at"] for r in rows])
    ball_at = [{"t_s": t, "mean_m": round(float(X[:, j].mean()), 3), "stderr_m": round(float(X[:, j].std(ddof=1) / math.sqrt(n)), 3)}
               for j, t in enumerate(AT_S)]
    y5 = np.array([abs(r["y_m"][4]) if r["y_m"][4] is not None else np.nan for r in rows])
    return {"trials": n, "mean_s": round(float(T.mean()), 2), "stderr_s": round(float(T.std(ddof=1) / math.sqrt(n)), 2),
            "per_metre": per_metre, "ball_x_at": ball_at, "endgame_mean_s": round(float(end.mean()), 2),
            "endgame_median_s": round(float(np.median(end)), 2), "endgame_by_abs_y_at_8_5": bands,
            "share_abs_y_over_1_at_5m": round(float(np.nanmean(y5 > 1.0)), 3),
            "share_abs_y_over_1_at_8_5m": round(float(np.nanmean(y85 > 1.0)), 3),
            "states_s_a_trial": {k: round(v / n, 2) for k, v in states.most_common()},
            "outward_moves_per_100_trials": {k: round(100 * v / n, 1) for k, v in outward.most_common()}}


def draw(results: dict, rows0: list[dict], out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    labels = [f"{m['to_x_m']:g}" for m in next(iter(results.values()))["per_metre"]] + ["goal"]
    for name, t in results.items():
        a.plot(range(len(labels)), [m["mean_s"] for m in t["per_metre"]] + [t["endgame_mean_s"]], marker="o",
               label=f"{name} ({t['mean_s']:.1f} s)")
    a.set_xticks(range(len(labels)), labels)
    a.set_xlabel("the ball first reaches x (m); 'goal': the rest of the trial after 8.5 m")
    a.set_ylabel("mean seconds since the mark before")
    a.set_title("time per metre of the ball's progress")
    a.legend()
    a.grid(alpha=0.3)
    name0 = next(iter(results))
    y = [abs(r["y_m"][-1]) for r in rows0 if r["y_m"][-1] is not None]
    e = [r["time_s"] - r["first_s"][-1] for r in rows0 if r["y_m"][-1] is not None]
    b.scatter(y, e, s=10, alpha=0.6)
    b.axvline(1.05, color="grey", ls="--", lw=1, label="the posts (|y| 1.05 m)")
    b.set_xlabel("the ball's |y| when it first reaches x = 8.5 m")
    b.set_ylabel("seconds from there to the end of the trial")
    b.set_title(f"{name0}: the endgame")
    b.legend()
    b.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "where.png", dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("agents", nargs="+")
    ap.add_argument("--seeds", default="3000-3199", help="a range, e.g. 3000-3199")
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    from skilldsl.files import atomic_write
    lo, hi = map(int, a.seeds.split("-"))
    seeds = range(lo, hi + 1)
    a.out.mkdir(parents=True, exist_ok=True)
    results, first_rows = {}, None
    for path in a.agents:
        name = Path(path).stem
        f = a.out / f"where-{name}.json"
        rows = None
        if f.exists():
            kept = json.loads(f.read_text())
            if kept.get("agent") == path and kept.get("seeds") == a.seeds:
                rows = kept["trials"]
        if rows is None:
            rows = run_agent(path, seeds, a.workers)
            atomic_write(f, json.dumps({"agent": path, "seeds": a.seeds, "trials": rows}))
        results[name] = tables(rows)
        first_rows = first_rows or rows
        t = results[name]
        print(f"{name}: {t['mean_s']} ({t['stderr_s']}) s over {t['trials']} trials; endgame after 8.5 m "
              f"mean {t['endgame_mean_s']} s, median {t['endgame_median_s']} s")
        print("  the ball's x at: " + ", ".join(f"{b['t_s']} s {b['mean_m']} ({b['stderr_m']}) m" for b in t["ball_x_at"]))
        print("  seconds to each mark: " + ", ".join(f"{m['to_x_m']:g} m +{m['mean_s']}" for m in t["per_metre"]))
        for band in t["endgame_by_abs_y_at_8_5"]:
            print(f"  |y| at 8.5 m in {band['abs_y_m'][0]:g}-{band['abs_y_m'][1]:g} m: {band['trials']} trials, endgame "
                  f"mean {band['endgame_mean_s']} s, {band['endgame_s_a_trial']} s a trial")
        print("  states (s a trial): " + ", ".join(f"{k} {v}" for k, v in t["states_s_a_trial"].items()))
        print("  outward moves of 0.3 m or more per 100 trials: " + ", ".join(
            f"{k} {v}" for k, v in list(t["outward_moves_per_100_trials"].items())[:6]))
    atomic_write(a.out / "where.json", json.dumps({"command": "python docs/results/issue11/time/where.py "
                                                   + " ".join(argv if argv is not None else sys.argv[1:]),
                                                   "agents": results}, indent=1))
    draw(results, first_rows, a.out)


if __name__ == "__main__":
    main()
