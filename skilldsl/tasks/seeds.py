"""The seed skills' acceptance criteria, measured over seeded noisy runs (docs/skills.md).

    skilldsl seedcheck [--runs 10] [--first-seed 0] [--skill NAME ...] [--robot-type 0] [--format json]

prints, per skill, the figures and whether the criterion holds; exit status 0 when all hold,
1 otherwise. From Python: `run_checks(names, runs=10, first_seed=0)` -> [Check].
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from ..runtime import run_many, run_plan
from .skills import Kick, WalkFront

LOCO_SECONDS = 15.0
STOP_SECONDS = 3.0        # of Stand after a walk, turn or side step: the behaviour stops every one
STAND_SECONDS = 30.0
LEAD_IN = 0.5


@dataclass
class Check:
    skill: str
    criterion: str
    passed: bool
    figures: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"skill": self.skill, "criterion": self.criterion, "passed": self.passed, "figures": self.figures}




def _r(v, n=3):
    return round(float(v), n)


def check_stand(sim, skills, seeds):
    runs = len(seeds)
    rs = run_many(sim, skills, [("Stand", 1.0), ("Stand", STAND_SECONDS)], seeds, recover=False)
    falls = sum(r.fell for r in rs)
    tilt = max(max(r.pitch_peak_deg, r.roll_peak_deg) for r in rs)
    return Check("Stand", "30 s without a fall, torso within 2 deg of level (after a 1 s settle)",
                 falls == 0 and tilt <= 2.0, {"runs": runs, "falls": falls, "peak_tilt_deg": _r(tilt, 2),
                                              "mean_abs_pitch_deg": _r(np.mean([abs(r.pitch_mean_deg) for r in rs]), 2)})


def _loco(sim, skills, name, seeds, at=(0.0, 0.0, 0.0)):
    """Stand, the skill for LOCO_SECONDS, then Stand again for STOP_SECONDS: the figures are
    measured over the skill's entry alone; a fall after it is a fall on stopping. `at`: the
    start (x, y, yaw); a side step or turn from the centre spot meets no goal, a walk starts as
    the walk tasks do, facing across the field."""
    return run_many(sim, skills, [("Stand", LEAD_IN), (name, LOCO_SECONDS), ("Stand", STOP_SECONDS)], seeds,
                    recover=False, measure_from=1, measure_to=1, at=at)


def _common(rs):
    """(runs that did not fall in the skill, figures). `stopped`: runs that then stood
    STOP_SECONDS without a fall (the skill machine stops a skill into Stand every time)."""
    t_stop = LEAD_IN + LOCO_SECONDS
    ok = [r for r in rs if not r.falls or r.falls[0] >= t_stop]
    return ok, {"runs": len(rs), "no_fall": len(ok), "fall_times": [r.falls[0] for r in rs if r.falls and r.falls[0] < t_stop],
                "stopped": sum(not r.falls for r in rs),
                "stop_fall_after_s": [_r(r.falls[0] - t_stop, 2) for r in rs if r.falls and r.falls[0] >= t_stop],
                "pitch_mean_deg": _r(np.mean([r.pitch_mean_deg for r in rs]), 1),
                "flight_fraction": _r(np.mean([r.flight_fraction for r in rs]), 3)}


def _stops(fig, runs) -> bool:
    return fig["stopped"] >= math.ceil(0.9 * runs)


_STOP = f", then {STOP_SECONDS:g} s of Stand without a fall in 9 of 10"


def check_walk(sim, skills, name, seeds, sign):
    runs = len(seeds)
    rs = _loco(sim, skills, name, seeds, at=WalkFront.start_at)
    ok, fig = _common(rs)
    speeds = [sign * r.forward_m / r.measured_seconds for r in ok]
    drift = max((r.lateral_drift_m for r in ok), default=float("nan"))
    straight = sum(r.lateral_drift_m < 1.0 for r in ok)
    fig.update({"speed_mps_mean": _r(np.mean(speeds) if speeds else 0), "speed_mps_min": _r(min(speeds, default=0)),
                "lateral_drift_m_max": _r(drift, 2), "runs_drift_under_1m": straight,
                "lateral_m_mean_abs": _r(np.mean([abs(r.lateral_m) for r in ok]) if ok else 0, 2), "turn_deg_mean_abs": _r(np.mean([abs(r.turn_deg) for r in ok]) if ok else 0, 1)})
    dirw = "forward" if sign > 0 else "backward"
    passed = len(ok) >= math.ceil(0.9 * runs) and (speeds and np.mean(speeds) >= 0.2) and straight >= math.ceil(0.9 * runs)
    return Check(name, f"15 s, no fall in 9 of 10, {dirw} >= 0.2 m/s, lateral drift < 1 m in 9 of 10" + _STOP,
                 bool(passed and _stops(fig, runs)), fig)


def check_side(sim, skills, name, seeds, sign):
    runs = len(seeds)
    rs = _loco(sim, skills, name, seeds)
    ok, fig = _common(rs)
    speeds = [sign * r.lateral_m / r.measured_seconds for r in ok]
    fig.update({"side_speed_mps_mean": _r(np.mean(speeds) if speeds else 0), "side_speed_mps_min": _r(min(speeds, default=0)),
                "forward_m_mean": _r(np.mean([r.forward_m for r in ok]) if ok else 0, 2),
                "turn_deg_mean": _r(np.mean([r.turn_deg for r in ok]) if ok else 0, 1)})
    passed = len(ok) >= math.ceil(0.9 * runs) and speeds and np.mean(speeds) >= 0.05
    return Check(name, "15 s, >= 0.05 m/s sideways, no fall in 9 of 10" + _STOP, bool(passed and _stops(fig, runs)), fig)


def check_turn(sim, skills, name, seeds, sign):
    runs = len(seeds)
    rs = _loco(sim, skills, name, seeds)
    ok, fig = _common(rs)
    rates = [sign * r.turn_deg / r.measured_seconds for r in ok]
    fig.update({"turn_dps_mean": _r(np.mean(rates) if rates else 0, 1), "turn_dps_min": _r(min(rates, default=0), 1),
                "displacement_m_mean": _r(np.mean([math.hypot(r.forward_m, r.lateral_m) for r in ok]) if ok else 0, 2)})
    passed = len(ok) >= math.ceil(0.9 * runs) and rates and np.mean(rates) >= 20
    return Check(name, "15 s, >= 20 deg/s, no fall in 9 of 10" + _STOP, bool(passed and _stops(fig, runs)), fig)


def check_kick(sim, skills, name, seeds):
    runs = len(seeds)
    ball = Kick.ball_for(name)
    rs = run_many(sim, skills, [("Stand", 1.0), (name, 4.0)], seeds, recover=False, ball=ball)
    dist = [float(r.ball_displacement[0]) for r in rs]
    good = sum(d >= 1.5 for d in dist)
    fig = {"runs": runs, "ball_forward_m_mean": _r(np.mean(dist), 2), "ball_forward_m_min": _r(min(dist), 2),
           "ball_lateral_m_mean": _r(np.mean([r.ball_displacement[1] for r in rs]), 2),
           "runs_1.5m_or_more": good, "kicker_fell": sum(r.fell for r in rs), "ball_start": list(ball)}
    return Check(name, "from Stand behind the ball, the ball travels >= 1.5 m forward (in 9 of 10)",
                 good >= math.ceil(0.9 * runs), fig)


def check_getup(sim, skills, name, seeds, lying):
    runs = len(seeds)
    ups = 0
    secs = []
    for s in seeds:
        # one try: the get-up once, then Stand; no second attempt (recover=False)
        r = run_plan(sim, skills, [(name, 0.0), ("Stand", 2.0)], s, recover=False, start=lying)
        pos, _ = sim.torso_pose()
        up = not r.falls and pos[2] > 0.8 * sim.robot.standing_torso_z and abs(r.pitch_mean_deg) < 15
        ups += up
        secs.append(r.sim_seconds)
    return Check(name, f"from a fall on the {lying}, back to Stand (and still up 2 s later), one try each, in 9 of 10",
                 ups >= math.ceil(0.9 * runs), {"runs": runs, "up": ups, "sim_seconds_mean": _r(np.mean(secs), 2)})


def run_checks(names=None, runs=10, robot_type=0, noise=True, progress=None, first_seed=0) -> list[Check]:
    """The criteria of `names` (default: every seed skill) on seeds first_seed .. first_seed+runs-1."""
    from ..sim import Simulator
    from ..sim.load import library_skills
    sim = Simulator(robot_type=robot_type, noise=noise)
    skills = library_skills(robot_type)
    seeds = list(range(int(first_seed), int(first_seed) + int(runs)))
    table = {
        "Stand": lambda: check_stand(sim, skills, seeds),
        "WalkFront_S": lambda: check_walk(sim, skills, "WalkFront_S", seeds, 1),
        "WalkBack_S": lambda: check_walk(sim, skills, "WalkBack_S", seeds, -1),
        "Side_L": lambda: check_side(sim, skills, "Side_L", seeds, 1),
        "Side_R": lambda: check_side(sim, skills, "Side_R", seeds, -1),
        "Turn_L": lambda: check_turn(sim, skills, "Turn_L", seeds, 1),
        "Turn_R": lambda: check_turn(sim, skills, "Turn_R", seeds, -1),
        "Kick_L": lambda: check_kick(sim, skills, "Kick_L", seeds),
        "Kick_R": lambda: check_kick(sim, skills, "Kick_R", seeds),
        "GetUp_Front": lambda: check_getup(sim, skills, "GetUp_Front", seeds, "front"),
        "GetUp_Back": lambda: check_getup(sim, skills, "GetUp_Back", seeds, "back"),
    }
    out = []
    for n in names or table:
        if n not in table:
            raise KeyError(f"no criterion for {n} (known: {', '.join(table)})")
        t0 = time.perf_counter()
        c = table[n]()
        c.figures["wall_s"] = _r(time.perf_counter() - t0, 1)
        out.append(c)
        if progress:
            progress(c)
    return out


def _line(c: Check) -> str:
    figs = ", ".join(f"{k} {v}" for k, v in c.figures.items())
    return f"{'PASS' if c.passed else 'FAIL'}  {c.skill:<12} {c.criterion}\n      {figs}"


def cmd_seedcheck(args) -> int:
    try:
        checks = run_checks(args.skill, args.runs, args.robot_type, not args.no_noise,
                            progress=None if args.format == "json" else (lambda c: print(_line(c), flush=True)),
                            first_seed=args.first_seed)
    except KeyError as exc:
        print(f"skilldsl seedcheck: {exc.args[0]}", file=sys.stderr)
        return 2
    if args.format == "json":
        print(json.dumps([c.to_json() for c in checks], indent=2))
    return 0 if all(c.passed for c in checks) else 1
