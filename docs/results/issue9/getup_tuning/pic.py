import pickle, numpy as np, os
os.environ["MUJOCO_GL"]="egl"
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.sim.render import _renderer, _frame
from skilldsl.skill import Keyframe, CompiledSkill
from skilldsl.tasks import falls as F
w=Simulator(0); sk=library_skills(0)
fs=pickle.load(open('/tmp/gu/falls_train.pkl','rb'))
fs=[f for f in fs if f.sideways][:6]
tg=dict(w.robot.default_pose())
s=CompiledSkill("P", False, (Keyframe(1,tg,{},1.5,"step"),))
r=_renderer(w, 320, 240)
imgs=[]
for f in fs:
    tr=F.resume(w,f); tr.set_skill(s); tr.play(75)
    R=w.data.xmat[w.torso_id].reshape(3,3); print(R[2])
    imgs.append(np.concatenate([_frame(r,w,distance=0.9,azimuth=a,elevation=-30,height=0.1,relative=False) for a in (0,90)],axis=1))
from PIL import Image
Image.fromarray(np.concatenate(imgs[:4],axis=0)).save('/tmp/gu/side.png')
