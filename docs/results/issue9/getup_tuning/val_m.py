import sys, pickle, json, collections
import numpy as np
MY=sys.argv[1]
sys.argv=['x','/dev/null','0']
src=open('/tmp/gu/tune_m.py').read().rsplit('if __name__', 1)[0]
exec(src)
x=np.array(json.load(open(MY))["x"]); s=mskill(x); n=int(round(s.duration/0.02))+1
allst=pickle.load(open('/tmp/gu/mstates.pkl','rb'))
c=collections.Counter()
for f,cl in allst:
    tr=F.resume(w,f); tr.set_skill(s); tr.play(n)
    R=w.data.xmat[w.torso_id].reshape(3,3); c[(cl, bool(-R[2,0]>0.85))]+=1
print(MY, round(s.duration,2), sorted(c.items()))
