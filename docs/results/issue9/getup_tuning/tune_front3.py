import sys, pickle, json, time, dataclasses, os
import numpy as np, cma
from multiprocessing import Pool
MYARGS=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/eval_front2.py').read().rsplit('if __name__', 1)[0])
from skilldsl.runtime.episode import Trial
out=MYARGS[1]; iters=int(MYARGS[2])
def load_states():
    turn=[f for f in pickle.load(open('/tmp/gu/falls_turn.pkl','rb')) if f.direction=="front"]
    old=pickle.load(open('/tmp/gu/falls_train.pkl','rb')); sett=pickle.load(open('/tmp/gu/settled_train.pkl','rb'))
    odd=[f for f,(g,c) in zip(old,sett) if f.direction=="front" and c!="front"]
    cl=[]
    for s in range(1000,1010):
        w.reset(s, lying="front"); tr=Trial(w,s)
        cl.append(F.Fall(s,"clean","-","front",0.0,True,0,0.0,0,tr.command.copy(),tr.desired.copy(),w.snapshot()))
    return turn+odd+cl
STATES=None
def init():
    global STATES; STATES=load_states()
def score(x):
    g=make(np.asarray(x)); s2=dict(sk); s2["GetUp_Front"]=g
    ok=up=0
    for f in STATES:
        r=F.get_up(w,s2,f,retries=False); ok+=r.stays_up; up+=r.up
    return ok, up, g.duration
if __name__=="__main__":
    x0=np.array(json.load(open('/tmp/gu/tf2_167.json'))["x"])
    n=len(J)
    sig=np.array([8.0]*(3*n)+[0.08,0.04,0.04,0.1,0.2])
    with Pool(2, initializer=init) as pool:
        b=pool.apply(score,(x0,)); print("x0", b, flush=True)
        best=(b[0]+b[1]-0.05*b[2], x0.tolist(), b)
        def save(): json.dump({"score":best[2],"x":best[1]},open(out,"w"))
        save()
        es=cma.CMAEvolutionStrategy(np.zeros_like(x0), 1.0, {"popsize":8,"seed":13,"verbose":-9})
        t0=time.time()
        for it in range(iters):
            X=es.ask(); xs=[x0+sig*np.asarray(z) for z in X]
            res=pool.map(score, xs, chunksize=1); fit=[]
            for x,(ok,up,dur) in zip(xs,res):
                v=ok+up-0.05*dur; fit.append(-v)
                if v>best[0]: best=(v,x.tolist(),(ok,up,dur)); save()
            es.tell(X,fit)
            print(it, round(time.time()-t0), "best", best[2], "gen", -min(fit), flush=True)
