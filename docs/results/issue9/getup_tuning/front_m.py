import sys, pickle, json, collections, dataclasses
import numpy as np
MY=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/eval_front2.py').read().rsplit('if __name__', 1)[0])
from skilldsl.runtime.episode import Trial
from skilldsl.skill import CompiledSkill
sys.argv=['x','/dev/null','0']
msrc=open('/tmp/gu/tune_m.py').read().rsplit('if __name__', 1)[0]
g_={}; exec(msrc, g_)
NM=4
def with_m(x, mx):
    g=make(x); m=g_["mskill"](mx)
    ks=list(g.keyframes[:4])+list(m.keyframes[:NM])+list(g.keyframes[4:])
    ks=[dataclasses.replace(k, index=i+1) for i,k in enumerate(ks)]
    return CompiledSkill("GetUp_Front", False, tuple(ks))
def clean(seeds):
    out=[]
    for s in seeds:
        w.reset(s, lying="front"); tr=Trial(w,s)
        out.append(F.Fall(s,"clean","-","front",0.0,True,0,0.0,0,tr.command.copy(),tr.desired.copy(),w.snapshot()))
    return out
if __name__=="__main__":
    x=np.array(json.load(open(MY[1]))["x"]); mx=np.array(json.load(open(MY[2]))["x"])
    sets={"turn":[f for f in pickle.load(open('/tmp/gu/falls_turn.pkl','rb')) if f.direction=="front"],
          "old":[f for f in pickle.load(open('/tmp/gu/falls_train.pkl','rb')) if f.direction=="front"],
          "clean":clean(range(1000,1030))}
    for tag,g in (("noM",make(x)),("M",with_m(x,mx))):
        s2=dict(sk); s2["GetUp_Front"]=g
        line=[tag, round(g.duration,2)]
        for k,fs in sets.items():
            rs=[F.get_up(w,s2,f,retries=False) for f in fs]
            line+= [k, sum(r.up for r in rs), sum(r.stays_up for r in rs), len(rs)]
        print(*line, flush=True)
