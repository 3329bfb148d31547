"""Issue 9: what limits the installed side walk, Side_L (library/skills/side.skill, its installed
parameters) on its own task, walk_side, measured on the held-out runs of
`skilldsl evaluate --runs N --seed S`, as limits.py does for the forward and back walks.

    nice -n 15 python docs/results/issue9/side_limits.py --runs 30 --seed 7 --out docs/results/issue9/side-limits

The task: Stand 0.5 s, Side_L 5 s (measured: metres sideways to the left, along the starting
heading's left), then Stand 2 s and WalkFront_S 2 s; a fall anywhere costs 3 m. Speeds are the
task's score / 5 s. The methods are limits.py's, imported from it (its record, analyse,
summarise, make_world and variants):

1. torque: RunResult.saturation_s, and the fraction of physics steps with a servo at its limit,
   per joint;
2. the rate limit: per leg roll and pitch joint, the move each keyframe asks for (keyframe
   targets' difference) against what the speed cap allows in that keyframe's wait (Side_L's
   waits are not whole 20 ms cycles, so each cycle's keyframe is the player's own
   `keyframe_at`), the fraction of steady control cycles in which the command moves at the cap
   (overall and per keyframe) and of keyframes whose last cycle still moves at the cap;
3. tracking: commanded vs achieved swing per 14-cycle window (280 ms; the gait cycle is 277 ms),
   offset and lag;
4. foot contact: flight fraction and the stance foot's slip, also along the direction of travel
   (the torso's left, horizontal; measured by a hook after each physics step of limits.record);
5. ablations of the same values: torque x2, speed cap x2, both, the stiff league servo (0.5 and
   0.2 deg command noise), friction x2: score and falls over the same seeds (paired differences).

The base variant is checked against task.evaluate_many and against the `skilldsl evaluate`
command itself (run once, --format json). Replays are of the runs that did not fall in the
Stand or the side walk; each is checked to end at the torso position run_many reports for the
plan cut after the side walk, whose sideways metres equal the full plan's. Writes
side_limits.json, side_limits.md and side_limits.png into --out.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import mujoco

from skilldsl.provenance import git_commit
from skilldsl.files import atomic_write
from skilldsl.tasks.score_outputs import save_figure
from skilldsl.optimize.harness import evaluation_seeds
from skilldsl.resources import library_path
from skilldsl.runtime import run_many
from skilldsl.runtime.player import KeyframePlayer
from skilldsl.tasks import make_task

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]


def _limits():
    spec = importlib.util.spec_from_file_location("issue9_limits", HERE / "limits.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


L = _limits()
se = L.se

SKILL, TASK, PAPER_MPS = "Side_L", "walk_side", 0.62
SKILL_FILE = library_path("skills", "side.skill")
JOINTS = [("llj2", "L hip roll"), ("llj6", "L ankle roll"), ("rlj2", "R hip roll"), ("rlj6", "R ankle roll"),
          ("llj3", "L hip pitch"), ("llj4", "L knee"), ("llj5", "L ankle pitch"),
          ("rlj3", "R hip pitch"), ("rlj4", "R knee"), ("rlj5", "R ankle pitch")]
FIG_JOINTS = ("llj2", "rlj2", "llj3", "llj4")
FIG_FROM_S = 3.0             # s into the side walk where the figure's two gait cycles start
NEAR_BOUND = 0.05            # a parameter within this share of its RANGE of an end is "at the bound"


# -- replay: limits.record, plus the slip along the direction of travel --------------------------

class _LeftSlip:
    """Stands in for limits.py's `mujoco` during one limits.record call: every name is mujoco's,
    but mj_step, after the real step, also measures each foot's force-weighted speed at its floor
    contacts along the torso's left (the heading turned 90 deg in the horizontal plane: the
    direction the task scores), the same way record measures it along the heading."""

    def __init__(self, world):
        m = world.model
        self.world = world
        self.floor = m.geom("floor").id
        self.feet = [int(m.site_bodyid[m.site(s).id]) for s in world.info.foot_sensors[:2]]
        self.foot_of = {g: i for i, b in enumerate(self.feet) for g in range(m.ngeom) if m.geom_bodyid[g] == b}
        self.rows = []
        self._f6, self._v6 = np.zeros(6), np.zeros(6)

    def __getattr__(self, name):
        return getattr(mujoco, name)

    def mj_step(self, m, d):
        mujoco.mj_step(m, d)
        R = d.xmat[self.world.torso_id]
        lx, ly = -R[3], R[0]
        hn = math.hypot(lx, ly) or 1.0
        num, den = np.zeros(2), np.zeros(2)
        for ci in range(d.ncon):
            con = d.contact[ci]
            g1, g2 = int(con.geom1), int(con.geom2)
            fi = self.foot_of.get(g2 if g1 == self.floor else g1 if g2 == self.floor else None)
            if fi is None:
                continue
            mujoco.mj_contactForce(m, d, ci, self._f6)
            b = self.feet[fi]
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, b, self._v6, 0)
            vp = self._v6[3:] + np.cross(self._v6[:3], con.pos - d.xpos[b])
            fn = abs(self._f6[0])
            num[fi] += fn * (vp[0] * lx + vp[1] * ly) / hn
            den[fi] += fn
        self.rows.append(np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan))


def record(world, skills, plan, seed, at):
    hook = _LeftSlip(world)
    real, L.mujoco = L.mujoco, hook
    try:
        rec = L.record(world, skills, plan, seed, SKILL, at=at)
    finally:
        L.mujoco = real
    rec["slip_left"] = np.array(hook.rows)
    if len(rec["slip_left"]) != len(rec["q"]):
        raise SystemExit(f"seed {seed}: the hook saw {len(rec['slip_left'])} physics steps, record {len(rec['q'])}")
    return rec


# -- analysis ------------------------------------------------------------------------------------

def analyse(world, skill, recs, walk_s):
    """limits.analyse over JOINTS, its keyframe figures replaced by ones from each cycle's own
    keyframe (the waits are not whole cycles), and the slip along the direction of travel."""
    saved = L.PITCH
    L.PITCH = JOINTS
    try:
        out = L.analyse(world, skill, recs, walk_s)
    finally:
        L.PITCH = saved
    names = list(world.joint_names)
    cyc = world.cycle
    T, _, W, _ = skill.arrays(names)
    n = int(round(walk_s / cyc))
    player = KeyframePlayer(names, cyc)
    player.start(skill, np.zeros(len(names)))
    kf = np.array([player.keyframe_at(k * cyc)[0] for k in range(n)])
    c0, c1 = (int(round(s / cyc)) for s in out["steady_window_s"])
    # keyframe instances wholly inside the steady stretch: (keyframe, first cycle, last cycle)
    starts = [0] + [k for k in range(1, n) if kf[k] != kf[k - 1]] + [n]
    inst = [(int(kf[a]), a, b - 1) for a, b in zip(starts[:-1], starts[1:]) if a >= c0 and b <= c1]
    K = len(W)
    out["keyframe_waits_s"] = [round(float(w), 4) for w in W]
    out["keyframe_cycles_mean"] = [float(np.mean([b - a + 1 for k, a, b in inst if k == i])) for i in range(K)]
    for j, _ in JOINTS:
        a = names.index(j)
        jd = out["joints"][j]
        cap = world.robot.joints[a].max_speed * cyc                        # rad per control cycle
        allow = [math.degrees(world.robot.joints[a].max_speed) * w for w in W]
        moves = np.array([T[k, a] - T[k - 1, a] for k in range(K)])
        ratio = [abs(mv) / al if al > 0 else math.inf for mv, al in zip(moves, allow)]
        at_cap = np.stack([np.abs(np.diff(r["cmd"][:, a], prepend=np.nan)) >= cap * (1 - 1e-9) for r in recs])
        by_kf = [float(at_cap[:, c0:c1][:, kf[c0:c1] == i].mean()) for i in range(K)]
        ending = [float(np.mean([at_cap[r, b] for r in range(len(recs)) for k, _, b in inst if k == i]))
                  for i in range(K)]
        for key in ("cap_allows_per_keyframe_deg", "largest_move_over_cap", "keyframes_over_cap",
                    "fraction_keyframes_ending_at_cap"):
            jd.pop(key, None)
        jd.update({
            "cap_allows_per_keyframe_deg": [round(v, 2) for v in allow],
            "move_over_allowed_per_keyframe": [round(v, 3) for v in ratio],
            "largest_move_over_allowed": round(max(ratio), 3),
            "keyframes_over_cap": int(sum(v > 1 for v in ratio)),
            "fraction_cycles_at_cap_by_keyframe": [round(v, 4) for v in by_kf],
            "fraction_keyframes_ending_at_cap": float(np.mean([at_cap[r, b] for r in range(len(recs))
                                                                for _, _, b in inst])),
            "fraction_keyframes_ending_at_cap_by_keyframe": [round(v, 4) for v in ending],
        })
    # the stance foot (the one bearing more load) along the direction of travel, loaded steps
    load = np.concatenate([r["load"] for r in recs])
    left = np.concatenate([r["slip_left"] for r in recs])
    anyl = (load > L.SLIP_LOAD_N).any(axis=1)
    st = np.argmax(load, axis=1)
    sl = left[np.arange(len(st)), st][anyl]
    out["feet"]["stance_slip_along_travel_mps_mean"] = float(np.mean(sl))
    out["feet"]["stance_slip_along_travel_mps_median"] = float(np.median(sl))
    return out


def stages(plan, falls):
    """The plan entry each fall time (s since the run started) lies in."""
    ends = np.cumsum([s for _, s in plan])
    names = [f"{i}:{n}" for i, (n, _) in enumerate(plan)]
    out = {n: 0 for n in names}
    for t in falls:
        out[names[min(int(np.searchsorted(ends, t, side="right")), len(plan) - 1)]] += 1
    return out


def summarise(task, rs, plan):
    s = L.summarise(task, rs, task.seconds)
    side = np.array([task.towards_side(r.lateral_m) for r in rs]) / task.seconds
    s["sideways_mps"] = float(side.mean())        # the gain alone, no fall cost
    s["sideways_mps_se"] = se(side)
    s["falls_by_entry"] = stages(plan, [t for r in rs for t in r.falls])
    s["runs_falling_in_side_walk"] = int(sum(any(plan[0][1] <= t < plan[0][1] + plan[1][1] for t in r.falls)
                                             for r in rs))
    return s


def cli_check(runs, seed, scores):
    """`skilldsl evaluate` on the same seeds (one worker): its mean and per-run figures."""
    cmd = ["skilldsl", "evaluate", "library/skills/side.skill", "--skill", SKILL, "--task", TASK,
           "--runs", str(runs), "--seed", str(seed)]
    p = subprocess.run([sys.executable, "-m", "skilldsl.cli", "evaluate", str(SKILL_FILE), *cmd[3:],
                        "--format", "json", "--workers", "1"], capture_output=True, text=True, cwd=ROOT)
    try:
        ev = json.loads(p.stdout)
    except json.JSONDecodeError:
        raise SystemExit(f"{' '.join(cmd)} gave no JSON (exit {p.returncode}):\n{p.stderr[-2000:]}")
    same = len(ev["per_run"]) == len(scores) and all(abs(a - b) <= 1e-9 for a, b in zip(ev["per_run"], scores))
    if not same:
        raise SystemExit(f"{' '.join(cmd)} differs from this script's base runs: {ev['per_run']} vs {scores}")
    return {"command": " ".join(cmd), "mean_m": ev["mean"], "stderr_m": ev["stderr"], "speed_mps": ev["speed_mps"],
            "falls": ev["falls"], "veers": ev["veers"], "flight_fraction": ev["flight_fraction"],
            "verdict": ev["verdict"], "per_run_equal_to_base": same}


# -- outputs ------------------------------------------------------------------------------------

def figure(path, f, gait_s):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(FIG_JOINTS), figsize=(4.2 * len(FIG_JOINTS), 3.4), squeeze=False)
    for ax, j in zip(axes[0], FIG_JOINTS):
        t = f["t_cycle"] * 1000
        ax.step(t, f["desired"][j], where="post", color="0.6", lw=1.2, label="keyframe target")
        ax.step(t, f["cmd"][j], where="post", color="tab:red", lw=1.2, label="command (rate-capped, noisy)")
        ax.plot(f["t_step"] * 1000, f["q"][j], color="tab:blue", lw=1.5, label="achieved angle")
        ax.set_title(f"{SKILL}: {dict(JOINTS)[j]} ({j})", fontsize=10)
        ax.set_xlabel(f"ms (two {1000 * gait_s:.0f} ms gait cycles)")
        ax.set_ylabel("deg")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8, loc="best")
    fig.suptitle(f"Side_L: commanded vs achieved joint angles (first held-out run, side-walk time "
                 f"{FIG_FROM_S:.2f}-{FIG_FROM_S + 2 * gait_s:.2f} s)", fontsize=11)
    fig.tight_layout()
    save_figure(fig, path)             # atomic, and closes the figure


def fig_data(world, rec, gait_s):
    names = list(world.joint_names)
    c0 = int(round(FIG_FROM_S / world.cycle))
    nc = int(math.ceil(2 * gait_s / world.cycle))
    ns = world.nstep
    pick = lambda a, j: np.append(a[c0:c0 + nc, names.index(j)], a[c0 + nc - 1, names.index(j)])
    return {"t_cycle": np.arange(nc + 1) * world.cycle, "t_step": (np.arange(nc * ns) + 1) * world.timestep,
            "desired": {j: pick(rec["desired"], j) for j in FIG_JOINTS},
            "cmd": {j: np.degrees(pick(rec["cmd"], j)) for j in FIG_JOINTS},
            "q": {j: np.degrees(rec["q"][c0 * ns:(c0 + nc) * ns, names.index(j)]) for j in FIG_JOINTS}}


def capj(res):
    jt = res["tracking"]["joints"]
    return jt[max(jt, key=lambda j: jt[j]["fraction_cycles_at_cap"])]


def markdown(res):
    b = res["variants"]["base"]
    tk = res["tracking"]
    ft = tk["feet"]
    f3 = lambda v: f"{v:.3f}"
    W = tk["keyframe_waits_s"]
    L_ = [f"# Issue 9: what limits the side walk Side_L ({res['runs']} held-out noisy runs, seed {res['seed']})", "",
          f"`{res['command']}` ({res['wall_seconds']:.0f} s wall; commit {res['commit']}). Skill: Side_L of "
          f"library/skills/side.skill, installed parameters; task walk_side (plan "
          + ", ".join(f"{n} {s:g} s" for n, s in res["plan"]) + "; the side walk measured; a fall costs 3 m). "
          f"Runs: `skilldsl evaluate --runs {res['runs']} --seed {res['seed']}`'s seeds; the base variant equals "
          f"task.evaluate_many and `{res['cli']['command']}` run by the script ({res['cli']['mean_m']:.3f} +- "
          f"{res['cli']['stderr_m']:.3f} m, {res['cli']['speed_mps']:.3f} m/s, {res['cli']['falls']} fell). Joint "
          f"figures from replays of the {res['replayed_runs']} runs that did not fall in the side walk (each ends at "
          f"run_many's torso position exactly), over the steady stretch (side-walk time "
          f"{tk['steady_window_s'][0]:.2f}-{tk['steady_window_s'][1]:.2f} s, {tk['gait_cycles_per_run']} windows "
          f"of 14 cycles a run); torque over the whole 5 s side walk, every 5 ms physics step. Keyframe waits "
          + ", ".join(f"{1000 * w:.1f}" for w in W) + f" ms (gait cycle {1000 * sum(W):.0f} ms; "
          + ", ".join(f"{c:.1f}" for c in tk["keyframe_cycles_mean"]) + " control cycles on average); the cap "
          f"allows {res['cap_deg_per_s']:.0f} deg/s, so " + ", ".join(f"{res['cap_deg_per_s'] * w:.1f}" for w in W)
          + " deg in each.", "",
          f"## Side_L: {f3(b['speed_mps'])} ({f3(b['speed_se'])}) m/s, paper {PAPER_MPS} m/s "
          f"({100 * b['speed_mps'] / PAPER_MPS:.0f}%); {b['falls']} of {res['runs']} fell, {b['veers_45deg']} veered", "",
          f"Torque: {b['saturation_s']:.2f} ({b['saturation_s_se']:.2f}) s of 5 s with a servo at its limit "
          f"(RunResult.saturation_s, per 20 ms cycle); any joint at the limit in "
          f"{100 * tk['any_joint_at_limit_fraction_of_steps']:.1f}% of physics steps ("
          + (", ".join(f"{j} {100 * f:.1f}%" for j, f in sorted(tk["joints_at_limit_fraction"].items(),
                                                               key=lambda kv: -kv[1])[:4]) or "none")
          + f"). Feet: flight {100 * b['flight_fraction']:.1f}% of cycles (RunResult.flight_fraction), no foot "
          f"loaded (> {L.SLIP_LOAD_N:g} N) {100 * ft['no_foot_loaded_fraction_of_steps']:.1f}% of steps, double "
          f"support {100 * ft['double_support_fraction_of_steps']:.1f}%; stance-foot slip "
          f"{f3(ft['stance_slip_mps_mean'])} m/s mean (median {f3(ft['stance_slip_mps_median'])}, over "
          f"{L.SLIP_FAST} m/s in {100 * ft['stance_slip_fraction_over_0.05mps']:.0f}% of loaded steps; "
          f"force-weighted over all contacts {f3(ft['slip_force_weighted_mps'])} m/s); along the direction of "
          f"travel (the torso's left) {ft['stance_slip_along_travel_mps_mean']:+.3f} m/s mean (median "
          f"{ft['stance_slip_along_travel_mps_median']:+.3f}), along the heading "
          f"{ft['stance_slip_along_heading_mps_mean']:+.3f} m/s mean.", "",
          "| joint | keyframe moves (deg) | move / cap allows, per keyframe | cycles at cap (per keyframe) | "
          "keyframes ending at cap | swing: keyframes / command / achieved (deg) | achieved / command | "
          "offset (deg) | lag vs command (ms) | peak torque / limit (max, mean) | steps at limit |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for j, jd in tk["joints"].items():
        L_.append(f"| {jd['label']} | {', '.join(f'{v:+.1f}' for v in jd['keyframe_moves_deg'])} | "
                  f"{', '.join(f'{v:.2f}' for v in jd['move_over_allowed_per_keyframe'])} | "
                  f"{100 * jd['fraction_cycles_at_cap']:.0f}% ("
                  + ", ".join(f"{100 * v:.0f}" for v in jd["fraction_cycles_at_cap_by_keyframe"]) + ") | "
                  f"{100 * jd['fraction_keyframes_ending_at_cap']:.0f}% | {jd['swing_keyframes_deg']:.1f} / "
                  f"{jd['swing_command_deg']:.1f} / {jd['swing_achieved_deg']:.1f} | "
                  f"{jd['swing_achieved_over_command']:.2f} | {jd['mean_offset_achieved_minus_command_deg']:+.1f} | "
                  f"{jd['lag_vs_command_ms']:.0f} | {jd['peak_torque_over_limit_max']:.2f}, "
                  f"{jd['peak_torque_over_limit_mean']:.2f} | {100 * jd['fraction_steps_at_torque_limit']:.1f}% |")
    L_ += ["", "Ablations of the same parameters (paired over the same seeds; not re-optimised). Score: the "
           "task's (sideways metres, minus 3 m a fall) / 5 s; sideways: the gain alone (in brackets, minus base).", "",
           "| variant | score m/s | minus base | sideways m/s | runs fell | falls by plan entry | veered | saturation s | flight |",
           "|---|---|---|---|---|---|---|---|---|"]
    for name, v in res["variants"].items():
        dd = "" if name == "base" else f"{v['diff_mps']:+.3f} ({v['diff_se']:.3f})"
        sd = "" if name == "base" else f" ({v['sideways_diff_mps']:+.3f})"
        where = ", ".join(f"{k.split(':')[1]} ({k.split(':')[0]}) {c}" for k, c in v["falls_by_entry"].items() if c)
        L_.append(f"| {name} | {f3(v['speed_mps'])} ({f3(v['speed_se'])}) | {dd} | {f3(v['sideways_mps'])}{sd} | "
                  f"{v['falls']} | {where or '-'} | {v['veers_45deg']} | {v['saturation_s']:.2f} | "
                  f"{100 * v['flight_fraction']:.1f}% |")
    pb = res["params_at_bounds"]
    L_ += ["", "Parameters within 5% of an end of their RANGE: " + (", ".join(
        f"{p['name']} {p['value']:g} (RANGE {p['lo']:g} {p['hi']:g})" for p in pb) or "none") + ".", "",
           "Variants: " + "; ".join(f"*{k}*: {v}" for k, v in L.VARIANT_NOTE.items()) + ".", "",
           "Columns: *keyframe moves*, the target change each of the 4 keyframes asks (T[k] - T[k-1], cyclic); "
           "*move / cap allows*, that against what the 6.14 rad/s cap allows in the keyframe's wait; *cycles at "
           "cap*, control cycles of the steady stretch in which the command moved the full cap (in brackets, "
           "within each keyframe, %); *keyframes ending at cap*, keyframes whose last cycle still moved at the cap "
           "(target not reached); *swing*, peak-to-peak per 14-cycle window; *offset*, mean achieved minus "
           "command; *lag*, the shift maximising the correlation of the command with the achieved angle.", "",
           "## Conclusion", "", res["conclusion"], ""]
    return "\n".join(L_)


def conclude(res):
    V = res["variants"]
    b, tk, ft = V["base"], res["tracking"], res["tracking"]["feet"]
    d = lambda n: (f"{V[n]['diff_mps']:+.3f} ({V[n]['diff_se']:.3f}) m/s with {V[n]['falls']} "
                   f"{'run' if V[n]['falls'] == 1 else 'runs'} falling")
    c = capj(res)
    trk = min(tk["joints"].values(), key=lambda j: j["swing_achieved_over_command"])
    over = max(tk["joints"].values(), key=lambda j: j["swing_achieved_over_command"])
    ask = max(tk["joints"].values(), key=lambda j: j["largest_move_over_allowed"])
    k_ask = int(np.argmax(ask["move_over_allowed_per_keyframe"]))
    pb = res["params_at_bounds"]
    faster = [n for n in V if n != "base" and V[n]["diff_mps"] > 2 * V[n]["diff_se"]]
    slower = [n for n in V if n != "base" and V[n]["diff_mps"] < -2 * V[n]["diff_se"]]
    return "\n".join([
        f"- Shortfall: {b['speed_mps']:.3f} of {PAPER_MPS} m/s ({100 * b['speed_mps'] / PAPER_MPS:.0f}%), "
        f"{b['falls']} of {res['runs']} fell.",
        f"- Torque: a servo is at its limit {b['saturation_s']:.2f} s of 5 s (per physics step: "
        f"{100 * tk['any_joint_at_limit_fraction_of_steps']:.1f}%); doubling the limit, {d('torque x2')}.",
        f"- Rate cap: the most capped joint's command ({c['label']}) moves at the cap in "
        f"{100 * c['fraction_cycles_at_cap']:.0f}% of steady cycles, its keyframes asking up to "
        f"{c['largest_move_over_allowed']:.2f}x what the cap allows in their waits; commanded swing "
        f"{c['swing_command_deg']:.1f} of the keyframes' {c['swing_keyframes_deg']:.1f} deg; doubling the cap, "
        f"{d('speed cap x2')}. The largest ask is {ask['label']}'s in keyframe {k_ask + 1} "
        f"({ask['largest_move_over_allowed']:.2f}x in {1000 * tk['keyframe_waits_s'][k_ask]:.0f} ms; "
        f"{100 * ask['fraction_keyframes_ending_at_cap_by_keyframe'][k_ask]:.0f}% of those keyframes end at the cap).",
        f"- Soft servo: the worst-tracked joint ({trk['label']}) achieves "
        f"{100 * trk['swing_achieved_over_command']:.0f}% of its commanded swing, {over['label']} "
        f"{100 * over['swing_achieved_over_command']:.0f}% (past its command); the largest lag "
        f"{max(j['lag_vs_command_ms'] for j in tk['joints'].values()):.0f} ms; the stiff servo, "
        f"{d('stiff servo (0.5 deg noise)')}.",
        f"- Contact: no foot on the ground {100 * b['flight_fraction']:.1f}% of cycles; the stance foot slides at "
        f"{ft['stance_slip_mps_median']:.3f} m/s median ({ft['stance_slip_along_travel_mps_mean']:+.3f} m/s mean "
        f"along the direction of travel); doubling friction, {d('friction x2')}.",
        f"- Beyond 2 standard errors, faster: {', '.join(faster) or 'none'}; slower: {', '.join(slower) or 'none'}. "
        "These are sensitivities of the gait found on the installed servo, not re-optimised limits.",
        "- Search box: " + (", ".join(f"{p['name']} = {p['value']:g} (RANGE {p['lo']:g} {p['hi']:g})" for p in pb)
                            or "no parameter") + f" within {100 * NEAR_BOUND:.0f}% of an end of its RANGE.",
    ])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=30, help="held-out runs (at least 2)")
    ap.add_argument("--seed", type=int, default=7, help="the seed of `skilldsl evaluate --seed`")
    ap.add_argument("--out", default="runs/issue9-side-limits")
    ap.add_argument("--conclusion", help="a file whose text replaces the generated conclusion in side_limits.md")
    a = ap.parse_args()
    if a.runs < 2:
        ap.error(f"--runs must be at least 2 (standard errors need two runs), not {a.runs}")
    if a.seed < 0:
        ap.error(f"--seed must be >= 0, not {a.seed}")
    conclusion = None
    if a.conclusion:
        try:
            conclusion = Path(a.conclusion).read_text(encoding="utf-8").strip()
        except (OSError, UnicodeDecodeError) as e:
            ap.error(f"cannot read --conclusion {a.conclusion}: {e}")
    out = Path(a.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        ap.error(f"cannot make --out {out}: {e.strerror or e}")
    t0 = time.perf_counter()
    seeds = evaluation_seeds(a.seed, a.runs)
    task, diags = make_task(TASK, str(SKILL_FILE), SKILL)
    if task is None:
        raise SystemExit("\n".join(map(str, diags)))
    sp = task.space()
    x = sp.mapping(sp.defaults)
    skills = task.compile_skills(x)
    plan, meas = task.plan(), task._measured()
    worlds = {name: L.make_world(name) for name in L.VARIANTS}
    base_world = worlds["base"]
    commit = git_commit() or "unknown"
    res = {"skill": SKILL, "task": TASK, "paper_mps": PAPER_MPS, "runs": a.runs, "seed": a.seed, "seeds": seeds,
           "commit": commit, "python": platform.python_version(), "mujoco": mujoco.__version__, "plan": plan,
           "cap_deg_per_s": math.degrees(base_world.robot.control.max_speed), "variant_notes": L.VARIANT_NOTE,
           "command": f"python docs/results/issue9/side_limits.py --runs {a.runs} --seed {a.seed} --out {a.out}",
           "params": dict(zip(sp.names, map(float, sp.defaults))),
           "params_at_bounds": [{"name": n, "value": float(v), "lo": float(lo), "hi": float(hi)}
                                for n, v, lo, hi in zip(sp.names, sp.defaults, sp.lower, sp.upper)
                                if min(v - lo, hi - v) <= NEAR_BOUND * (hi - lo)],
           "variants": {}}
    per, per_side = {}, {}
    for name in L.VARIANTS:
        per[name] = run_many(worlds[name], skills, plan, seeds, recover=task.recover, at=task.start_at, **meas)
        res["variants"][name] = summarise(task, per[name], plan)
        per_side[name] = [task.towards_side(r.lateral_m) / task.seconds for r in per[name]]
    scores = [task.score(r) for r in per["base"]]
    if [e.fitness for e in task.evaluate_many(x, seeds)] != scores:
        raise SystemExit("the base variant differs from task.evaluate_many")
    res["cli"] = cli_check(a.runs, a.seed, scores)
    bv = np.array(res["variants"]["base"]["per_run_mps"])
    for name in L.VARIANTS[1:]:
        dv = np.array(res["variants"][name]["per_run_mps"]) - bv
        res["variants"][name]["diff_mps"] = float(dv.mean())
        res["variants"][name]["diff_se"] = se(dv)
        ds = np.array(per_side[name]) - np.array(per_side["base"])
        res["variants"][name]["sideways_diff_mps"] = float(ds.mean())
        res["variants"][name]["sideways_diff_se"] = se(ds)
    # replays of the base runs that did not fall in the Stand or the side walk, checked against
    # run_many on the plan cut after the side walk (its sideways metres equal the full plan's)
    walk = plan[:2]
    cut = run_many(base_world, skills, walk, seeds, recover=task.recover, measure_from=1, at=task.start_at)
    recs = []
    for s, r, full in zip(seeds, cut, per["base"]):
        if r.fell:
            continue
        if r.lateral_m != full.lateral_m:
            raise SystemExit(f"seed {s}: the cut plan went {r.lateral_m} m sideways, the task's {full.lateral_m} m")
        rec = record(base_world, skills, walk, s, task.start_at)
        if not np.array_equal(rec["torso"], r.final_pos):
            raise SystemExit(f"seed {s}: the replay ended at {rec['torso']}, run_many at {r.final_pos}")
        recs.append(rec)
    if not recs:
        raise SystemExit("every run fell in the side walk: nothing to replay")
    res["replayed_runs"] = len(recs)
    res["tracking"] = analyse(base_world, skills[SKILL], recs, plan[1][1])
    gait_s = sum(res["tracking"]["keyframe_waits_s"])
    res["wall_seconds"] = time.perf_counter() - t0
    res["conclusion"] = conclusion or conclude(res)
    atomic_write(out / "side_limits.json", json.dumps(res, indent=1) + "\n")
    atomic_write(out / "side_limits.md", markdown(res))
    figure(out / "side_limits.png", fig_data(base_world, recs[0], gait_s), gait_s)
    print(markdown(res))


if __name__ == "__main__":
    main()
