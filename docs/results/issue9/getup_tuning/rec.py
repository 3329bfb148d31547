from skilldsl import lang
from skilldsl.robot import load_robot
from skilldsl.runtime.build import skill_from_frames
from skilldsl.runtime import run_plan
from skilldsl.runtime.episode import cycles_to_done
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
ROBOT = load_robot("nao", 0)
FLAT = {"llj3": 20, "llj4": -40, "llj5": 20, "rlj3": 20, "rlj4": -40, "rlj5": 20, "llj2": 0, "rlj2": 0, "llj6": 0, "rlj6": 0}
sim=Simulator(0, noise=True); library=library_skills(0)
topple = skill_from_frames(ROBOT, "Topple", [{"set": FLAT, "wait": 0.3},{"set": {"llj3": 100, "rlj3": 100, "llj5": -45, "rlj5": -45}, "wait": 1.5}])
skills = dict(library, Topple=topple)
print(library["GetUp_Front"].duration, cycles_to_done(library["GetUp_Front"],0.02)*0.02)
for s in range(4):
    r=run_plan(sim, skills, [("Stand", 0.3), ("Topple", 3.0)], seed=s, recover=True)
    print(s, r.falls, r.recovered, r.sim_seconds, r.unstable, r.stopped_early, r.time_limited)
r=run_plan(sim, skills, [("Stand", 0.3), ("Topple", 3.0)], seed=0, recover=True, record=True)
h=r.trace
import itertools
k=0
for name,grp in itertools.groupby(zip(h["skill"],h["t"],h["lying"]), key=lambda x:x[0]):
    g=list(grp); print(name, g[0][1], g[-1][1], len(g), "lying first/last", g[0][2], g[-1][2])
