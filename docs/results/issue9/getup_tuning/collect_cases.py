import sys, pickle, time
from skilldsl.sim import Simulator
from skilldsl.sim.load import library_skills
from skilldsl.tasks import falls as F
w=Simulator(0); sk=library_skills(0)
fs=F.collect(w, sk, F.parse_seeds(sys.argv[1]), sys.argv[3].split(","))
pickle.dump(fs, open(sys.argv[2],'wb')); print(len(fs), sum(f.direction=="front" for f in fs))
