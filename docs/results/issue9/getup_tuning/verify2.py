import sys, json
import numpy as np
MYV=list(sys.argv); sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/eval_front2.py').read().rsplit('if __name__', 1)[0])
lib=library_skills(0)
a=lib["GetUp_Front"]; b=make(np.array(json.load(open(MYV[1] if len(MYV)>1 else '/tmp/gu/tf2_167.json'))["x"]))
ta,_,wa,la=a.arrays(w.robot.joint_names); tb,_,wb,lb=b.arrays(w.robot.joint_names)
print(len(a.keyframes), len(b.keyframes), abs(ta-tb).max(), abs(wa-wb).max(), (la==lb).all())
import math
print([math.ceil(x/0.02-1e-9) for x in np.cumsum(wa)]==[math.ceil(x/0.02-1e-9) for x in np.cumsum(wb)])
