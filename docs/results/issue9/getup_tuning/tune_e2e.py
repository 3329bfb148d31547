"""CMA-ES end to end: stage params (+ rest wait) of one get-up, objective = one-try ups from train falls."""
import sys, pickle, json, time
import numpy as np, cma
sys_argv=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/e2e.py').read().split('if __name__')[0])
which, x0file, out, iters = sys_argv[1], sys_argv[2], sys_argv[3], int(sys_argv[4])
pk = sys_argv[5] if len(sys_argv)>5 else '/tmp/gu/falls_train.pkl'
fs=[f for f in pickle.load(open(pk,'rb')) if f.direction==which]
name="GetUp_"+which.capitalize()
tail=sk[name].keyframes
x0=np.array(json.load(open(x0file))["x"]+[0.8])
n=len(J)
sig=np.array([12.0]*(3*n)+[0.1,0.05,0.05,0.15])
def skills_for(x):
    s2=dict(sk); s2[name]=build(name, x[:-1], tail, rest=max(0.2, float(x[-1]))); return s2
def score(x):
    s2=skills_for(x)
    return sum(F.get_up(w, s2, f, retries=False).up for f in fs)
b0=score(x0); print(which, len(fs), "x0", b0, flush=True)
best=(b0, x0.tolist()); json.dump({"ok":b0,"n":len(fs),"x":best[1][:-1],"rest":best[1][-1]},open(out,"w"))
es=cma.CMAEvolutionStrategy(np.zeros_like(x0), 1.0, {"popsize":10,"seed":5,"verbose":-9})
t0=time.time()
for it in range(iters):
    X=es.ask(); fit=[]
    for z in X:
        x=x0+sig*np.asarray(z); ok=score(x); fit.append(-ok)
        if ok>best[0]:
            best=(ok,x.tolist()); json.dump({"ok":ok,"n":len(fs),"x":best[1][:-1],"rest":best[1][-1]},open(out,"w"))
    es.tell(X,fit)
    print(it, round(time.time()-t0), "best", best[0], "/", len(fs), "gen", -min(fit), flush=True)
