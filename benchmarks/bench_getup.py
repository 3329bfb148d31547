"""Get-ups from realistic falls: one-try success and time to get up. Prints figures; not a test.

    python benchmarks/bench_getup.py [--seeds 100-129] [--skills FILE.skill ...] [--format json]

The same as `python -m skilldsl.tasks.falls` (skilldsl/tasks/falls.py): for each seed, a shove
topples the robot during every skill of A0 (WalkFront_S, WalkBack_S, Turn_L, Turn_R, Side_L,
Side_R, Kick_L, Stand) and during a random sequence of them with 0.2 s Stands between; from the
fall cycle the get-up for the fall detector's direction runs as the skill machine runs it (then
Stand 0.5 s; up = the detector says upright). Per case, per direction (and the falls that lean
sideways), per side (the sideways falls by the side they lean to, and clean starts lying on the
left and on the right side, one per seed), and the natural falls of the sequences: one-try
success, success within the machine's 5 tries, and the mean time from the fall to upright. `--skills` replaces the library's
skills with a file's (a candidate getup.skill). Seeds 100-129 are held out: the get-ups were
tuned on falls from seeds 1000-1059. Wall time: ~1-3 min for 30 seeds (270 falls, 60 side starts) on one core.
"""

from __future__ import annotations

import sys

from skilldsl import lang  # noqa: F401  (skill.py needs the front end imported first)
from skilldsl.tasks.falls import main

if __name__ == "__main__":
    argv = sys.argv[1:]
    if not any(a == "--seeds" or a.startswith("--seeds=") for a in argv):
        argv = ["--seeds", "100-129", *argv]
    sys.exit(main(argv))
