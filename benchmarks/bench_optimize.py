"""Optimisation throughput and the paper's budget end to end. Prints figures; not a test.

    python benchmarks/bench_optimize.py throughput [--evals 20] [--repeats 5]
        15 s walk_front evaluations per second with 1 and 2 workers (the harness's own dispatch),
        and the same number of physics steps of the same model by mujoco.rollout with zero
        control on 1 and 2 threads, and a replay of one evaluation's own controls (the same
        physics without our controller); ratio = ours / rollout (goal >= 0.95). The three are
        measured in interleaved blocks of --evals, --repeats times, so that load from elsewhere
        moves them alike; the ratios printed are the blocks' median and range.

    python benchmarks/bench_optimize.py paper [--out runs/bench-paper] [--budget 15000] [--finalists K] [--reeval N]
                                              [--fall-cost M] [--seed S]
        CMA-ES on WalkFront_S at the paper's budget (50 generations x 30 x 10), wall time and the
        re-evaluated walk speed (10 fresh noisy runs, with falls). Resumable: run it again after Ctrl-C.
        --finalists K: the harness's selection among the distribution mean, the K best candidates
        and the seed before the final re-evaluation (docs/optimize.md, "Finalists"); --reeval N
        runs for the seed, each finalist and the answer (default 10). --fall-cost M: a run that falls
        also loses M metres (`skilldsl optimize --fall-cost`; the speed printed is then of the
        penalised metres). --seed S: the search's seed (default 0).

    python benchmarks/bench_optimize.py overhead [--evals 30]
        Where one walk_front evaluation's time goes on one core: wall time per evaluation, the part
        inside mujoco.rollout (the physics, in C), and the Python around it, split by the
        controller's and the world's functions (the servo's speed cap, command noise, fall scan,
        observations, world reset, ...). Each function is timed by a wrapper, which adds about a
        microsecond a call.

    python benchmarks/bench_optimize.py trial [--repeats 5]
        Wall time per simulated second of a time-to-score-length trial (60 s: walks, turns, side
        steps, a kick, transitions, and a fall with its get-up) against a 15 s walk_front run.
"""

from __future__ import annotations

import argparse
import json
import sys
import time


def _task(fall_cost: float = 0.0):
    from skilldsl.resources import library_path
    from skilldsl.tasks import make_task
    task, diags = make_task("walk_front", library_path("skills", "walk.skill"), "WalkFront_S",
                            **({"fall_cost": float(fall_cost)} if fall_cost else {}))
    if task is None:
        sys.exit("\n".join(d.message for d in diags))
    return task


def _steps_per_eval(task, space) -> int:
    from skilldsl.tasks.skills import _CACHE
    task.evaluate(space.mapping(space.defaults), 0)
    sim = _CACHE[task._key].sim
    return int(round(sim.data.time / sim.timestep)), sim


def throughput(n_evals: int, repeats: int = 5):
    """Ours, raw rollout (zero control) and a replay of the walk's own controls, measured in
    interleaved blocks (ours, rollout, replay; again `repeats` times) so that a neighbour's load on
    a shared machine moves all three alike; the ratios are each block's, median and range."""
    import statistics

    import mujoco
    import numpy as np
    from mujoco import rollout

    from skilldsl.optimize import derive_seed, make_executor
    from skilldsl.optimize.harness import dispatch

    task = _task()
    space = task.space()
    values = space.mapping(space.defaults)
    steps, sim = _steps_per_eval(task, space)
    print(f"one walk_front evaluation = {steps} physics steps ({steps * sim.timestep:.2f} s simulated, "
          f"timestep {sim.timestep * 1000:.1f} ms); {repeats} interleaved blocks of {n_evals} evaluations "
          f"per row and worker count")
    m = sim.model
    sim.reset(0)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, sim.data, state0, spec)
    zero = np.zeros((1, steps, m.nu))
    # the same physics without our controller: an evaluation's own controls from its own start
    # (a walk on its feet has other contacts than a robot collapsing under zero control)
    init_w, ctrl_w = _walk_controls(task, values)

    def raw(datas, init, ctrl, w):
        t0 = time.perf_counter()
        done = 0
        while done < n_evals:
            b = min(w, n_evals - done)
            rollout.rollout(m, datas[:b] if b < w else datas, np.tile(init, (b, 1)), np.tile(ctrl, (b, 1, 1)),
                            nstep=ctrl.shape[1])
            done += b
        return n_evals / (time.perf_counter() - t0)

    out = {"steps_per_eval": steps, "evals_per_block": n_evals, "repeats": repeats}
    for w in (1, 2):
        datas = [mujoco.MjData(m) for _ in range(w)]
        rollout.rollout(m, datas, np.tile(state0, (w, 1)), zero[:, :50], nstep=50)      # warm-up
        rows = {"ours": [], "rollout": [], "replay": []}
        fell = 0
        with make_executor(w) as h:
            dispatch(task, [(values, derive_seed(0, 9, 10_000 + i)) for i in range(2 * w)], h)   # workers build
            for r in range(repeats):
                jobs = [(values, derive_seed(0, 9, r * n_evals + i)) for i in range(n_evals)]
                t0 = time.perf_counter()
                res = dispatch(task, jobs, h)
                rows["ours"].append(n_evals / (time.perf_counter() - t0))
                fell += sum(1 for x in res if (x.get("info") or {}).get("fell"))
                rows["rollout"].append(raw(datas, state0[None], zero, w))
                rows["replay"].append(raw(datas, init_w, ctrl_w, w))
        ratio = [a / b for a, b in zip(rows["ours"], rows["rollout"])]
        ratio_r = [a / b for a, b in zip(rows["ours"], rows["replay"])]
        med = {k: statistics.median(v) for k, v in rows.items()}
        print(f"{w} worker(s): ours {med['ours']:5.2f} eval/s ({fell} fell); rollout, zero control "
              f"{med['rollout']:5.2f}; replay of the walk's controls {med['replay']:5.2f} (medians)")
        print(f"  ratio ours/rollout: median {statistics.median(ratio):.2f} (blocks {min(ratio):.2f}-{max(ratio):.2f}; "
              f"goal >= 0.95); ours/replay: median {statistics.median(ratio_r):.2f} "
              f"({min(ratio_r):.2f}-{max(ratio_r):.2f})")
        out[w] = {"eval_per_s": rows, "ratio": ratio, "ratio_replay": ratio_r}
    return out


def overhead(n_evals: int):
    """Per walk_front evaluation: total wall time, time in mujoco.rollout, and the Python parts."""
    import functools

    from mujoco import rollout

    from skilldsl.runtime import episode as E
    from skilldsl.runtime import servo as S
    from skilldsl.sim import simulator as SM

    acc: dict[str, float] = {}

    def timed(owner, name, label):
        f = getattr(owner, name)

        @functools.wraps(f)
        def g(*a, **k):
            t = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                acc[label] = acc.get(label, 0.0) + time.perf_counter() - t
        setattr(owner, name, g)
        return f

    parts = [(rollout, "rollout", "mujoco.rollout (physics, in C)"),
             (SM.Simulator, "rollout", "Simulator.rollout (with mujoco.rollout)"),
             (S.Servo, "commands", "servo: clamp and speed cap"),
             (S.CommandNoise, "block", "servo: command noise"),
             (E.Trial, "_detect", "fall scan of each segment"),
             (SM.Simulator, "_observations", "observations from the rollout's states"),
             (SM.Simulator, "reset", "world reset"),
             (SM.Simulator, "snapshot", "snapshots before each segment"),
             (E, "_finish", "measuring the run (RunResult)")]
    task = _task()
    space = task.space()
    values = space.mapping(space.defaults)
    task.evaluate(values, 0)                       # compile and build once, as a worker does
    orig = [timed(o, n, lab) for o, n, lab in parts]
    try:
        acc.clear()
        t0 = time.perf_counter()
        for i in range(n_evals):
            task.evaluate(values, 1000 + i)
        total = time.perf_counter() - t0
    finally:
        for (o, n, _), f in zip(parts, orig):
            setattr(o, n, f)
    per = {k: v / n_evals * 1000 for k, v in acc.items()}
    phys = per.get(parts[0][2], 0.0)
    tot = total / n_evals * 1000
    print(f"one walk_front evaluation, {n_evals} evaluations on one core: {tot:.2f} ms wall, "
          f"{phys:.2f} ms in mujoco.rollout, {tot - phys:.2f} ms ({(tot - phys) / tot:.1%}) around it")
    for k, v in sorted(per.items(), key=lambda kv: -kv[1]):
        if k != parts[0][2]:
            print(f"  {k:42s} {v:6.2f} ms")
    return {"total_ms": tot, "rollout_ms": phys, "parts_ms": per}


def _walk_controls(task, values):
    """(initial state, controls (1, steps, nu)) of one walk_front evaluation that does not fall,
    recorded from the rollout calls it makes."""
    import numpy as np
    from mujoco import rollout
    from skilldsl.optimize import derive_seed
    orig = rollout.rollout
    for i in range(20):
        calls = []
        rollout.rollout = lambda *a, **k: calls.append((a[2], a[3])) or orig(*a, **k)
        try:
            res = task.evaluate(values, derive_seed(0, 9, 1000 + i))
        finally:
            rollout.rollout = orig
        if not res.info.get("fell"):
            return np.array(calls[0][0])[:1], np.concatenate([np.asarray(c) for _, c in calls], axis=1)[:1]
    raise SystemExit("no walk_front evaluation without a fall in 20 seeds")


def trial(repeats: int):
    """A 60 s trial of many skills with transitions and a get-up vs a plain walk, per simulated second."""
    from skilldsl.runtime import run_plan
    from skilldsl.runtime.build import skill_from_frames
    from skilldsl.sim import Simulator
    from skilldsl.sim.load import library_skills
    sim = Simulator()
    sk = library_skills(0)
    # a skill that throws the robot forward, so that the trial has a fall and a get-up in it
    sk["Topple"] = skill_from_frames(sim.robot, "Topple", [
        {"set": {"llj3": 60, "rlj3": 60, "llj5": -40, "rlj5": -40, "laj1": 60, "raj1": 60}, "wait": 0.3},
        {"set": {"llj3": 20, "rlj3": 20}, "wait": 0.3}], loop=True)
    plan = [("Stand", 0.5)]
    for _ in range(6):
        plan += [("WalkFront_S", 2.0), ("Turn_L", 0.96), ("WalkFront_S", 1.28), ("Side_R", 0.96), ("Stand", 0.5),
                 ("WalkBack_S", 0.96), ("Turn_R", 0.64), ("Stand", 0.5)]
    plan += [("Topple", 3.0), ("Stand", 1.0), ("Kick_L", 3.0)]
    walk = [("Stand", 0.5), ("WalkFront_S", 15.0)]
    rows = {}
    for label, p in (("walk_front 15 s", walk), ("mixed 60 s trial", plan)):
        per = []
        for r in range(repeats):
            t0 = time.perf_counter()
            res = run_plan(sim, sk, p, r)
            per.append((time.perf_counter() - t0) / res.sim_seconds)
        per.sort()
        rows[label] = per[len(per) // 2]
        print(f"{label:18s} {res.sim_seconds:5.1f} s simulated, {len(p)} plan entries, falls {len(res.falls)}, "
              f"get-ups {res.recovered}: {rows[label] * 1000:6.2f} ms wall per simulated second (median of {repeats})")
    print(f"ratio trial / walk: {rows['mixed 60 s trial'] / rows['walk_front 15 s']:.2f}  (goal <= 1.0)")


def paper(out: str, budget: int, popsize: int, avg: int, workers, finalists: int = 0, reeval: int = 10,
          fall_cost: float = 0.0, seed: int = 0):
    from skilldsl.optimize import optimize
    from skilldsl.optimize.progress import default_progress
    from pathlib import Path
    task = _task(fall_cost)
    space = task.space()
    from skilldsl.optimize.checkpoint import CHECKPOINT
    resume = (Path(out) / CHECKPOINT).exists()
    t0 = time.perf_counter()
    res = optimize(task, space, algo="cma", budget=budget, popsize=popsize, avg=avg, seed=seed, out=out,
                   resume=resume, workers=workers, progress=default_progress("CMA-ES, paper budget"),
                   finalists=finalists, reeval_runs=reeval,
                   command=f"python benchmarks/bench_optimize.py paper --out {out} --budget {budget}"
                           + (f" --finalists {finalists}" if finalists else "") + (f" --reeval {reeval}" if reeval != 10 else "")
                           + (f" --fall-cost {fall_cost:g}" if fall_cost else "") + (f" --seed {seed}" if seed else ""))
    s = res.summary
    print(json.dumps({k: s[k] for k in ("evaluations", "seed_fitness", "final", "verdict", "wall_seconds")}, indent=2))
    for r in s.get("selection") or []:
        print(f"finalist {r['label']}: {r['mean']:.3f} ± {r['stderr']:.3f} m, fell {r.get('falls')} of {r['runs']}"
              f", veered {r.get('veers')}" + ("  <- kept" if r["chosen"] else ""))
    print(f"wall time {s['wall_seconds'] / 60:.1f} min (this session: {(time.perf_counter() - t0) / 60:.1f} min); "
          f"speed {s['seed_fitness']['speed_mps']:.3f} -> {s['final']['speed_mps']:.3f} m/s re-evaluated, "
          f"falls {s['final'].get('falls')} of {s['final']['runs']}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    t = sub.add_parser("throughput")
    t.add_argument("--evals", type=int, default=20, help="evaluations per block")
    t.add_argument("--repeats", type=int, default=5, help="interleaved blocks per worker count")
    ov = sub.add_parser("overhead")
    ov.add_argument("--evals", type=int, default=30)
    tr = sub.add_parser("trial")
    tr.add_argument("--repeats", type=int, default=5)
    p = sub.add_parser("paper")
    p.add_argument("--out", default="runs/bench-paper")
    p.add_argument("--budget", type=int, default=15000)
    p.add_argument("--popsize", type=int, default=30)
    p.add_argument("--avg", type=int, default=10)
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--finalists", type=int, default=0)
    p.add_argument("--reeval", type=int, default=10)
    p.add_argument("--fall-cost", type=float, default=0.0)
    p.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    if a.what == "throughput":
        throughput(a.evals, a.repeats)
    elif a.what == "overhead":
        overhead(a.evals)
    elif a.what == "trial":
        trial(a.repeats)
    else:
        paper(a.out, a.budget, a.popsize, a.avg, a.workers, a.finalists, a.reeval, a.fall_cost, a.seed)


if __name__ == "__main__":
    main()
