import pickle, collections, dataclasses
import numpy as np
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.skill import Keyframe, CompiledSkill
from skilldsl.tasks import falls as F
w=Simulator(0); sk=library_skills(0)
fs=pickle.load(open('/tmp/gu/falls_train.pkl','rb'))
fs=[f for f in fs if f.direction=="back"][:150]
default=w.robot.default_pose()
def cls():
    R=w.data.xmat[w.torso_id].reshape(3,3)
    x,y=R[2,0],R[2,1]
    if abs(x)>abs(y): return "back" if x>0 else "front"
    return "left-down" if y<0 else "right-down"
tg=dict(default)
rest=Keyframe(0,tg,{},1.2,"step")
gb=sk["GetUp_Back"]
roll=CompiledSkill("R", False, (rest,)+gb.keyframes[:4])
print("double roll")
c=collections.Counter()
R4=CompiledSkill("S",False,gb.keyframes[:4]); n4=int(round(sum(k.wait for k in gb.keyframes[:4])/0.02))
for f in fs[:100]:
    tr=F.resume(w,f); tr.set_skill(CompiledSkill("S",False,(rest,))); tr.play(60); a=cls()
    tr.set_skill(R4); tr.play(n4); b=cls()
    tr.set_skill(R4); tr.play(n4); d=cls()
    c[(a,b,d)]+=1
print(sorted(c.items()))
