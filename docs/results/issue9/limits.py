"""Issue 9: where the optimised walks fall short of the paper's Table 1, and what limits them,
measured on held-out noisy runs (the runs of `skilldsl evaluate --runs N --seed S`).

    nice -n 15 python docs/results/issue9/limits.py --runs 30 --seed 7 --out docs/results/issue9

For WalkFront_S and WalkBack_S with their optimised parameters (no re-optimisation):

1. torque: seconds with any servo at its torque limit (RunResult.saturation_s), and per leg pitch
   joint the peak |torque| / max_torque and the fraction of physics steps at the limit;
2. the rate limit: per optimised joint, the move each keyframe asks for (keyframe targets'
   difference) against what the speed cap allows in the keyframe's 80 ms, and the fraction of
   control cycles in which the command moves at the cap;
3. tracking: per joint, the commanded and achieved swing (peak-to-peak per 320 ms gait cycle),
   the mean offset (achieved - command) and the lag (cross-correlation, 5 ms resolution);
4. foot contact: flight fraction (no foot on the ground) and the stance foot's sliding speed at
   its contact points while loaded;
5. ablations of the same parameter values: torque limit x2, speed cap x2, both, the stiff servo
   profile (examples/league/nao_stiff_servo.toml; 0.5 deg and 0.2 deg command noise), sliding
   friction x2; speed and falls over the same seeds (paired differences).

Speeds and ablations come from `skilldsl.runtime.run_many` (the path tasks use; the base variant
is checked against `task.evaluate_many`). The recorded quantities (joint angles, commands,
per-physics-step torque, contacts) come from replaying each run that did not fall with the
package's own Trial, KeyframePlayer, Servo and command noise, stepping the world's MuJoCo model
one physics step at a time with the same commands; each replay is checked to end at exactly the
torso position run_many reported. Writes limits.json, limits.md and limits.png into --out.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import platform
import time
from pathlib import Path

import numpy as np

import mujoco

from skilldsl.provenance import git_commit
from skilldsl.files import atomic_write
from skilldsl.tasks.score_outputs import save_figure
from skilldsl.lang.paramfile import read_many
from skilldsl.optimize.harness import evaluation_seeds
from skilldsl.resources import library_path
from skilldsl.robot import load_robot
from skilldsl.runtime import Trial, run_many
from skilldsl.sim import Simulator
from skilldsl.tasks import make_task

ROOT = Path(__file__).resolve().parents[3]
WALKS = [
    {"skill": "WalkFront_S", "task": "walk_front", "paper_mps": 1.07,
     "params": "docs/results/issue15/bench-paper-clear/best_params.toml"},
    {"skill": "WalkBack_S", "task": "walk_back", "paper_mps": 1.03,
     "params": "docs/results/issue9/walkback-fc10-15000/distribution_mean.toml"},
]
STIFF = "examples/league/nao_stiff_servo.toml"
PITCH = [("llj3", "L hip pitch"), ("llj4", "L knee"), ("llj5", "L ankle pitch"),
         ("rlj3", "R hip pitch"), ("rlj4", "R knee"), ("rlj5", "R ankle pitch")]
STEADY_FROM_S = 2.0          # s into the walk: the steady stretch starts at the next gait cycle
SLIP_LOAD_N = 2.0            # N: a foot bears load when its contact normal force exceeds this
SLIP_FAST = 0.05             # m/s: "slipping" threshold for the stance foot
LAG_MAX = 32                 # physics steps searched for the lag (160 ms at 5 ms)
FIG_FROM_S = 5.12            # s into the walk where the figure's two gait cycles start


def se(v) -> float:
    v = np.asarray(v, dtype=float)
    return float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else 0.0


# -- variants ---------------------------------------------------------------------------------

def scaled_robot(robot, torque: float = 1.0, speed: float = 1.0):
    """The profile with the torque limit and every joint's speed cap scaled (a copy)."""
    ctl = dataclasses.replace(robot.control, max_torque=robot.control.max_torque * torque,
                              max_speed=robot.control.max_speed * speed)
    joints = tuple(dataclasses.replace(j, max_speed=j.max_speed * speed) for j in robot.joints)
    return dataclasses.replace(robot, control=ctl, joints=joints, _lookup={})


def make_world(variant: str) -> Simulator:
    base = load_robot("nao", 0)
    if variant == "base":
        return Simulator(robot=base)
    if variant == "torque x2":
        return Simulator(robot=scaled_robot(base, torque=2.0))
    if variant == "speed cap x2":
        return Simulator(robot=scaled_robot(base, speed=2.0))
    if variant == "torque x2 + cap x2":
        return Simulator(robot=scaled_robot(base, torque=2.0, speed=2.0))
    if variant.startswith("stiff servo"):
        stiff = load_robot("nao", 0, path=str(ROOT / STIFF))
        return Simulator(robot=stiff, noise_cmd_deg=0.2 if "0.2" in variant else 0.5)
    if variant == "friction x2":
        w = Simulator(robot=base)
        w.model.geom_friction[:, 0] *= 2.0      # sliding friction of every geom (MuJoCo takes the max)
        return w
    raise ValueError(variant)


VARIANTS = ["base", "torque x2", "speed cap x2", "torque x2 + cap x2", "stiff servo (0.5 deg noise)",
            "stiff servo (0.2 deg noise)", "friction x2"]
VARIANT_NOTE = {
    "base": "the profile as installed: kp 40, kv 0.8, 10 N m, 6.1395 rad/s, friction 1",
    "torque x2": "[control] max_torque 20 N m",
    "speed cap x2": "every joint's max_speed x2 (12.279 rad/s)",
    "torque x2 + cap x2": "both",
    "stiff servo (0.5 deg noise)": f"{STIFF} (kp 500, kv 10), the default 0.5 deg command noise",
    "stiff servo (0.2 deg noise)": f"{STIFF}, 0.2 deg command noise (as its get-ups were tuned)",
    "friction x2": "sliding friction of every geom x2 (robot-floor contact 2.0)",
}


# -- one walk -----------------------------------------------------------------------------------

def load_walk(w):
    values, diags = read_many([str(ROOT / w["params"])])
    task, diags2 = make_task(w["task"], str(library_path("skills", "walk.skill")), w["skill"], params=values)
    if task is None:
        raise SystemExit("\n".join(map(str, diags + diags2)))
    sp = task.space()
    x = sp.mapping(sp.defaults)
    return task, x, task.compile_skills(x)


def summarise(task, results, seconds: float) -> dict:
    f = np.array([task.score(r) for r in results])
    v = f / seconds
    return {"speed_mps": float(v.mean()), "speed_se": se(v), "per_run_mps": [round(float(a), 5) for a in v],
            "falls": int(sum(r.fell for r in results)), "veers_45deg": int(sum(abs(r.turn_deg) > 45 for r in results)),
            "saturation_s": float(np.mean([r.saturation_s for r in results])),
            "saturation_s_se": se([r.saturation_s for r in results]),
            "per_run_saturation_s": [round(float(r.saturation_s), 3) for r in results],
            "per_run_falls_s": [list(r.falls) for r in results],
            "flight_fraction": float(np.mean([r.flight_fraction for r in results])),
            "pitch_mean_deg": float(np.mean([r.pitch_mean_deg for r in results]))}


def record(world, skills, plan, seed: int, walk: str, at=(0.0, 0.0, 0.0)):
    """Replay run `seed` of `plan` (Stand, then the walk) with the package's Trial, recording
    every physics step of the walk. The Stand lead-in runs through Trial.play; the walk's cycles
    are computed as Trial.play computes them (player.segment, servo.commands with the run's
    noise) and stepped one physics step at a time."""
    m = world.model
    world.reset(seed, x=at[0], y=at[1], yaw=at[2])     # where the task starts (task.start_at)
    tr = Trial(world, seed, limit_s=sum(s for _, s in plan) + 60.0)
    stand_s, walk_s = plan[0][1], plan[1][1]
    tr.set_skill(skills[plan[0][0]])
    fell = tr.play(int(round(stand_s / tr.cycle)), stop_at_fall=True)
    assert fell is None and not tr.stopped
    d = world.data                            # the world's MjData (derived quantities fresh now)
    tr.set_skill(skills[walk])
    n = int(round(walk_s / tr.cycle))
    ns = world.nstep
    J = len(world.joint_names)
    floor = m.geom("floor").id
    feet = [int(m.site_bodyid[m.site(s).id]) for s in world.info.foot_sensors[:2]]   # left, right
    foot_of = {g: i for i, b in enumerate(feet) for g in range(m.ngeom) if m.geom_bodyid[g] == b}
    pos_adr = int(m.sensor_adr[m.sensor("torso_pos").id])
    desired = np.empty((n, J))
    cmds = np.empty((n, J))
    q = np.empty((n * ns, J))
    tau = np.empty((n * ns, J))
    load = np.zeros((n * ns, 2))              # contact normal force per foot (N)
    slip = np.full((n * ns, 2), np.nan)       # force-weighted horizontal speed at its contact points
    slip_fwd = np.full((n * ns, 2), np.nan)   # ... its component along the torso's heading (signed)
    f6 = np.zeros(6)
    v6 = np.zeros(6)
    torso = None
    for k in range(n):
        des, _ = tr.player.segment(1)
        c = tr.servo.commands(des, tr.command, tr.noise.block(tr.k, 1))
        desired[k], cmds[k] = des[0], c[0]
        for s in range(ns):
            d.ctrl[world.act_ids] = c[0]
            mujoco.mj_step(m, d)
            i = k * ns + s
            # after mj_step, positions, forces, contacts and sensors are those of the state
            # the step started from (as in the world's observations)
            q[i] = d.qpos[world.qadr]
            tau[i] = d.actuator_force[world.act_ids]
            num = np.zeros(2)
            numf = np.zeros(2)
            R = d.xmat[world.torso_id]
            hx, hy = R[0], R[3]                   # the torso's x axis (forward), horizontal part
            hn = math.hypot(hx, hy) or 1.0
            for ci in range(d.ncon):
                con = d.contact[ci]
                g1, g2 = int(con.geom1), int(con.geom2)
                other = g2 if g1 == floor else g1 if g2 == floor else None
                fi = foot_of.get(other)
                if fi is None:
                    continue
                mujoco.mj_contactForce(m, d, ci, f6)
                fn = abs(f6[0])
                b = feet[fi]
                mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, b, v6, 0)
                vp = v6[3:] + np.cross(v6[:3], con.pos - d.xpos[b])
                load[i, fi] += fn
                num[fi] += fn * math.hypot(vp[0], vp[1])
                numf[fi] += fn * (vp[0] * hx + vp[1] * hy) / hn
            for fi in range(2):
                if load[i, fi] > 0:
                    slip[i, fi] = num[fi] / load[i, fi]
                    slip_fwd[i, fi] = numf[fi] / load[i, fi]
            torso = d.sensordata[pos_adr:pos_adr + 3].copy()
        tr.command, tr.desired = c[-1], des[-1]
        tr.k += 1
    return {"desired": desired, "cmd": cmds, "q": q, "tau": tau, "load": load, "slip": slip, "slip_fwd": slip_fwd,
            "torso": torso}


def analyse(world, skill, recs, walk_s: float) -> dict:
    """Per-joint figures over the recorded runs."""
    robot = world.robot
    names = list(world.joint_names)
    idx = {j: names.index(j) for j, _ in PITCH}
    cyc, ns, dt = world.cycle, world.nstep, world.timestep
    T, _, W, _ = skill.arrays(names)
    period = int(round(sum(W) / cyc))                       # control cycles per gait cycle (16)
    kf_cycles = [int(round(w / cyc)) for w in W]
    n = int(round(walk_s / cyc))
    g0 = int(math.ceil(STEADY_FROM_S / cyc / period))
    g1 = n // period
    steady = slice(g0 * period, g1 * period)
    max_t = robot.control.max_torque
    cap = np.array([j.max_speed for j in robot.joints]) * cyc          # rad per control cycle
    out = {"steady_window_s": [g0 * period * cyc, g1 * period * cyc], "gait_cycles_per_run": g1 - g0,
           "control_cycles_per_gait_cycle": period, "joints": {}}
    # torque over the whole walk (every physics step)
    tau = np.stack([r["tau"] for r in recs])                           # runs, steps, J
    at_lim = np.abs(tau) >= 0.999 * max_t
    out["any_joint_at_limit_fraction_of_steps"] = float(np.mean(at_lim.any(axis=2)))
    out["joints_at_limit_fraction"] = {names[j]: round(float(at_lim[:, :, j].mean()), 5)
                                       for j in range(len(names)) if at_lim[:, :, j].any()}
    for j, label in PITCH:
        a = idx[j]
        moves = np.array([T[k, a] - T[k - 1, a] for k in range(len(T))])   # keyframe k asks T[k] - T[k-1]
        allow = [math.degrees(cap[a]) * kc for kc in kf_cycles]
        dcmd = np.stack([np.diff(r["cmd"][:, a]) for r in recs])[:, steady.start - 1:steady.stop - 1]
        at_cap = np.abs(dcmd) >= cap[a] * (1 - 1e-9)
        # keyframes still at the cap on their last cycle: the command never got to the target
        last = [sum(kf_cycles[:k + 1]) - 1 for k in range(len(kf_cycles))]
        short = []
        for r in recs:
            dc = np.abs(np.diff(r["cmd"][:, a]))
            for g in range(g0, g1):
                for lk in last:
                    k = g * period + lk
                    short.append(dc[k - 1] >= cap[a] * (1 - 1e-9))
        swing_des, swing_cmd, swing_q, offs, lags_c, lags_d = [], [], [], [], [], []
        for r in recs:
            qd = np.degrees(r["q"][:, a])
            cd = np.degrees(r["cmd"][:, a])
            dd = r["desired"][:, a]
            for g in range(g0, g1):
                s = slice(g * period, (g + 1) * period)
                swing_des.append(np.ptp(dd[s]))
                swing_cmd.append(np.ptp(cd[s]))
                swing_q.append(np.ptp(qd[s.start * ns:s.stop * ns]))
            cs = np.repeat(cd[steady], ns)
            ds = np.repeat(dd[steady], ns)
            qs = qd[steady.start * ns:steady.stop * ns]
            offs.append(float(np.mean(qs - cs)))
            lags_c.append(_lag(cs, qs))
            lags_d.append(_lag(ds, qs))
        pk = np.abs(tau[:, :, a]).max(axis=1) / max_t
        out["joints"][j] = {
            "label": label,
            "keyframe_targets_deg": [round(float(v), 2) for v in T[:, a]],
            "keyframe_moves_deg": [round(float(v), 2) for v in moves],
            "largest_move_deg": round(float(np.abs(moves).max()), 2),
            "cap_allows_per_keyframe_deg": round(float(allow[0]), 2),
            "largest_move_over_cap": round(float(np.abs(moves).max() / allow[0]), 3),
            "keyframes_over_cap": int(sum(abs(mv) > al for mv, al in zip(moves, allow))),
            "fraction_cycles_at_cap": float(at_cap.mean()),
            "fraction_keyframes_ending_at_cap": float(np.mean(short)),
            "swing_keyframes_deg": float(np.mean(swing_des)),
            "swing_command_deg": float(np.mean(swing_cmd)),
            "swing_achieved_deg": float(np.mean(swing_q)),
            "swing_achieved_over_command": float(np.mean(swing_q) / np.mean(swing_cmd)),
            "mean_offset_achieved_minus_command_deg": float(np.mean(offs)),
            "lag_vs_command_ms": float(np.mean(lags_c) * dt * 1000),
            "lag_vs_keyframe_target_ms": float(np.mean(lags_d) * dt * 1000),
            "peak_torque_over_limit_max": float(pk.max()),
            "peak_torque_over_limit_mean": float(pk.mean()),
            "fraction_steps_at_torque_limit": float(at_lim[:, :, a].mean()),
        }
    # feet: flight, support, slip (stance foot = the one bearing more load)
    load = np.concatenate([r["load"] for r in recs])
    slip = np.concatenate([r["slip"] for r in recs])
    loaded = load > SLIP_LOAD_N
    anyl = loaded.any(axis=1)
    st = np.argmax(load, axis=1)
    ss = slip[np.arange(len(st)), st][anyl]
    sf = np.concatenate([r["slip_fwd"] for r in recs])[np.arange(len(st)), st][anyl]
    tot = load.sum(axis=1)
    allslip = np.nansum(np.nan_to_num(slip) * load, axis=1)
    out["feet"] = {
        "no_foot_loaded_fraction_of_steps": float(np.mean(~anyl)),
        "no_contact_fraction_of_steps": float(np.mean(tot <= 0)),
        "double_support_fraction_of_steps": float(np.mean(loaded.all(axis=1))),
        "stance_slip_mps_mean": float(np.mean(ss)),
        "stance_slip_mps_median": float(np.median(ss)),
        "stance_slip_fraction_over_0.05mps": float(np.mean(ss > SLIP_FAST)),
        "stance_slip_along_heading_mps_mean": float(np.mean(sf)),
        "slip_force_weighted_mps": float(allslip[tot > 0].sum() / tot[tot > 0].sum()),
    }
    return out


def _lag(x, y) -> int:
    """Physics steps L in 0..LAG_MAX maximising the correlation of x[t] with y[t + L]."""
    x = x - x.mean()
    y = y - y.mean()
    n = len(x)
    best, arg = -np.inf, 0
    for L in range(LAG_MAX + 1):
        c = float(np.dot(x[:n - L], y[L:])) / (n - L)
        if c > best:
            best, arg = c, L
    return arg


# -- outputs --------------------------------------------------------------------------------------

def figure(path: Path, figs: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(figs), 3, figsize=(13, 3.4 * len(figs)), squeeze=False)
    for row, (walk, f) in enumerate(figs.items()):
        for col, j in enumerate(("llj3", "llj4", "llj5")):
            ax = axes[row][col]
            t = f["t_cycle"] * 1000
            ax.step(t, f["desired"][j], where="post", color="0.6", lw=1.2, label="keyframe target")
            ax.step(t, f["cmd"][j], where="post", color="tab:red", lw=1.2, label="command (rate-capped, noisy)")
            ax.plot(f["t_step"] * 1000, f["q"][j], color="tab:blue", lw=1.5, label="achieved angle")
            ax.set_title(f"{walk}: {dict(PITCH)[j]} ({j})", fontsize=10)
            ax.set_xlabel("ms (two 320 ms gait cycles)")
            ax.set_ylabel("deg")
            ax.grid(alpha=0.3)
            if row == 0 and col == 0:
                ax.legend(fontsize=8, loc="best")
    fig.suptitle("Commanded vs achieved joint angles (first held-out run, walk time "
                 f"{FIG_FROM_S:.2f}-{FIG_FROM_S + 0.64:.2f} s)", fontsize=11)
    fig.tight_layout()
    save_figure(fig, path)             # atomic, and closes the figure


def fmt(v, p=3):
    return f"{v:.{p}f}"


def markdown(res: dict) -> str:
    L = [f"# Issue 9: what limits the optimised walks ({res['runs']} held-out noisy runs, seed {res['seed']})", "",
         f"`{res['command']}` ({res['wall_seconds']:.0f} s wall; commit {res['commit']}). Runs: "
         f"`skilldsl evaluate --runs {res['runs']} --seed {res['seed']}`'s seeds. Joint figures from replays of the "
         f"runs that did not fall (each replay ends at run_many's torso position exactly), over the steady "
         f"stretch (walk time {res['walks'][0]['tracking']['steady_window_s'][0]:.2f}-"
         f"{res['walks'][0]['tracking']['steady_window_s'][1]:.2f} s); torque over the whole 15 s walk, "
         f"every 5 ms physics step. The rate cap allows {res['cap_deg_per_keyframe']:.1f} deg per 80 ms keyframe.", ""]
    for w in res["walks"]:
        b = w["variants"]["base"]
        tk = w["tracking"]
        L += [f"## {w['skill']}: {fmt(b['speed_mps'])} ({fmt(b['speed_se'])}) m/s, paper {w['paper_mps']} m/s "
              f"({100 * b['speed_mps'] / w['paper_mps']:.0f}%); {b['falls']} of {w['runs']} fell, "
              f"{b['veers_45deg']} veered", "",
              f"Torque: {fmt(b['saturation_s'], 2)} ({fmt(b['saturation_s_se'], 2)}) s of 15 s with a servo at its "
              f"limit (RunResult.saturation_s, per 20 ms cycle); any joint at the limit in "
              f"{100 * tk['any_joint_at_limit_fraction_of_steps']:.1f}% of physics steps (most: "
              + ", ".join(f"{j} {100 * f:.1f}%" for j, f in sorted(tk["joints_at_limit_fraction"].items(),
                                                              key=lambda kv: -kv[1])[:4])
              + f"). Feet: flight "
              f"{100 * b['flight_fraction']:.1f}% of cycles (RunResult.flight_fraction), no foot loaded "
              f"(> {SLIP_LOAD_N:g} N) {100 * tk['feet']['no_foot_loaded_fraction_of_steps']:.1f}% of steps, double "
              f"support {100 * tk['feet']['double_support_fraction_of_steps']:.1f}%; stance-foot slip "
              f"{fmt(tk['feet']['stance_slip_mps_mean'])} m/s mean (median {fmt(tk['feet']['stance_slip_mps_median'])}"
              f", over {SLIP_FAST} m/s in {100 * tk['feet']['stance_slip_fraction_over_0.05mps']:.0f}% of loaded "
              f"steps; force-weighted over all contacts {fmt(tk['feet']['slip_force_weighted_mps'])} m/s; along the "
              f"torso's heading {tk['feet']['stance_slip_along_heading_mps_mean']:+.3f} m/s mean).", "",
              "| joint | keyframe moves (deg) | largest / cap | cycles at cap | keyframes ending at cap | swing: "
              "keyframes / command / achieved (deg) | achieved / command | offset (deg) | lag vs command (ms) | "
              "peak torque / limit (max, mean) | steps at limit |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
        for j, jd in tk["joints"].items():
            L.append(f"| {jd['label']} | {', '.join(f'{v:+.1f}' for v in jd['keyframe_moves_deg'])} | "
                     f"{jd['largest_move_over_cap']:.2f} | {100 * jd['fraction_cycles_at_cap']:.0f}% | "
                     f"{100 * jd['fraction_keyframes_ending_at_cap']:.0f}% | {jd['swing_keyframes_deg']:.1f} / "
                     f"{jd['swing_command_deg']:.1f} / {jd['swing_achieved_deg']:.1f} | "
                     f"{jd['swing_achieved_over_command']:.2f} | {jd['mean_offset_achieved_minus_command_deg']:+.1f} | "
                     f"{jd['lag_vs_command_ms']:.0f} | {jd['peak_torque_over_limit_max']:.2f}, "
                     f"{jd['peak_torque_over_limit_mean']:.2f} | {100 * jd['fraction_steps_at_torque_limit']:.1f}% |")
        L += ["", "Ablations of the same parameters (paired over the same seeds; not re-optimised):", "",
              "| variant | speed m/s | minus base | falls | veered | saturation s | flight |",
              "|---|---|---|---|---|---|---|"]
        for name, v in w["variants"].items():
            dd = "" if name == "base" else f"{v['diff_mps']:+.3f} ({fmt(v['diff_se'])})"
            L.append(f"| {name} | {fmt(v['speed_mps'])} ({fmt(v['speed_se'])}) | {dd} | {v['falls']} | "
                     f"{v['veers_45deg']} | {fmt(v['saturation_s'], 2)} | {100 * v['flight_fraction']:.1f}% |")
        L.append("")
    L += ["Variants: " + "; ".join(f"*{k}*: {v}" for k, v in VARIANT_NOTE.items()) + ".", "",
          "Columns: *keyframe moves*, the target change each of the 4 keyframes asks (T[k] - T[k-1], cyclic); "
          "*largest / cap*, the largest against the 28.1 deg the cap allows in 80 ms; *cycles at cap*, control "
          "cycles of the steady stretch in which the command moved the full cap; *keyframes ending at cap*, "
          "keyframes whose last cycle still moved at the cap (target not reached in 80 ms); *swing*, peak-to-peak "
          "per 320 ms gait cycle; *offset*, mean achieved minus command; *lag*, the shift maximising the "
          "correlation of the command with the achieved angle.", "", "## Conclusion", "", res["conclusion"], ""]
    return "\n".join(L)


def conclude(res: dict) -> str:
    """The conclusion, worded from the numbers: one line per limit, both walks (front / back)."""
    W = res["walks"]
    names = " / ".join(w["skill"] for w in W)

    def both(fn, sep=" / "):
        return sep.join(fn(w) for w in W)

    def d(v):
        return f"{v['diff_mps']:+.3f} ({v['diff_se']:.3f})"

    def gain(name):
        gains = [w["variants"][name]["diff_mps"] > 2 * w["variants"][name]["diff_se"] for w in W]
        return "makes neither found gait faster" if not any(gains) else "makes " + " and ".join(
            w["skill"] for w, g in zip(W, gains) if g) + " faster"

    def capj(w):
        jt = w["tracking"]["joints"]
        return jt[max(jt, key=lambda j: jt[j]["fraction_cycles_at_cap"])]

    def trk(w):
        jt = w["tracking"]["joints"]
        return jt[min(jt, key=lambda j: jt[j]["swing_achieved_over_command"])]

    sign = lambda w: 1 if w["task"] == "walk_front" else -1
    slower = [n for n in W[0]["variants"] if n != "base" and all(
        w["variants"][n]["diff_mps"] < -2 * w["variants"][n]["diff_se"] for w in W)]
    lines = [
        f"- Shortfall ({names}): " + both(lambda w: f"{w['variants']['base']['speed_mps']:.3f} of "
                                          f"{w['paper_mps']} m/s ({100 * w['variants']['base']['speed_mps'] / w['paper_mps']:.0f}%)") + ".",
        "- Torque: a servo is at its limit " + both(lambda w: f"{w['variants']['base']['saturation_s']:.2f}") +
        " s of 15 s (per physics step: " + both(lambda w: f"{100 * w['tracking']['any_joint_at_limit_fraction_of_steps']:.1f}%") +
        "); doubling the limit, " + both(lambda w: d(w["variants"]["torque x2"])) + f" m/s, {gain('torque x2')}.",
        "- Rate cap: the most capped joint's command (" + both(lambda w: capj(w)["label"]) + ") moves at the cap in " +
        both(lambda w: f"{100 * capj(w)['fraction_cycles_at_cap']:.0f}%") + " of steady cycles, the keyframes asking up to " +
        both(lambda w: f"{capj(w)['largest_move_over_cap']:.2f}") + f"x the {res['cap_deg_per_keyframe']:.1f} deg it allows per "
        "keyframe, so it is commanded a swing of " + both(lambda w: f"{capj(w)['swing_command_deg']:.1f}") +
        " deg of the keyframes' " + both(lambda w: f"{capj(w)['swing_keyframes_deg']:.1f}") + "; doubling the cap, " +
        both(lambda w: d(w["variants"]["speed cap x2"]) + f" m/s with {w['variants']['speed cap x2']['falls']} falls") + ".",
        "- Soft servo: the worst-tracked joint (" + both(lambda w: trk(w)["label"]) + ") achieves " +
        both(lambda w: f"{100 * trk(w)['swing_achieved_over_command']:.0f}%") + " of its commanded swing, lags up to " +
        both(lambda w: f"{max(j['lag_vs_command_ms'] for j in w['tracking']['joints'].values()):.0f}") +
        " ms; the stiff servo, " + both(lambda w: d(w["variants"]["stiff servo (0.5 deg noise)"]) +
                                        f" m/s with {w['variants']['stiff servo (0.5 deg noise)']['falls']} falls") + ".",
        "- Contact: no foot on the ground " + both(lambda w: f"{100 * w['variants']['base']['flight_fraction']:.0f}%") +
        " of cycles; the stance foot slides at " + both(lambda w: f"{w['tracking']['feet']['stance_slip_mps_median']:.3f}") +
        " m/s median (" + both(lambda w: f"{sign(w) * w['tracking']['feet']['stance_slip_along_heading_mps_mean']:+.3f}") +
        " m/s mean along the direction of travel); doubling friction, " +
        both(lambda w: d(w["variants"]["friction x2"]) + f" m/s with {w['variants']['friction x2']['falls']} falls") + ".",
        "- The ablations are the sensitivity of the gaits found on the installed servo, not re-optimised limits "
        "(slower on both walks, beyond 2 standard errors: " + (", ".join(slower) or "none") + "); what a gait "
        "re-optimised under a changed servo or contact would reach is not measured here.",
    ]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--out", default="runs/issue9-limits")
    ap.add_argument("--conclusion", help="a file whose text replaces the generated conclusion in limits.md")
    a = ap.parse_args()
    t0 = time.perf_counter()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = evaluation_seeds(a.seed, a.runs)
    worlds = {name: make_world(name) for name in VARIANTS}
    base_world = worlds["base"]
    commit = git_commit() or "unknown"
    cap_deg = math.degrees(base_world.robot.control.max_speed * 0.08)
    res = {"runs": a.runs, "seed": a.seed, "seeds": seeds, "commit": commit, "python": platform.python_version(),
           "mujoco": mujoco.__version__, "cap_deg_per_keyframe": cap_deg, "variant_notes": VARIANT_NOTE,
           "command": f"python docs/results/issue9/limits.py --runs {a.runs} --seed {a.seed} --out {a.out}",
           "walks": []}
    figs = {}
    for w in WALKS:
        task, x, skills = load_walk(w)
        plan = task.plan()
        secs = task.seconds
        wres = {**w, "runs": a.runs, "plan": plan, "variants": {}}
        per = {}
        for name in VARIANTS:
            rs = run_many(worlds[name], skills, plan, seeds, recover=task.recover, measure_from=1, at=task.start_at)
            per[name] = rs
            wres["variants"][name] = summarise(task, rs, secs)
        # the base variant is what the task itself measures
        ev = task.evaluate_many(x, seeds)
        assert [e.fitness for e in ev] == [task.score(r) for r in per["base"]], "base differs from the task"
        bv = np.array(wres["variants"]["base"]["per_run_mps"])
        for name in VARIANTS[1:]:
            dv = np.array(wres["variants"][name]["per_run_mps"]) - bv
            wres["variants"][name]["diff_mps"] = float(dv.mean())
            wres["variants"][name]["diff_se"] = se(dv)
        # replays of the base runs that did not fall
        recs, used = [], []
        for s, r in zip(seeds, per["base"]):
            if r.fell:
                continue
            rec = record(base_world, skills, plan, s, w["skill"], at=task.start_at)
            if not np.array_equal(rec["torso"], r.final_pos):
                raise SystemExit(f"{w['skill']} seed {s}: the replay ended at {rec['torso']}, run_many at {r.final_pos}")
            recs.append(rec)
            used.append(s)
        wres["replayed_runs"] = len(recs)
        wres["tracking"] = analyse(base_world, skills[w["skill"]], recs, plan[1][1])
        # figure data: two gait cycles of the first replay
        r0 = recs[0]
        c0 = int(round(FIG_FROM_S / base_world.cycle))
        nc = 2 * wres["tracking"]["control_cycles_per_gait_cycle"]
        ns = base_world.nstep
        names = list(base_world.joint_names)
        figs[w["skill"]] = {
            "t_cycle": np.arange(nc + 1) * base_world.cycle,
            "t_step": (np.arange(nc * ns) + 1) * base_world.timestep,
            "desired": {j: np.append(r0["desired"][c0:c0 + nc, names.index(j)], r0["desired"][c0 + nc - 1, names.index(j)])
                        for j in ("llj3", "llj4", "llj5")},
            "cmd": {j: np.degrees(np.append(r0["cmd"][c0:c0 + nc, names.index(j)], r0["cmd"][c0 + nc - 1, names.index(j)]))
                    for j in ("llj3", "llj4", "llj5")},
            "q": {j: np.degrees(r0["q"][c0 * ns:(c0 + nc) * ns, names.index(j)]) for j in ("llj3", "llj4", "llj5")},
        }
        res["walks"].append(wres)
    res["wall_seconds"] = time.perf_counter() - t0
    res["conclusion"] = Path(a.conclusion).read_text().strip() if a.conclusion else conclude(res)
    atomic_write(out / "limits.json", json.dumps(res, indent=1) + "\n")
    atomic_write(out / "limits.md", markdown(res))
    figure(out / "limits.png", figs)
    print(markdown(res))


if __name__ == "__main__":
    main()
