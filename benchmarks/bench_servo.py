"""Our servo against the league's motor, on a one-joint test rig. Prints figures; not a test.

    python benchmarks/bench_servo.py [--png docs/img/servo_step.png] [--timestep 0.005]

The league's motor (rcssserver3d): each 20 ms cycle the agent sends a joint velocity; the motor
reaches it with at most 10 N m of torque, and the velocity is capped at 6.1395 rad/s. Teams run
a PD on top: velocity = K (target - angle). The *ideal league motor* below is exactly that: a
velocity command set once per cycle from the measured angle, K = 0.5 / cycle (each cycle asks
for half the remaining error; K x cycle near 1 rings), tracked by a very stiff velocity servo
clamped at 10 N m.

Ours (skilldsl.runtime.Servo + the world's actuators): the target moves at most max_speed x cycle
per cycle (the speed cap, applied to the target, open loop), and a MuJoCo position actuator
(force = kp (target - q) - kv qdot, clamped at +-10 N m) tracks it, with no Python per step.

Figures, for the profile's servo (and any `--also KP KV`) beside the ideal:
  step 30 deg  : time to come within 1 deg of a 30 deg step, no load (ideal: ~85 ms, speed-capped)
  static error : a knee holding half the body's weight (lever 5 cm: 1.13 N m)
  max load 2deg: the largest static load held within 2 deg
  at the limit : the error after 0.5 s under a 12 N m load (beyond the 10 N m limit: it yields)
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

RIG = """<mujoco>
  <option timestep="{dt}" integrator="implicitfast" gravity="0 0 {g}"/>
  <worldbody>
    <body name="link">
      <joint name="j" type="hinge" axis="0 1 0" armature="{arm}" damping="{damp}"/>
      <geom type="sphere" size="0.01" pos="{lever} 0 0" mass="{mass}" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <actuator>{act}</actuator>
</mujoco>"""


def _rig(kind, kp, kv, dt, mass, lever, g, ctl):
    import mujoco
    if kind == "ours":
        act = f'<position joint="j" kp="{kp}" kv="{kv}" forcerange="-{ctl.max_torque} {ctl.max_torque}"/>'
    else:   # ideal: velocity servo stiff enough to impose the commanded velocity (to 10 N m)
        act = f'<velocity joint="j" kv="2000" forcerange="-{ctl.max_torque} {ctl.max_torque}"/>'
    xml = RIG.format(dt=dt, g=g, arm=ctl.armature, damp=ctl.damping, lever=lever, mass=max(mass, 1e-4), act=act)
    m = mujoco.MjModel.from_xml_string(xml)
    return m, mujoco.MjData(m)


def respond(kind, kp, kv, ctl, *, target_deg, seconds, dt, mass=1e-4, lever=0.05, g=0.0):
    """(t, angle_deg) every physics step of a step to target_deg from 0."""
    import mujoco
    m, d = _rig(kind, kp, kv, dt, mass, lever, g, ctl)
    nstep = int(round(ctl.cycle / dt))
    target = math.radians(target_deg)
    cmd = 0.0
    max_step = ctl.max_speed * ctl.cycle
    K = 0.5 / ctl.cycle
    ts, qs = [], []
    for _ in range(int(round(seconds / ctl.cycle))):
        if kind == "ours":
            cmd = cmd + max(-max_step, min(max_step, target - cmd))
            d.ctrl[0] = cmd
        else:
            d.ctrl[0] = max(-ctl.max_speed, min(ctl.max_speed, K * (target - d.qpos[0])))
        for _ in range(nstep):
            mujoco.mj_step(m, d)
            ts.append(d.time)
            qs.append(math.degrees(d.qpos[0]))
    return np.array(ts), np.array(qs)


IDEAL_DT = 0.0005   # the reference motor is integrated finely: it is the target, not our simulation


def figures(kind, kp, kv, ctl, dt):
    if kind == "ideal":
        dt = IDEAL_DT
    t, q = respond(kind, kp, kv, ctl, target_deg=30, seconds=0.4, dt=dt)
    far = np.nonzero(np.abs(q - 30) > 1.0)[0]
    step_ms = (t[far[-1] + 1] if len(far) and far[-1] + 1 < len(t) else float("nan")) * 1000
    overshoot = max(0.0, q.max() - 30)
    # a static load: mass on a 5 cm horizontal lever, target 0
    body = 4.6071
    def static(load_nm, seconds=1.5):
        mass = load_nm / (9.81 * 0.05)
        _, qq = respond(kind, kp, kv, ctl, target_deg=0, seconds=seconds, dt=dt, mass=mass, lever=0.05, g=-9.81)
        return abs(qq[-1])
    half = body / 2 * 9.81 * 0.05
    err_half = static(half)
    lo, hi = 0.0, 10.0
    for _ in range(14):                       # largest load held within 2 deg
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if static(mid) <= 2.0 else (lo, mid)
    over = static(12.0, seconds=0.5)
    return {"step_ms": step_ms, "overshoot_deg": overshoot, "err_half_deg": err_half, "max_load_2deg_nm": lo,
            "err_12nm_deg": over, "trace": (t, q)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--timestep", type=float, default=None, help="physics step (default: the simulator's)")
    ap.add_argument("--png", default=None, help="write the step responses as a picture")
    ap.add_argument("--also", nargs=2, type=float, action="append", metavar=("KP", "KV"), default=[],
                    help="another position servo to compare (repeatable), e.g. --also 500 10")
    a = ap.parse_args(argv)
    from skilldsl.robot import load_robot
    from skilldsl.sim.model import TIMESTEP
    ctl = load_robot("nao", 0).control
    dt = a.timestep or TIMESTEP
    rows = [("ideal league motor", "ideal", ctl.kp, ctl.kv, dt),
            (f"ours (kp {ctl.kp:g}, kv {ctl.kv:g})", "ours", ctl.kp, ctl.kv, dt),
            (f"ours at a 0.5 ms step", "ours", ctl.kp, ctl.kv, 0.0005)]
    for kp, kv in a.also:
        rows.append((f"position servo kp {kp:g}, kv {kv:g}", "ours", kp, kv, dt))
    print(f"one joint, armature {ctl.armature} kg m^2, timestep {dt * 1000:g} ms, cycle {ctl.cycle * 1000:g} ms, "
          f"cap {ctl.max_speed} rad/s, limit {ctl.max_torque} N m; ideal PD K = {0.5 / ctl.cycle:g}/s")
    print(f"{'':40s} {'30deg step':>11s} {'overshoot':>10s} {'half body':>10s} {'held <2deg':>11s} {'12 N m load':>12s}")
    out = []
    for label, kind, kp, kv, step in rows:
        f = figures(kind, kp, kv, ctl, step)
        out.append((label, f))
        print(f"{label:40s} {f['step_ms']:8.0f} ms {f['overshoot_deg']:7.2f} deg {f['err_half_deg']:6.2f} deg "
              f"{f['max_load_2deg_nm']:7.2f} N m {f['err_12nm_deg']:8.1f} deg")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        for label, f in out:
            t, q = f["trace"]
            ax.plot(t * 1000, q, label=label)
        ax.axhline(30, color="grey", lw=0.5)
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("joint angle (deg)")
        ax.set_title("30 deg step, no load")
        ax.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        fig.savefig(a.png, dpi=120)
        print(f"picture: {a.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
