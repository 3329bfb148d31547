import sys, pickle, json, collections, importlib.util, dataclasses
import numpy as np
sys.path.insert(0,'/tmp/gu')
sys.argv_saved=sys.argv
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.skill import Keyframe, CompiledSkill
from skilldsl.tasks import falls as F
w=Simulator(0); sk=library_skills(0)
D=w.robot.default_pose()
J=["laj1","laj2","laj4","llj1","llj2","llj3","llj4","llj5"]
LO={j.name:j.lo for j in w.robot.joints}; HI={j.name:j.hi for j in w.robot.joints}
MIR={"laj1":("raj1",1),"laj2":("raj2",-1),"laj4":("raj4",-1),"llj1":("rlj1",1),"llj2":("rlj2",-1),"llj3":("rlj3",1),"llj4":("rlj4",1),"llj5":("rlj5",1)}
def pose(vals):
    p=dict(D); p["laj3"]=0; p["raj3"]=0; p["hj2"]=0
    for j,v in zip(J,vals):
        v=float(np.clip(v,LO[j],HI[j])); p[j]=v
        m,s=MIR[j]; p[m]=float(np.clip(s*v,LO[m],HI[m]))
    return p
def stage(x, rest=0.8):
    x=np.asarray(x); n=len(J)
    waits=[0.3+abs(x[3*n])*1.0, 0.05+abs(x[3*n+1])*0.4, 0.05+abs(x[3*n+2])*0.4]
    kfs=[Keyframe(i+1, pose(x[i*n:(i+1)*n]), {}, waits[i], "step") for i in range(3)]
    kfs.append(Keyframe(4, pose([D[j] for j in J]), {}, rest, "step"))
    return kfs
def build(name, x, tail, rest=0.8):
    return CompiledSkill(name, False, tuple(stage(x, rest))+tuple(tail))
if __name__=="__main__":
    which=sys.argv[1]; xfile=sys.argv[2]; pk=sys.argv[3]
    dj=json.load(open(xfile)); x=dj["x"]; rest=max(0.2, dj.get("rest",0.8))
    fs=pickle.load(open(pk,'rb'))
    s2=dict(sk)
    if which=="back":
        s2["GetUp_Back"]=build("GetUp_Back", x, sk["GetUp_Back"].keyframes[-9:] if len(sk["GetUp_Back"].keyframes)>9 else sk["GetUp_Back"].keyframes, rest)
    else:
        s2["GetUp_Front"]=build("GetUp_Front", x, sk["GetUp_Front"].keyframes[-5:], rest)
    print(which, "duration", s2["GetUp_"+which.capitalize()].duration)
    rs=[F.get_up(w, s2, f, retries=False) for f in fs if f.direction==which]
    c=collections.Counter((r.fall.sideways, r.up) for r in rs)
    print(sorted(c.items()), sum(r.up for r in rs), len(rs))
    print(collections.Counter((r.end_direction, round(r.end_pitch_deg/30)) for r in rs if not r.up))
