import sys, pickle, json, time
import numpy as np, cma, dataclasses
sys_argv=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/e2e.py').read().split('if __name__')[0])
from skilldsl.sim.load import compile_file
from skilldsl.runtime.episode import Trial
prev,_=compile_file('/tmp/gu/getup_before.skill')
out=sys_argv[1]; iters=int(sys_argv[2])
fs=[f for f in pickle.load(open('/tmp/gu/falls_train.pkl','rb')) if f.direction=="front"]
cl=[]
for s in range(1000,1030):
    w.reset(s, lying="front"); tr=Trial(w,s)
    cl.append(F.Fall(s,"clean","-","front",0.0,True,0,0.0,0,tr.command.copy(),tr.desired.copy(),w.snapshot()))
states=fs+cl
bt=prev["GetUp_Back"].keyframes
d0=json.load(open('/tmp/gu/tfe_137.json'))
x0=np.array(d0["x"]+[d0["rest"], 2.0])
n=len(J)
sig=np.array([8.0]*(3*n)+[0.08,0.04,0.04,0.1,0.2])
def make(x):
    tail=(dataclasses.replace(bt[3], wait=float(np.clip(x[-1],0.3,3.0))),)+tuple(bt[4:])
    return build("GetUp_Front", x[:-2], tail, max(0.2,float(x[-2])))
def score(x):
    g=make(x); s2=dict(sk); s2["GetUp_Front"]=g
    ok=0; up=0
    for f in states:
        r=F.get_up(w,s2,f,retries=False); ok+=r.stays_up; up+=r.up
    return ok, up, g.duration
b=score(x0); print("x0", b, len(states), flush=True)
best=(b[0]+b[1]-0.05*b[2], x0.tolist(), b)
def save(): json.dump({"score":best[2],"x":best[1]},open(out,"w"))
save()
es=cma.CMAEvolutionStrategy(np.zeros_like(x0), 1.0, {"popsize":8,"seed":11,"verbose":-9})
t0=time.time()
for it in range(iters):
    X=es.ask(); fit=[]
    for z in X:
        x=x0+sig*np.asarray(z); ok,up,dur=score(x); v=ok+up-0.05*dur; fit.append(-v)
        if v>best[0]: best=(v,x.tolist(),(ok,up,dur)); save()
    es.tell(X,fit)
    print(it, round(time.time()-t0), "best", best[2], "gen", -min(fit), flush=True)
