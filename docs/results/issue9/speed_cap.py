"""Servo speed cap as a limit: the installed skill at the robot's max_speed and at twice it (no re-tuning), seeds 100-109.

    python docs/results/issue9/speed_cap.py library/skills/kick.skill Kick_L
"""
import dataclasses, sys, numpy as np
from skilldsl.robot import load_robot
from skilldsl.sim import Simulator
from skilldsl.sim.load import compile_file, library_skills
from skilldsl.runtime import run_many
from skilldsl.tasks.skills import Kick
sk = library_skills(); sk.update(compile_file(sys.argv[1])[0])
name = sys.argv[2]
for scale in (1.0, 2.0):
    r = load_robot("nao", 0)
    joints = [dataclasses.replace(j, max_speed=j.max_speed * scale) for j in r.joints]
    r2 = dataclasses.replace(r, joints=tuple(joints) if isinstance(r.joints, tuple) else joints)
    sim = Simulator(robot=r2)
    if name.startswith("Kick"):
        rs = run_many(sim, sk, [("Stand", 1.0), (name, 4.0)], list(range(100, 110)), recover=False, ball=Kick.ball_for(name))
        print(scale, "max_speed deg/s", np.degrees(joints[3].max_speed), "ball", np.mean([x.ball_displacement[0] for x in rs]), "sat_s", np.mean([x.saturation_s for x in rs]), "fell", sum(x.fell for x in rs))
    else:
        rs = run_many(sim, sk, [("Stand", 0.5), (name, 15.0)], list(range(100, 110)), recover=False)
        print(scale, "lat", np.mean([x.lateral_m for x in rs]), "turn", np.mean([x.turn_deg for x in rs]) / 15, "sat_s", np.mean([x.saturation_s for x in rs]), "fell", sum(x.fell for x in rs))
