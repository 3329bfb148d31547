"""The get-up task: one get-up from a realistic fall, the way the skill machine plays it.

    skilldsl optimize my_getup.skill --skill GetUp_Back --task getup --budget 3000 --popsize 15 --avg 10

The falls come from the fall test (skilldsl/tasks/falls.py): for every training seed and case
(a shove during each of A0's skills, or during a random sequence of them) the robot is pushed
until it falls, and the seed's clean starts lying on either side are added. The pool keeps the
falls whose first get-up (the agent's ON FALL rule: the side it lies squarely on, else front or
back) is the skill optimised. An evaluation with seed s plays the candidate once from fall
s mod N of the pool, then Stand for the machine's settle (0.5 s), then 2 s more of Stand:

    fitness = 1 - TIME_WEIGHT x (seconds from the fall until up)   up in one try and still up
            = 0                                                    otherwise (`fell` in the summaries)

so the search prefers a get-up that always works and, among those, the faster one. The pool is
built once per worker process from the task's other skills (the library's walks, turns, side
steps and kick, unless the skill file defines them) and takes a few seconds of simulation per
training seed. The pool's seeds are training seeds: the harness's re-evaluation draws from the
same pool, so the held-out figure comes from the fall test on other seeds,
`python -m skilldsl.tasks.falls --seeds 100-129 --skills my_getup.skill`.
"""

from __future__ import annotations

from .base import Evaluation
from .skills import SUPPORT_FILES, SkillTask

POOL_SEEDS = "1000-1029"      # training seeds (the fall test's held-out sets: 0-29, 100-129, 300-499)
TIME_WEIGHT = 0.02            # fitness lost per second to get up: a failure costs as much as 50 s
_POOLS: dict = {}             # per process: (task key, seeds, cases) -> [Fall]


class GetUp(SkillTask):
    name = "getup"
    unit = "up"
    penalty = 0.0
    heading_limit_deg = None
    recover = False
    support = SUPPORT_FILES + ("walk.skill", "turn.skill", "side.skill", "kick.skill")

    def _spec(self) -> tuple[tuple[int, ...], tuple[str, ...]]:
        from . import falls as F      # not at import: `python -m skilldsl.tasks.falls` runs that module
        seeds = self.opts.get("pool_seeds", POOL_SEEDS)
        seeds = tuple(F.parse_seeds(seeds) if isinstance(seeds, str) else (int(s) for s in seeds))
        cases = tuple(self.opts.get("cases") or F.CASES)
        bad = [c for c in cases if c not in F.CASES]
        if bad or not seeds:
            raise ValueError(f"getup task: cases must be among {', '.join(F.CASES)} and seeds not empty")
        return seeds, cases

    def pool(self) -> list:
        """The training falls whose first get-up is this skill (built once per process)."""
        from . import falls as F
        seeds, cases = self._spec()
        key = (self._key, seeds, cases)
        hit = _POOLS.get(key)
        if hit is None:
            w = self._world()
            skills = self.compile_skills(self.space().defaults)
            falls = F.collect(w.sim, skills, seeds, cases) + F.side_starts(w.sim, skills, seeds)
            hit = [f for f in falls if F.GETUP[f.getup_key] == self.skill]
            if not hit:
                raise ValueError(f"getup task: no fall of seeds {seeds[0]}-{seeds[-1]} is one {self.skill} "
                                 f"gets up from (the agent's get-ups: {', '.join(sorted(set(F.GETUP.values())))})")
            if len(_POOLS) > 4:
                _POOLS.clear()
            _POOLS[key] = hit
        return hit

    def evaluate(self, x, seed):
        from . import falls as F
        pool = self.pool()
        fall = pool[int(seed) % len(pool)]
        # the get-up chosen at the fall cycle, as the pool above (no ON FALL FIRST skill before it)
        r = F.get_up(self._world().sim, self.compile_skills(x), fall, retries=False, first=None)
        ok = bool(r.up and r.stays_up)
        fitness = 1.0 - TIME_WEIGHT * float(r.up_after) if ok else 0.0
        return Evaluation(fitness, {"fell": not ok, "falls": int(not ok), "up": bool(r.up), "stays_up": bool(r.stays_up),
                                    "up_after_s": r.up_after, "fall_case": fall.case, "fall_seed": fall.seed})

    def evaluate_many(self, x, seeds) -> list:
        return [self.evaluate(x, s) for s in seeds]

    def describe(self):
        seeds, cases = self._spec()
        return {**super().describe(), "pool_seeds": f"{seeds[0]}-{seeds[-1]}" if list(seeds) == list(
            range(seeds[0], seeds[-1] + 1)) else list(seeds), "cases": list(cases), "time_weight": TIME_WEIGHT}


__all__ = ["GetUp", "POOL_SEEDS", "TIME_WEIGHT"]
