"""Write library/skills/getup.skill from the tuned stages (tb.json, tf.json) + the old tails."""
import sys, json, re
import numpy as np
sys.argv=[sys.argv[0]]
exec(open('/tmp/gu/e2e.py').read().split('if __name__')[0])
old=open('/tmp/gu/getup_before.skill').read()
def kf_text(idx, k, comment=None):
    t=k.targets
    lines=[f"KEYFRAME {idx}"]
    if comment: lines.insert(0, comment)
    lines.append("reset HEAD ARM_LEFT ARM_RIGHT LEG_LEFT LEG_RIGHT end")
    diff=[j for j in w.robot.joint_names if abs(t[j]-D[j])>1e-9]
    f=lambda j: f"{j} {round(t[j],2):g}"
    arms=[j for j in diff if j[1]=="a" or j.startswith("h")]
    legs=[j for j in diff if j[1]=="l"]
    if arms: lines.append("setTarget "+" ".join(f(j) for j in arms))
    if legs: lines.append("setTarget "+" ".join(f(j) for j in legs))
    lines.append(f"wait {round(k.wait,4):g}")
    return "\n".join(lines)
def body(skill_name):
    m=re.search(r"SKILL %s\n(.*?)(?=\nSKILL |\Z)"%skill_name, old, re.S).group(1)
    return m
def renumber(text, off):
    return re.sub(r"KEYFRAME (\d+)", lambda m: f"KEYFRAME {int(m.group(1))+off}", text)
out=[]
for name, f in (("GetUp_Front","/tmp/gu/tf.json"),("GetUp_Back","/tmp/gu/tb.json")):
    x=json.load(open(f))["x"]
    ks=stage(x)
    notes=["# settle: limbs to a known pose while the fall ends; wait for the body to come to rest",
           "# tip (2 keyframes): off a side onto the %s (symmetric, so it works from either side)" % ("front" if name=="GetUp_Front" else "back"),
           None, "# rest in the reset pose"]
    txt="\n\n".join(kf_text(i+1, k, notes[i]) for i,k in enumerate(ks))
    tail=body(name).strip("\n")
    tail=re.sub(r"^#.*\n\n?", "", tail) if name=="GetUp_Back" else tail
    out.append((name, txt, renumber(tail, len(ks))))
print(json.dumps([o[0] for o in out]))
open('/tmp/gu/stage_text.json','w').write(json.dumps(out))
