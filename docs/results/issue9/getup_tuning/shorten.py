import sys, pickle, json
import numpy as np
MY=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/front_m.py').read().rsplit('if __name__', 1)[0])
x=np.array(json.load(open('/tmp/gu/tf3_193.json'))["x"]); n=len(J)
sets={"turn":[f for f in pickle.load(open('/tmp/gu/falls_turn.pkl','rb')) if f.direction=="front"],
      "old":[f for f in pickle.load(open('/tmp/gu/falls_train.pkl','rb')) if f.direction=="front"],
      "clean":clean(range(1000,1030))}
for tag,w1,r2 in (("base",None,None),("w1=1.9",1.9,None),("r2=1.8",None,1.8),("w1=1.9,r2=1.8",1.9,1.8)):
    y=x.copy()
    if w1: y[3*n]=w1-0.3
    if r2: y[-1]=r2
    g=make(y); s2=dict(sk); s2["GetUp_Front"]=g
    line=[tag, round(g.duration,3)]
    for k,fs in sets.items():
        rs=[F.get_up(w,s2,f,retries=False) for f in fs]
        line+=[k, sum(r.up for r in rs), sum(r.stays_up for r in rs), len(rs)]
    print(*line, flush=True)
