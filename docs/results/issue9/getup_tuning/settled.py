"""settled states: each fall, rest pose for REST s -> Fall-like object, classified"""
import sys, pickle, dataclasses
import numpy as np
from skilldsl.sim import Simulator
from skilldsl.skill import Keyframe, CompiledSkill
from skilldsl.tasks import falls as F
REST=1.2
def cls(w):
    R=w.data.xmat[w.torso_id].reshape(3,3)
    x,y=R[2,0],R[2,1]
    if abs(x)>abs(y): return "back" if x>0 else "front"
    return "left-down" if y<0 else "right-down"
if __name__=="__main__":
    w=Simulator(0)
    fs=pickle.load(open(sys.argv[1],'rb'))
    rest=CompiledSkill("S",False,(Keyframe(1,dict(w.robot.default_pose()),{},REST,"step"),))
    out=[]
    for f in fs:
        tr=F.resume(w,f); tr.set_skill(rest); tr.play(int(round(REST/0.02)))
        g=dataclasses.replace(f, k=tr.k, command=tr.command.copy(), desired=tr.desired.copy(), snapshot=w.snapshot())
        out.append((g, cls(w)))
    pickle.dump(out, open(sys.argv[2],'wb'))
    import collections; print(collections.Counter((f.direction,c) for f,c in out))
