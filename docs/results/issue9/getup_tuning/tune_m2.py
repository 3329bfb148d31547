import sys, pickle, json, time, dataclasses
import numpy as np, cma
from multiprocessing import Pool
MYA=list(sys.argv)
sys.argv=['x','/dev/null','0']
exec(open('/tmp/gu/tune_m.py').read().rsplit('if __name__', 1)[0])
from skilldsl.sim.load import library_skills
LIB=library_skills(0)
tail_src=json.load(open('/tmp/gu/tf3_193.json'))["x"]
# the front tail: KF5 (rest, wait rest2) + 5 get-up keyframes, from the current library GetUp_Front
GF=LIB["GetUp_Front"].keyframes
TAIL=tuple(GF[4:])
def full(x):
    m=mskill(x)
    ks=list(m.keyframes[:3])+list(TAIL)
    return CompiledSkill("GetUp_Front", False, tuple(dataclasses.replace(k,index=i+1) for i,k in enumerate(ks)))
ST2=None
def init2():
    global ST2
    allst=pickle.load(open('/tmp/gu/mstates.pkl','rb'))
    rng=np.random.default_rng(2)
    b=[s for s in allst if s[1]=="back"]; f=[s for s in allst if s[1]=="front"]
    ST2=[dataclasses.replace(s[0],direction="front") for s in [b[i] for i in rng.choice(len(b),50,replace=False)]+[f[i] for i in rng.choice(len(f),50,replace=False)]]
def score2(x):
    s2=dict(LIB); s2["GetUp_Front"]=full(x)
    ok=up=0
    for f in ST2:
        r=F.get_up(w,s2,f,retries=False); ok+=r.stays_up; up+=r.up
    return ok, up
if __name__=="__main__":
    out=MYA[1]; iters=int(MYA[2])
    x0=np.array(json.load(open('/tmp/gu/m_120.json'))["x"])
    sig2=np.array([8.0]*36+[0.03]*3)
    with Pool(2, initializer=init2) as pool:
        b=pool.apply(score2,(x0,)); print("x0", b, flush=True)
        best=(b[0]+b[1], x0.tolist(), b)
        def save(): json.dump({"score":best[2],"x":best[1]},open(out,"w"))
        save()
        es=cma.CMAEvolutionStrategy(np.zeros_like(x0), 1.0, {"popsize":12,"seed":4,"verbose":-9})
        t0=time.time()
        for it in range(iters):
            X=es.ask(); xs=[x0+sig2*np.asarray(z) for z in X]
            res=pool.map(score2, xs, chunksize=1); fit=[]
            for x,(ok,up) in zip(xs,res):
                v=ok+up; fit.append(-v)
                if v>best[0]: best=(v,x.tolist(),(ok,up)); save()
            es.tell(X,fit)
            print(it, round(time.time()-t0), "best", best[2], "/100 gen", -min(fit), flush=True)
