import sys, pickle, json, collections
import numpy as np
MY=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/eval_front2.py').read().rsplit('if __name__', 1)[0])
sys.path.insert(0,'/tmp/gu'); from settled import cls
from skilldsl.skill import CompiledSkill
x=np.array(json.load(open(MY[1]))["x"]); g=make(x)
s2=dict(sk); s2["GetUp_Front"]=g
fs=[f for f in pickle.load(open('/tmp/gu/falls_turn.pkl','rb')) if f.direction=="front"]
c=collections.Counter()
for f in fs:
    tr=F.resume(w,f); tr.set_skill(CompiledSkill("S",False,g.keyframes[:1])); tr.play(int(round(g.keyframes[0].wait/0.02))); a=cls(w)
    tr.set_skill(CompiledSkill("S",False,g.keyframes[1:4])); tr.play(int(round(sum(k.wait for k in g.keyframes[1:4])/0.02))); b=cls(w)
    r=F.get_up(w,s2,f,retries=False)
    c[(a,b,r.up)]+=1
print(sorted(c.items()))
