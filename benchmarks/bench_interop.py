"""Interop speed: reading, importing and exporting large .skl and FC Portugal files. Prints
figures; not a test.

    python benchmarks/bench_interop.py [--skills 50] [--states 20] [--repeat 3]

A synthetic .skl of SKILLS skills x STATES states (each state: one settar of all 22 joints with
a $parameter, an inctar, a wait; every other skill a REFLECTSKILL) is timed through:
read+check (load_skl_text), .skl -> our language (write_skill), our language -> .skl (export_skl,
which reads its output back to verify it), and ours -> FC Portugal XML -> ours. Best of REPEAT.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path


def synthetic(n_skills: int, n_states: int) -> tuple[str, dict[str, float]]:
    from skilldsl.interop.skl_writer import effector
    from skilldsl.robot import load_robot
    robot = load_robot("nao", 0)
    effs = [effector(robot, j) for j in robot.joint_names]
    d = robot.default_pose()
    out, values = ["# synthetic benchmark file"], {}
    for s in range(n_skills):
        out.append(f"STARTSKILL S{s}")
        for k in range(n_states):
            p = f"p{s}_{k}"
            values[p] = 5.0 + (k % 7)
            pairs = " ".join(f"{effs[i]} {robot.joints[i].clamp(d[j] + (k % 3) - 1):g}"
                             for i, j in enumerate(robot.joint_names) if i >= 2)
            out += ["STARTSTATE", f"settar EFF_H1 ${p} EFF_H2 (-2 * ${p}) {pairs} end",
                    "inctar EFF_LL3 1.5 EFF_RL3 -1.5 end", f"wait {0.02 * (1 + k % 4):g} end", "ENDSTATE"]
        out.append("ENDSKILL")
        if s % 2 == 0:
            out.append(f"REFLECTSKILL S{s} S{s}_R")
    return "\n".join(out) + "\n", values


def best(fn, repeat: int) -> tuple[float, object]:
    t, res = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = fn()
        t = min(t, time.perf_counter() - t0)
    return t, res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--skills", type=int, default=50)
    ap.add_argument("--states", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    from skilldsl.interop import fcp
    from skilldsl.interop.skl import load_skl_text, write_skill
    from skilldsl.interop.skl_writer import export_skl
    from skilldsl.lang import load_text

    text, values = synthetic(a.skills, a.states)
    n_states = a.skills * a.states
    print(f"synthetic .skl: {a.skills} skills ({(a.skills + 1) // 2} reflected), {n_states} states, "
          f"{len(text.splitlines())} lines, {len(text) / 1e6:.2f} MB, {len(values)} parameters")
    t, (mod, sf) = best(lambda: load_skl_text(text, "bench.skl", values), a.repeat)
    assert mod.ok, mod.errors[:3]
    print(f"read + check .skl          {t * 1e3:8.1f} ms   {n_states / t:9.0f} states/s")
    t, skill_text = best(lambda: write_skill(sf, mod, values), a.repeat)
    print(f".skl -> our language       {t * 1e3:8.1f} ms   {n_states / t:9.0f} states/s")
    ours = load_text(skill_text, "bench.skill")
    assert ours.ok
    t, out = best(lambda: export_skl(ours), a.repeat)
    assert not [d for d in out.diagnostics if d.code == "X301"]
    print(f"ours -> .skl (+ read-back) {t * 1e3:8.1f} ms   {n_states / t:9.0f} states/s")
    t, xml = best(lambda: fcp.export_fcp(ours), a.repeat)
    print(f"ours -> FC Portugal XML    {t * 1e3:8.1f} ms   {len(xml.files)} files")
    with tempfile.TemporaryDirectory() as d:
        for n, body in xml.files.items():
            Path(d, n).write_text(body, encoding="utf-8")
        t, imp = best(lambda: fcp.import_behaviors([d]), a.repeat)
    assert imp.ok
    print(f"FC Portugal XML -> ours    {t * 1e3:8.1f} ms   {len(xml.files)} files")


if __name__ == "__main__":
    main()
