import sys, pickle, collections, dataclasses, math
import numpy as np
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.skill import Keyframe, CompiledSkill
from skilldsl.tasks import falls as F
w=Simulator(0); sk=library_skills(0)
fs=pickle.load(open('/tmp/gu/falls_train.pkl','rb'))
fs=[f for f in fs if f.sideways][:80]
default=w.robot.default_pose()
def cls():
    R=w.data.xmat[w.torso_id].reshape(3,3)
    x,y=R[2,0],R[2,1]
    if abs(x)>abs(y): return "back" if x>0 else "front"
    return "left-down" if y<0 else "right-down"
poses={
 "rest":{},
 "armsP120_hipsExt":dict(laj1=120,raj1=120,laj2=0,raj2=0,llj3=-25,rlj3=-25,llj4=0,rlj4=0),
 "armsM120_hipsExt":dict(laj1=-120,raj1=-120,laj2=0,raj2=0,llj3=-25,rlj3=-25,llj4=0,rlj4=0),
 "arms0_hips90":dict(laj1=0,raj1=0,laj2=0,raj2=0,llj3=90,rlj3=90,llj4=0,rlj4=0),
}
for name,p in poses.items():
    tg=dict(default); tg.update(p)
    s=CompiledSkill("P", False, (Keyframe(1,tg,{},1.5,"step"),))
    c=collections.Counter()
    for f in fs:
        tr=F.resume(w,f); tr.set_skill(s); tr.play(75)
        c[(f.direction, cls())]+=1
    print(name, sorted(c.items()), flush=True)
