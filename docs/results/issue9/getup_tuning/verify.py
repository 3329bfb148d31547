import sys, json, pickle, collections
sys_argv=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/e2e.py').read().split('if __name__')[0])
old=library_skills(0)  # current library (new file)
from skilldsl.sim.load import compile_file
prev,_=compile_file('/tmp/gu/getup_before.skill')
for name, xf in [(n,f) for n,f in (("GetUp_Back","/tmp/gu/tb.json"),("GetUp_Front",sys_argv[1] if len(sys_argv)>1 else None)) if f]:
    d=json.load(open(xf)); x=d["x"]; rest=d.get("rest",0.8)
    b=build(name, x, prev[name].keyframes, rest=max(0.2,rest))
    a=old[name]
    ta,sa,wa,la=a.arrays(w.robot.joint_names); tb,sb,wb,lb=b.arrays(w.robot.joint_names)
    print(name, len(a.keyframes), len(b.keyframes), "max target diff", abs(ta-tb).max(), "waits", abs(wa-wb).max(), (la==lb).all())
