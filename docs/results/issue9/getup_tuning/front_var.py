import sys, pickle, json, collections
sys_argv=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/e2e.py').read().split('if __name__')[0])
from skilldsl.sim.load import compile_file
prev,_=compile_file('/tmp/gu/getup_before.skill')
fs=[f for f in pickle.load(open(sys_argv[1],'rb')) if f.direction=="front"]
# clean starts as Falls
import dataclasses
def clean(seeds):
    out=[]
    from skilldsl.runtime.episode import Trial
    for s in seeds:
        w.reset(s, lying="front"); tr=Trial(w,s)
        out.append(F.Fall(s,"clean","-", "front",0.0,True,0,0.0,0,tr.command.copy(),tr.desired.copy(),w.snapshot()))
    return out
cl=clean(range(int(sys_argv[2]), int(sys_argv[2])+30))
bt=prev["GetUp_Back"].keyframes   # 9: roll 3, rest 1, front 5
ft=prev["GetUp_Front"].keyframes
V={}
for tag,f in (("t137","/tmp/gu/tfe_137.json"),("t96","/tmp/gu/tf_96.json")):
    d=json.load(open(f)); r=max(0.2,d.get("rest",0.8))
    V[tag+"+oldfront"]=build("GetUp_Front", d["x"], ft, r)
    V[tag+"+backrest2+backfront"]=build("GetUp_Front", d["x"], bt[3:], r)
    V[tag+"+backfront"]=build("GetUp_Front", d["x"], bt[4:], r)
V["old"]=prev["GetUp_Front"]
for k,g in V.items():
    s2=dict(sk); s2["GetUp_Front"]=g
    rs=[F.get_up(w,s2,f,retries=False) for f in fs]; rc=[F.get_up(w,s2,f,retries=False) for f in cl]
    print(k, round(g.duration,2), "falls up", sum(r.up for r in rs), "stay", sum(r.stays_up for r in rs), "/", len(rs),
          "| clean up", sum(r.up for r in rc), "stay", sum(r.stays_up for r in rc), "/", len(rc), flush=True)
