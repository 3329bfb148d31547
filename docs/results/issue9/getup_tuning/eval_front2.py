import sys, pickle, json, collections, dataclasses
import numpy as np
sys_argv=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/e2e.py').read().split('if __name__')[0])
from skilldsl.sim.load import compile_file
prev,_=compile_file('/tmp/gu/getup_before.skill')
bt=prev["GetUp_Back"].keyframes
def make(x):
    tail=(dataclasses.replace(bt[3], wait=float(np.clip(x[-1],0.3,3.0))),)+tuple(bt[4:])
    return build("GetUp_Front", x[:-2], tail, max(0.2,float(x[-2])))
if __name__=="__main__":
    x=np.array(json.load(open(sys_argv[1]))["x"])
    fs=[f for f in pickle.load(open(sys_argv[2],'rb')) if f.direction=="front"]
    s2=dict(sk); s2["GetUp_Front"]=make(x)
    rs=[F.get_up(w,s2,f,retries=False) for f in fs]
    print("dur", round(s2["GetUp_Front"].duration,2), "up", sum(r.up for r in rs), "stays", sum(r.stays_up for r in rs), "/", len(rs))
    print(collections.Counter((r.fall.case, r.up) for r in rs if not r.stays_up))
