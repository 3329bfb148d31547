from skilldsl import lang
from skilldsl.graph.load import load_agent_text
from skilldsl.runtime.machine import SkillMachine
from skilldsl.sim import Simulator
from skilldsl.sim.load import compile_file
old,_=compile_file('/tmp/gu/getup_25979ce.skill')
world=Simulator(0)
ag = load_agent_text(open("library/agents/A0.agent").read(), "library/agents/A0.agent", base_dir="library/agents")
for tag,sk in (("new",None),("old",{k:old[k] for k in ("GetUp_Front","GetUp_Back")})):
    world.reset(1)
    m = SkillMachine(ag, world, seed=1, skills=sk)
    wants = iter((["WalkFront_S"] * 15 + ["Turn_L"] * 15 + ["Kick_R"] * 15) * 20)
    tr = m.run(lambda v: next(wants), until_s=10.0)
    print(tag, tr.transitions, tr.falls)
