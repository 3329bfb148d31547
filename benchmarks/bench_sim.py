"""Simulator speed: simulated seconds per wall second for a 15 s walk on one core, against raw
`mujoco.rollout` of the same model for the same number of physics steps with zero control.

    python benchmarks/bench_sim.py [--repeats 5] [--timestep 0.002 0.005]
    python benchmarks/bench_sim.py --physics-table      # integrator x timestep: falls, speed, cost
    python benchmarks/bench_sim.py --profile            # where a physics step's time goes

Prints one line per configuration: median over the repeats.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from mujoco import rollout  # noqa: E402

from skilldsl.runtime import CycleRunner, run_plan  # noqa: E402
from skilldsl.sim import Simulator  # noqa: E402
from skilldsl.sim.load import library_skills  # noqa: E402


def bench(timestep: float, repeats: int, seconds: float) -> None:
    sim = Simulator(robot_type=0, noise=True, timestep=timestep)
    skills = library_skills(0, ("Stand", "WalkFront_S"))
    plan = [("WalkFront_S", seconds)]
    ours, speeds, falls = [], [], 0
    for i in range(repeats):
        res = run_plan(sim, skills, plan, i, recover=False)
        ours.append(res.sim_seconds / res.wall_seconds)
        speeds.append(res.forward_m / max(res.measured_seconds, 1e-9))
        falls += res.fell
    # raw rollout: same model, same number of physics steps, zero control, one thread
    nstep = int(round(seconds / sim.timestep))
    sim.reset(0)
    m, d = sim.model, sim.data
    state = np.zeros((1, mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    mujoco.mj_getState(m, d, state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    ctrl = np.zeros((1, nstep, m.nu))
    raw = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        rollout.rollout(m, d, state, ctrl)
        raw.append(seconds / (time.perf_counter() - t0))
    # the same steps by mj_step in one call (no Python per step), for reference
    loop = []
    for _ in range(repeats):
        sim.reset(0)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=nstep)
        loop.append(seconds / (time.perf_counter() - t0))
    # open-loop replay of our run's own commands through rollout: the physics of the walk
    # without the controller (the per-cycle executor records them)
    sim.reset(0)
    ex = CycleRunner(sim)
    ex.set_skill(skills["WalkFront_S"])
    cmds = []
    for _ in range(int(round(seconds / ex.cycle))):
        ex.step()
        cmds.append(d.ctrl.copy())
    replay_ctrl = np.repeat(np.array(cmds), sim.nstep, axis=0)[None]
    sim.reset(0)
    mujoco.mj_getState(m, d, state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    replay = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        rollout.rollout(m, d, state, replay_ctrl)
        replay.append(seconds / (time.perf_counter() - t0))
    o, r, l = statistics.median(ours), statistics.median(raw), statistics.median(loop)
    p = statistics.median(replay)
    print(f"timestep {timestep * 1000:.0f} ms, {nstep} physics steps, {seconds:g} s walk (WalkFront_S, noise on):")
    print(f"  skilldsl run_plan (segments rolled out in C):       {o:7.1f} sim s / wall s  "
          f"({seconds / o * 1000:.0f} ms per trial; walk {statistics.mean(speeds):.3f} m/s, {falls}/{repeats} fell)")
    print(f"  raw mujoco.rollout, zero control:                  {r:7.1f} sim s / wall s  ({seconds / r * 1000:.0f} ms)")
    print(f"  raw mj_step(nstep={nstep}), zero control:           {l:7.1f} sim s / wall s  ({seconds / l * 1000:.0f} ms)")
    print(f"  mujoco.rollout replaying the walk's own commands:   {p:7.1f} sim s / wall s  ({seconds / p * 1000:.0f} ms)")
    print(f"  our loop costs {100 * (r / o - 1):+.0f}% over the zero-control rollout, "
          f"{100 * (p / o - 1):+.0f}% over the replay of the same walk")


def physics_table(seeds: int = 3) -> None:
    """Stand 10 s and WalkFront_S 15 s per integrator and timestep: falls, speed, cost."""
    skills = library_skills(0)
    for integ in ("implicitfast", "Euler", "RK4"):
        for ts in (0.002, 0.005, 0.01, 0.02):
            sim = Simulator(0, noise=True, timestep=ts, integrator=integ)
            t0 = time.perf_counter()
            st = [run_plan(sim, skills, [("Stand", 10.0)], s, recover=False) for s in range(seeds)]
            wk = [run_plan(sim, skills, [("Stand", 0.5), ("WalkFront_S", 15.0)], s, recover=False) for s in range(seeds)]
            wall = (time.perf_counter() - t0) / (2 * seeds)
            speed = statistics.mean(r.forward_m / max(r.measured_seconds, 0.02) for r in wk)
            print(f"{integ:12s} {ts * 1000:4.0f} ms  stand falls {sum(r.fell for r in st)}/{seeds}  "
                  f"walk falls {sum(r.fell for r in wk)}/{seeds}, {speed:.3f} m/s  "
                  f"unstable {sum(r.unstable for r in st + wk)}  {wall * 1000:.0f} ms per run", flush=True)


def profile(seconds: float = 15.0) -> None:
    """MuJoCo's own timers over a walk (per-cycle path, so the world's data holds them): the share
    of a step spent in position (kinematics, collision), constraint (solver) and the integrator;
    contacts and solver iterations per step; for each timestep and solver setting."""
    from skilldsl.runtime import CycleRunner
    skills = library_skills(0, ("Stand", "WalkFront_S"))
    T = mujoco.mjtTimer
    print(f"{'setting':34s} {'ms/15s':>8s} {'position':>9s} {'collision':>9s} {'solver':>7s} {'advance':>8s} "
          f"{'contacts':>8s} {'iters':>6s}")
    for ts in (0.002, 0.005):
        for label, opt in (("Newton (default)", {}), ("CG", {"solver": 1}), ("Newton, 20 iters", {"iterations": 20}),
                           ("Newton, tolerance 1e-6", {"tolerance": 1e-6})):
            sim = Simulator(robot_type=0, noise=True, timestep=ts)
            for k, v in opt.items():
                setattr(sim.model.opt, k, v)
            sim.reset(0)
            ex = CycleRunner(sim, 0)
            ex.set_skill(skills["WalkFront_S"])
            ncon, nit = [], []
            t0 = time.perf_counter()
            for _ in range(int(round(seconds / sim.cycle))):
                ex.step()
                ncon.append(sim.data.ncon)
                nit.append(int(sim.data.solver_niter[0]))
            wall = time.perf_counter() - t0
            tm = sim.data.timer
            step = tm[int(T.mjTIMER_STEP)].duration or 1e-12
            sh = {k: tm[int(getattr(T, "mjTIMER_" + k))].duration / step for k in ("POSITION", "POS_COLLISION",
                                                                                  "CONSTRAINT", "ADVANCE")}
            print(f"{ts * 1000:.0f} ms, {label:28s} {wall * 1000:8.0f} {sh['POSITION']:9.0%} {sh['POS_COLLISION']:9.0%} "
                  f"{sh['CONSTRAINT']:7.0%} {sh['ADVANCE']:8.0%} {np.mean(ncon):8.1f} {np.mean(nit):6.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=15.0)
    ap.add_argument("--timestep", type=float, nargs="+", default=[0.002, 0.005])
    ap.add_argument("--physics-table", action="store_true", help="falls, speed and cost per integrator x timestep")
    ap.add_argument("--profile", action="store_true", help="MuJoCo's timers: where a physics step's time goes")
    a = ap.parse_args()
    if a.physics_table:
        physics_table()
        return
    if a.profile:
        profile(a.seconds)
        return
    print(f"mujoco {mujoco.__version__}, one thread, median of {a.repeats}")
    for ts in a.timestep:
        bench(ts, a.repeats, a.seconds)


if __name__ == "__main__":
    main()
