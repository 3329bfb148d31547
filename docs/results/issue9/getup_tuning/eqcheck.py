from skilldsl import lang
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.tasks import falls as F
from skilldsl.graph.load import load_agent_text
from skilldsl.runtime.machine import SkillMachine
world=Simulator(0)
ag = load_agent_text(open("library/agents/A0.agent").read(), "library/agents/A0.agent", base_dir="library/agents")
for seed,dv in ((0,[-0.9,0,0]),(2,[0,0.9,0]),(1,[0.9,0,0]),(3,[0.7,0.7,0])):
    world.reset(seed); m=SkillMachine(ag, world, seed=seed); caught=[]; st={"p":False}
    def watch(mach, ob):
        if not st["p"] and mach.time>=1.0:
            world.push(dv); st["p"]=True
        elif st["p"] and not caught and mach.phase is None and mach.trial.falls.lying:
            t=mach.trial
            caught.append(F.Fall(seed,"Stand",mach.current,t.falls.direction,mach.time,False,1,0.0,t.k,t.command.copy(),t.desired.copy(),world.snapshot()))
        return False
    tr=m.run(lambda v:"Stand", until_s=40.0, on_segment=watch)
    r=F.get_up(world, m.skills, caught[0])
    print(seed, tr.transitions[:4], tr.stuck, "get_up:", r.getup, r.up, r.tries, r.up_after, caught[0].t)
