import sys, pickle, time
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.tasks import falls as F
from skilldsl.tasks.falls import parse_seeds
w=Simulator(0); sk=library_skills(0)
seeds=parse_seeds(sys.argv[1]); out=sys.argv[2]
t=time.time()
fs=F.collect(w, sk, seeds)
pickle.dump(fs, open(out,'wb'))
print(len(fs), time.time()-t)
