import sys, collections
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.runtime.episode import run_plan, Trial
from skilldsl.skill import CompiledSkill
sys.path.insert(0,'/tmp/gu'); from settled import cls
w=Simulator(0); sk=library_skills(0)
g=sk["GetUp_Front"]
st=CompiledSkill("S",False,g.keyframes[:4]); n4=round(sum(k.wait for k in g.keyframes[:4])/0.02)
rest=g.keyframes[3]
c=collections.Counter()
for s in range(100,130):
    w.reset(s, lying="front"); tr=Trial(w,s); tr.falls.lying=True; tr.falls.direction="front"
    tr.set_skill(CompiledSkill("S",False,g.keyframes[:1])); tr.play(round(g.keyframes[0].wait/0.02)+1); a=cls(w)
    tr.set_skill(CompiledSkill("S",False,g.keyframes[1:4])); tr.play(round(sum(k.wait for k in g.keyframes[1:4])/0.02)+1); b=cls(w)
    R=w.data.xmat[w.torso_id].reshape(3,3)
    r=run_plan(w, sk, [("GetUp_Front",0.0),("Stand",2.0)], s, recover=False, start="front")
    pos,_=w.torso_pose(); up = not r.falls and pos[2] > 0.8*w.robot.standing_torso_z and abs(r.pitch_mean_deg)<15
    c[(a,b,up)]+=1
    print(s, a, b, round(R[2,0],2), up, r.falls, round(r.pitch_mean_deg,1), round(pos[2],3))
print(c)
