"""CMA-ES over a symmetric settle pose P + two tip keyframes T1, T2 (+ rest), from the fall
moment, objective: ends lying in the target class (back: torso x-axis up; front: down)."""
import sys, pickle, json, time, math
import numpy as np, cma
from skilldsl.sim import Simulator
from skilldsl.skill import Keyframe, CompiledSkill
from skilldsl.tasks import falls as F
target=sys.argv[1]; out=sys.argv[2]; iters=int(sys.argv[3]); seed=int(sys.argv[4]) if len(sys.argv)>4 else 1
w=Simulator(0)
fs=pickle.load(open('/tmp/gu/falls_train.pkl','rb'))
sett=pickle.load(open('/tmp/gu/settled_train.pkl','rb'))
# training states: the falls of the target direction; all that rest sideways or elsewhere + some plain
plain=[f for (f,c) in zip(fs,[c for _,c in sett]) if f.direction==target and c==target]
odd=[f for (f,c) in zip(fs,[c for _,c in sett]) if f.direction==target and c!=target]
rng=np.random.default_rng(0)
train=odd+[plain[i] for i in rng.choice(len(plain), size=min(len(plain), max(30,len(odd)//2)), replace=False)]
print(target, "odd", len(odd), "plain", len(plain), "train", len(train), flush=True)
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
NW=3
def skill(x):
    x=np.asarray(x); n=len(J)
    kfs=[]
    waits=[0.3+abs(x[3*n])*1.0, 0.05+abs(x[3*n+1])*0.4, 0.05+abs(x[3*n+2])*0.4]
    for i in range(3):
        kfs.append(Keyframe(i+1, pose(x[i*n:(i+1)*n]), {}, waits[i], "step"))
    kfs.append(Keyframe(4, pose([D[j] if j!="laj1" else D[j] for j in J]), {}, 0.8, "step"))
    return CompiledSkill("T", False, tuple(kfs)), sum(waits)+0.8
def score(x, states=None):
    s,dur=skill(x); n=int(round(dur/0.02))+1
    ok=0; tot=0.0
    for f in (states or train):
        tr=F.resume(w,f); tr.set_skill(s); tr.play(n)
        if tr.stopped: continue
        R=w.data.xmat[w.torso_id].reshape(3,3); v=R[2,0] if target=="back" else -R[2,0]
        ok+= int(v>0.85); tot+=float(v)
    return ok, tot
x0=[]
for i in range(3): x0+= [D[j] if j not in ("laj2",) else 30 for j in J]
x0+=[0.7,0.2,0.2]
x0=np.array(x0,float)
sig=np.array([40.0]*(3*len(J))+[0.3,0.15,0.15])
es=cma.CMAEvolutionStrategy(np.zeros_like(x0), 1.0, {"popsize":12,"seed":seed,"verbose":-9})
best=(-1,None)
t0=time.time()
for it in range(iters):
    X=es.ask()
    fit=[]
    for z in X:
        x=x0+sig*np.asarray(z)
        ok,tot=score(x)
        fit.append(-(ok+0.2*tot/len(train)))
        if ok>best[0]:
            best=(ok,x.tolist()); json.dump({"ok":ok,"n":len(train),"x":best[1]},open(out,"w"))
    es.tell(X,fit)
    print(it, round(time.time()-t0), "best", best[0], "/", len(train), "gen", -min(fit), flush=True)
