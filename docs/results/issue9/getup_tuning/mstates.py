import sys, pickle, json, dataclasses, collections
import numpy as np
MY=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/eval_front2.py').read().rsplit('if __name__', 1)[0])
sys.path.insert(0,'/tmp/gu'); from settled import cls
from skilldsl.skill import CompiledSkill
x=np.array(json.load(open('/tmp/gu/tf3_193.json'))["x"]); g=make(x)
pre=CompiledSkill("S",False,g.keyframes[:4]); npre=int(round(sum(k.wait for k in g.keyframes[:4])/0.02))
src=[f for f in pickle.load(open('/tmp/gu/falls_turn.pkl','rb'))]
src+=[f for f in pickle.load(open('/tmp/gu/falls_train.pkl','rb'))][:300]
out=[]
for f in src:
    tr=F.resume(w,f); tr.set_skill(pre); tr.play(npre)
    out.append((dataclasses.replace(f, k=tr.k, command=tr.command.copy(), desired=tr.desired.copy(), snapshot=w.snapshot()), cls(w)))
pickle.dump(out, open('/tmp/gu/mstates.pkl','wb'))
print(collections.Counter(c for _,c in out))
