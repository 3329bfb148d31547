import sys, pickle, time, dataclasses, collections
import numpy as np
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.skill import Keyframe
from skilldsl.tasks import falls as F
w=Simulator(0); sk=library_skills(0)
fs=pickle.load(open(sys.argv[1],'rb'))
default=w.robot.default_pose()
def with_settle(s, wait, pose=None):
    kf0=s.keyframes[0]
    tg=dict(kf0.targets); tg.update(pose or default)
    k=Keyframe(0, tg, {}, wait, "step")
    return dataclasses.replace(s, keyframes=(k,)+s.keyframes)
for X in [float(x) for x in sys.argv[2:]]:
    s2=dict(sk)
    if X>0:
        s2["GetUp_Front"]=with_settle(sk["GetUp_Front"], X)
        s2["GetUp_Back"]=with_settle(sk["GetUp_Back"], X)
    rs=[F.get_up(w, s2, f, retries=False) for f in fs]
    c=collections.Counter((r.fall.direction, r.up) for r in rs)
    side=collections.Counter((r.fall.direction, r.up) for r in rs if r.fall.sideways)
    print(X, dict(c), "sideways", dict(side), flush=True)
