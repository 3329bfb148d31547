import sys, pickle, json, time
import numpy as np, cma
from skilldsl.sim import Simulator
from skilldsl.sim.load import compile_file
from skilldsl.skill import Keyframe, CompiledSkill
from skilldsl.tasks import falls as F
from multiprocessing import Pool
out=sys.argv[1]; iters=int(sys.argv[2])
w=Simulator(0)
prev,_=compile_file('/tmp/gu/getup_before.skill')
roll=prev["GetUp_Back"].keyframes[:3]
RJ=["llj1","llj2","llj3","llj4","rlj1","rlj2","rlj3","rlj4","laj1","laj2","raj1","raj2"]
LO={j.name:j.lo for j in w.robot.joints}; HI={j.name:j.hi for j in w.robot.joints}
D=dict(w.robot.default_pose()); D["hj2"]=0
REST=dict(D)
def mskill(x):
    kfs=[]; prevpose=dict(D)
    for i in range(3):
        p=dict(roll[i].targets)  # complete pose of the original roll keyframe
        for k,j in enumerate(RJ):
            p[j]=float(np.clip(x[i*12+k], LO[j], HI[j]))
        kfs.append(Keyframe(i+1, p, {}, float(np.clip(x[36+i], 0.02, 0.6)), "step"))
    kfs.append(Keyframe(4, REST, {}, 1.0, "step"))
    return CompiledSkill("M", False, tuple(kfs))
x0=np.array([roll[i].targets[j] for i in range(3) for j in RJ]+[k.wait for k in roll])
sig=np.array([15.0]*36+[0.05]*3)
ST=None
def init():
    global ST
    allst=pickle.load(open('/tmp/gu/mstates.pkl','rb'))
    rng=np.random.default_rng(1)
    b=[s for s in allst if s[1]=="back"]; f=[s for s in allst if s[1]=="front"]
    ST=[b[i] for i in rng.choice(len(b),60,replace=False)]+[f[i] for i in rng.choice(len(f),60,replace=False)]
def score(x):
    s=mskill(x); n=int(round(s.duration/0.02))+1
    ok=0; tot=0.0
    for f,c in ST:
        tr=F.resume(w,f); tr.set_skill(s); tr.play(n)
        R=w.data.xmat[w.torso_id].reshape(3,3); v=-R[2,0]
        ok+=int(v>0.85); tot+=float(v)
    return ok, tot
if __name__=="__main__":
    with Pool(2, initializer=init) as pool:
        b=pool.apply(score,(x0,)); print("x0", b, flush=True)
        best=(b[0]+0.1*b[1]/120, x0.tolist(), b)
        def save(): json.dump({"score":best[2],"x":best[1]},open(out,"w"))
        save()
        es=cma.CMAEvolutionStrategy(np.zeros_like(x0), 1.0, {"popsize":14,"seed":3,"verbose":-9})
        t0=time.time()
        for it in range(iters):
            X=es.ask(); xs=[x0+sig*np.asarray(z) for z in X]
            res=pool.map(score, xs, chunksize=1); fit=[]
            for x,(ok,tot) in zip(xs,res):
                v=ok+0.1*tot/120; fit.append(-v)
                if v>best[0]: best=(v,x.tolist(),(ok,tot)); save()
            es.tell(X,fit)
            print(it, round(time.time()-t0), "best", best[2][0], "/120 gen", round(-min(fit),2), flush=True)
