import json, re, sys
o={n:(a,b) for n,a,b in json.load(open('/tmp/gu/stage_text.json'))}
old=open('/tmp/gu/getup_before.skill').read()
use_front = "--front" in sys.argv
head='''# Getting up after a fall (the paper does not optimise these). Each ends in a crouch near
# Stand's pose, ramped in over the last keyframe; the Stand that follows finishes it.
# Both start the same way, because the skill machine switches to a get-up the cycle the fall
# detector trips, while the robot is still falling, twisted, maybe partly on a side, its limbs
# wherever the last skill had them: keyframe 1 puts the limbs in a known pose and waits for the
# body to come to rest; keyframes 2-3 tip a robot lying on a side off it (symmetric left/right,
# so from either side), onto the front for GetUp_Front, onto the back for GetUp_Back; keyframe 4
# rests in the reset pose. Those four keyframes were tuned by CMA-ES on realistic falls
# (skilldsl/tasks/falls.py: shoves during every skill of A0 and during random sequences of them;
# training seeds 1000-1059, held out 100-129; docs/skills.md, "Get-ups from real falls").
# GetUp_Front then pushes up on the arms, pikes (hips up), folds into a squat and ramps to the
# crouch (symmetric). GetUp_Back rolls onto the front (3 keyframes, not symmetric), lets the
# body settle in the reset pose for 2 s, then gets up from the front with GetUp_Front's
# keyframe structure, tuned separately for the state the roll leaves.
# Those keyframes were re-tuned for the 5 ms physics step (docs/skills.md): the arm, hip, knee
# and ankle targets and the waits of the get-up-from-the-front keyframes by CMA-ES on noisy
# runs from a fall (seeds 1000-1999, validated on 2000-2029), and the roll's first wait
# (0.2 -> 0.16 s) from a grid on seeds 0-29 (checked on 100-129 and 200-229).
'''
def oldbody(name):
    return re.search(r"SKILL %s\n(.*?)(?=\nSKILL |\Z)"%name, old, re.S).group(1).strip("\n")
def back_front_tail(off):
    b=oldbody("GetUp_Back")
    i=b.index("KEYFRAME 4")
    t=re.sub(r"KEYFRAME (\d+)", lambda m: f"KEYFRAME {int(m.group(1))+off}", b[i:])
    r2=json.load(open('/tmp/gu/tf2_stage.json'))["rest2"]
    return t.replace("wait 2\n", f"wait {round(r2,4):g}\n", 1)
front = (o["GetUp_Front"][0]+"\n\n# rest, then get up from the front as GetUp_Back does (its keyframes 9-13)\n"+back_front_tail(1)) if use_front else oldbody("GetUp_Front")
back = o["GetUp_Back"][0]+"\n\n# roll onto the front (tuned), settle, then GetUp_Front's keyframes\n"+o["GetUp_Back"][1]
txt=head+"\nSKILL GetUp_Front\n\n"+front.strip("\n")+"\n\n\nSKILL GetUp_Back\n\n"+back.strip("\n")+"\n"
open('/work/main/library/skills/getup.skill','w').write(txt)
