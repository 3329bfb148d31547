"""Transitions out of a skill (what the tasks do not measure): seeds 100-129, no recovery,
[Stand 0.5, SKILL 2, Stand 3], [Stand 0.5, SKILL 2, WalkFront_S 5], [Stand 0.5, WalkFront_S 3, SKILL 2, WalkFront_S 3].

    python docs/results/issue9/transitions.py library/skills/turn.skill Turn_L   # the library skill
    python docs/results/issue9/transitions.py OTHER.skill Turn_L                 # another version of it
"""
import sys
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills, compile_file
from skilldsl.runtime import run_many
sim = Simulator(); sk = library_skills()
if len(sys.argv) > 1:
    sk.update(compile_file(sys.argv[1])[0])
name = sys.argv[2] if len(sys.argv) > 2 else "Turn_L"
seeds = list(range(100, 130))
for plan in ([("Stand", 0.5), (name, 2.0), ("Stand", 3.0)],
             [("Stand", 0.5), (name, 2.0), ("WalkFront_S", 5.0)],
             [("Stand", 0.5), ("WalkFront_S", 3.0), (name, 2.0), ("WalkFront_S", 3.0)]):
    rs = run_many(sim, sk, plan, seeds, recover=False)
    print(plan, "fell", sum(r.fell for r in rs), "of", len(rs), [r.falls[0] for r in rs if r.falls][:8])
