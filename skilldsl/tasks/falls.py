"""The fall test: realistic falls during every skill, and the get-up that follows, one try.

For a seed and a *case* (a skill of A0's, or a random short sequence of them with 0.2 s Stands
between, as the behaviour plays them), the robot starts in Stand (0.5 s), plays the case and is
shoved (`Simulator.push`: a random horizontal velocity kick to the whole body, in a random
direction relative to its heading, at a random moment) until the fall detector
(skilldsl.runtime.falls) says it fell; a shove that does not topple it within 1.5 s is followed
by a harder one. In a sequence case the first pass through the sequence is played unshoved half
of the time, so falls of the skills' own (the transitions, the noise) are collected too (marked
`natural`). At the fall cycle the state is kept (a `Fall`: the world's snapshot and the
controller's commanded pose), and the get-up runs from there exactly as the skill machine
(skilldsl.runtime.machine) runs it under A0's fall rules: first GetUp_Settle (A0's `ON FALL
FIRST` rule: a pose held while the body comes to rest), then the get-up for the way the robot
lies at rest (GetUp_Front from the front, GetUp_Back from the back or a side), then Stand for
SETTLE (0.5 s); up = the detector no longer says lying then. `--first none` chooses the get-up
at the fall cycle instead, by the detector's direction then (the rules before ON FALL FIRST). One try counts; the machine's retries (up to MAX_GETUPS) are reported besides.

Per side (issue 9: get-ups "from the front, the back and either side"): the sideways falls are
split by the side they lean to at the fall (`Fall.side`, the summary's `by_side`), and for each
seed the robot also starts, clean, lying on its left and on its right side (`side_start`: the
clean `lying=` start of Simulator.reset turned onto a side; the detector then says front or
back on the first cycle and the get-up A0's ON FALL rule names for that runs; `clean_sides`).

    python -m skilldsl.tasks.falls --seeds 0-29                 # per case, direction and side
    python -m skilldsl.tasks.falls --seeds 100-129 --skills my_getup.skill --format json
    python -m skilldsl.tasks.falls --seeds 100-129 --compare old_getup.skill   # both, same falls
    python -m skilldsl.tasks.falls --seeds 100-129 --skills my_getup.skill --params RUN/best_params.toml

From Python: `collect(world, skills, seeds)` -> [Fall]; `get_up(world, skills, fall)` ->
GetUpResult (the world is left where the get-up left it); `measure(...)` does both;
`summary(results)` sums up; `side_starts(world, skills, seeds)` -> the clean side starts' [Fall],
`side_summary(results)` sums them up per side.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..runtime.episode import GETUP, Trial, cycles_for, cycles_to_done, getup_key
from ..runtime.falls import angles_from_quat
from ..runtime.machine import MAX_GETUPS, SETTLE

FIRST = "GetUp_Settle"   # A0's ON FALL FIRST rule: played on every fall before the get-up is chosen

SKILLS = ("WalkFront_S", "WalkBack_S", "Turn_L", "Turn_R", "Side_L", "Side_R", "Kick_L", "Stand")
CASES = SKILLS + ("sequence",)
LEAD_IN = 0.5            # s of Stand before the case (the machine's INITIAL)
BETWEEN = 0.2            # s of Stand between a sequence's skills
PUSH_SPEED = (0.35, 1.1) # m/s: the first shove's speed, uniform
PUSH_GROW = 1.4          # each further shove is this much harder
PUSH_EVERY = 1.5         # s: a shove that did not topple the robot is followed by another after this
MAX_PUSHES = 6
CASE_LIMIT = 20.0        # s: a case that has not fallen by then gives no fall
STAY = 2.0               # s of Stand after the machine's settle in which a get-up must not fall again


@dataclass
class Fall:
    """The state at the cycle the detector said "fell" (the get-up starts from the next cycle)."""
    seed: int
    case: str                # a skill name or "sequence"
    skill: str               # the skill playing when it fell
    direction: str           # "front" | "back" (the fall detector's)
    t: float                 # s since the run started
    natural: bool            # no shove before it
    pushes: int
    bearing_deg: float       # which way the torso leans at the fall: 0 front, 180 back, 90 left, -90 right
    k: int                   # the trial's cycle count (the noise stream is per (seed, cycle))
    command: np.ndarray      # the last command (rad) and commanded pose (deg) of the controller
    desired: np.ndarray
    snapshot: object = field(repr=False)
    lies_on: str | None = None   # "left" | "right": the detector says it lies squarely on that side

    @property
    def getup_key(self) -> str:
        """What the machine chooses the get-up by (runtime.episode.getup_key)."""
        return self.lies_on or self.direction

    @property
    def sideways(self) -> bool:
        """Leaning more to a side than to the front or back at the fall."""
        return 45.0 < abs(self.bearing_deg) < 135.0

    @property
    def side(self) -> str | None:
        """"left" | "right": the side a sideways fall leans to (bearing > 0: left); None when
        the fall leans more to the front or back."""
        if not self.sideways:
            return None
        return "left" if self.bearing_deg > 0 else "right"


@dataclass
class GetUpResult:
    fall: Fall
    getup: str               # the first get-up played
    up: bool                 # up after one try (the machine's test: not lying after the settle)
    tries: int               # get-up tries it took the machine to be up (0: still lying after MAX_GETUPS)
    up_after: float | None   # s from the fall until the detector said upright for good (one try), None if not
    stays_up: bool           # up after one try and still up STAY s later in Stand (no new fall)
    end_direction: str | None    # lying which way after the first try (None: up)
    end_roll_deg: float      # the torso's roll and pitch after the first try
    end_pitch_deg: float


def _rng(seed: int, case: str) -> np.random.Generator:
    return np.random.default_rng([int(seed), CASES.index(case), 9])


def case_plan(seed: int, case: str, skills: Mapping) -> tuple[list[tuple[str, float]], bool]:
    """(the case's entries [(skill, seconds)], after the lead-in; whether its first pass is
    played unshoved). A one-shot skill's seconds are at least its length."""
    rng = _rng(seed, case)
    if case != "sequence":
        secs = 6.0 if skills[case].loop else max(skills[case].duration, 2.0)
        return [(case, secs)], False
    moves = [s for s in SKILLS if s != "Stand"]
    out: list[tuple[str, float]] = []
    for i in range(int(rng.integers(3, 7))):
        name = moves[int(rng.integers(len(moves)))]
        secs = skills[name].duration if not skills[name].loop else float(rng.uniform(0.4, 2.5))
        if i:
            out.append(("Stand", BETWEEN))
        out.append((name, secs))
    out.append(("Stand", BETWEEN))
    return out, bool(rng.random() < 0.5)


def _shove(rng: np.random.Generator, world, speed: float) -> None:
    _, yaw = world.torso_pose()
    a = math.radians(yaw) + float(rng.uniform(-math.pi, math.pi))
    world.push([speed * math.cos(a), speed * math.sin(a), 0.0])


def fall_in(world, skills: Mapping, seed: int, case: str) -> Fall | None:
    """Play `case` from the reset pose of `seed` and shove the robot until it falls; None when
    it stands through CASE_LIMIT seconds (or the physics blows up)."""
    plan, calm = case_plan(seed, case, skills)
    rng = _rng(seed, case)
    rng.random(64)                                      # a stream apart from the plan's draws
    world.reset(seed)
    tr = Trial(world, seed)
    cyc = tr.cycle
    first_pass = sum(s for _, s in plan)
    t_push = LEAD_IN + (first_pass if calm else 0.0) + float(rng.uniform(0.2, 2.0 if case != "Kick_L" else 1.6))
    speed = float(rng.uniform(*PUSH_SPEED))
    pushes = 0
    entries = [("Stand", LEAD_IN)] + plan
    i = 0
    while tr.k * cyc < CASE_LIMIT and not tr.stopped:
        name, secs = entries[i]
        tr.set_skill(skills[name])
        end_k = tr.k + max(cycles_for(secs, cyc), cycles_to_done(skills[name], cyc))
        while tr.k < end_k and not tr.stopped:
            push_k = cycles_for(t_push, cyc) if pushes < MAX_PUSHES else end_k
            n = min(end_k, max(push_k, tr.k + 1)) - tr.k
            t_fall = tr.play(n, stop_at_fall=True)
            if t_fall is not None:
                skill = name
                return _fall_state(world, tr, seed, case, skill, t_fall, pushes)
            if pushes < MAX_PUSHES and tr.k >= push_k:
                _shove(rng, world, speed)
                pushes += 1
                speed *= PUSH_GROW
                t_push = tr.k * cyc + PUSH_EVERY
        i = i + 1 if i + 1 < len(entries) else 1
    return None


def _fall_state(world, tr: Trial, seed, case, skill, t_fall, pushes) -> Fall:
    d = world.data
    R = d.xmat[world.torso_id].reshape(3, 3)
    yaw = math.atan2(R[1, 0], R[0, 0])
    up = R[:, 2]                                          # the torso's up axis in the world
    fwd = math.cos(yaw) * up[0] + math.sin(yaw) * up[1]
    left = -math.sin(yaw) * up[0] + math.cos(yaw) * up[1]
    return Fall(seed=int(seed), case=case, skill=skill, direction=tr.falls.direction or "front",
                t=round(float(t_fall), 4), natural=pushes == 0, pushes=pushes,
                bearing_deg=round(math.degrees(math.atan2(left, fwd)), 1), k=tr.k,
                command=tr.command.copy(), desired=tr.desired.copy(), snapshot=world.snapshot(),
                lies_on=tr.falls.side)


def collect(world, skills: Mapping, seeds: Iterable[int], cases: Sequence[str] = CASES) -> list[Fall]:
    """The falls of every (seed, case): one per pair that fell."""
    out = []
    for s in seeds:
        for c in cases:
            f = fall_in(world, skills, int(s), c)
            if f is not None:
                out.append(f)
    return out


SIDES = ("left", "right")


def lie_on_side(world, seed: int, side: str) -> None:
    """`world.reset(seed)` (the noisy reset pose and heading), then the whole robot turned 90°
    about its own forward axis onto its `side` ("left": the left side down, the torso's up axis
    pointing to its left) and lowered onto the ground at rest: the clean `lying=` start of
    Simulator.reset ("front" | "back") for the two sides."""
    import mujoco
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, not {side!r}")
    world.reset(seed)
    m, d = world.model, world.data
    a = world.root_qadr
    ang = -math.pi / 2 if side == "left" else math.pi / 2     # about the body's x axis
    qroll = np.array([math.cos(ang / 2), math.sin(ang / 2), 0.0, 0.0])
    qt = np.zeros(4)
    mujoco.mju_mulQuat(qt, d.qpos[a + 3:a + 7].copy(), qroll)
    d.qpos[a + 3:a + 7] = qt
    d.qvel[:] = 0
    mujoco.mj_kinematics(m, d)
    d.qpos[a + 2] += -world._lowest_point() + 0.001
    mujoco.mj_forward(m, d)


def side_start(world, skills: Mapping, seed: int, side: str) -> Fall:
    """A clean start lying on `side`, as the skill machine meets it: the robot laid on its side
    (`lie_on_side`), the INITIAL Stand plays until the fall detector trips (the first cycle) and
    says front or back (the torso's forward axis below the horizon or not): the Fall of that
    cycle, from which `get_up` plays the get-up the agent's ON FALL rule names for it."""
    lie_on_side(world, seed, side)
    tr = Trial(world, seed)
    tr.set_skill(skills["Stand"])
    t_fall = tr.play(cycles_for(1.0, tr.cycle), stop_at_fall=True)
    if t_fall is None:
        raise RuntimeError(f"seed {seed}: lying on the {side} side, the fall detector did not trip")
    return _fall_state(world, tr, seed, "lying " + side, "Stand", t_fall, 0)


def side_starts(world, skills: Mapping, seeds: Iterable[int], sides: Sequence[str] = SIDES) -> list[Fall]:
    return [side_start(world, skills, int(s), side) for side in sides for s in seeds]


def resume(world, fall: Fall) -> Trial:
    """A Trial at the fall's cycle, as the machine has it there: the world in the fall's state,
    the controller's commands and noise stream where they were, the detector saying lying."""
    world.restore(fall.snapshot)
    tr = Trial(world, fall.seed)
    tr.k = fall.k
    tr.command = fall.command.copy()
    tr.desired = fall.desired.copy()
    tr.falls.lying, tr.falls.direction, tr.falls.side = True, fall.direction, fall.lies_on
    return tr


def get_up(world, skills: Mapping, fall: Fall, *, settle: float = SETTLE, max_getups: int = MAX_GETUPS,
           retries: bool = True, stay: float = STAY, first: str | None = FIRST) -> GetUpResult:
    """The machine's recovery from `fall`: `first` (the ON FALL FIRST skill; None: none) and then
    the get-up for the way the robot lies, else the get-up for the fall's direction at once; then
    Stand for `settle` s; still lying, the get-up for the direction it lies in again, up to
    `max_getups` tries (only with `retries`). Up after the first try, Stand goes on for `stay`
    s more to see whether the robot falls again (`stays_up`)."""
    tr = resume(world, fall)
    cyc = tr.cycle
    settle_n = max(1, int(round(settle / cyc)))
    direction = fall.getup_key
    if first is not None:
        tr.set_skill(skills[first])
        tr.play(cycles_to_done(skills[first], cyc))
        if tr.falls.lying:          # at rest: the get-up for the way it lies (a robot up already is
            direction = getup_key(tr.falls)   # not met here: the settle pose keeps it on the ground)
    chosen = GETUP[direction]
    up1, up_after, end = False, None, (None, 0.0, 0.0)
    tries = tries_up = 0
    while tries < max_getups:
        name = GETUP[direction or "front"]
        tries += 1
        tr.set_skill(skills[name])
        tr.play(cycles_to_done(skills[name], cyc))
        tr.set_skill(skills["Stand"])
        tr.play(settle_n)
        lying = bool(tr.falls.lying)
        if tries == 1:
            up1 = not lying
            ob = world.observe_now()
            _, p, r = angles_from_quat(ob.torso_quat[0])
            end = (tr.falls.direction if lying else None, math.degrees(float(r)), math.degrees(float(p)))
            if up1:
                lyings = np.concatenate([l for o, l, _ in tr.log if len(o)])
                down = np.nonzero(lyings)[0]
                up_after = round((int(down[-1]) + 1 if len(down) else 0) * cyc, 3)
        if not lying:
            tries_up = tries
            break
        if not retries or tr.stopped:
            break
        direction = getup_key(tr.falls)
    stays = False
    if up1:
        stays = tr.play(cycles_for(stay, cyc), stop_at_fall=True) is None and not tr.stopped
    return GetUpResult(fall, chosen, up1, tries_up, up_after, stays, end[0], round(end[1], 1), round(end[2], 1))


def measure(world, skills: Mapping, seeds: Iterable[int], cases: Sequence[str] = CASES,
            falls: Sequence[Fall] | None = None, retries: bool = True, first: str | None = FIRST) -> list[GetUpResult]:
    if falls is None:
        falls = collect(world, skills, seeds, cases)
    return [get_up(world, skills, f, retries=retries, first=first) for f in falls]


def _row(rs: Sequence[GetUpResult]) -> dict:
    n = len(rs)
    ups = sum(r.up for r in rs)
    t = [r.up_after for r in rs if r.up_after is not None]
    return {"falls": n, "up_one_try": ups, "rate": round(ups / n, 3) if n else None,
            "stays_up": sum(r.stays_up for r in rs),
            "up_within_retries": sum(r.tries > 0 for r in rs),
            "mean_time_to_up_s": round(float(np.mean(t)), 2) if t else None}


def _side_row(rs: Sequence[GetUpResult]) -> dict:
    """A row, and per first get-up played: [up in one try, tries]; the seeds not up in one try
    (`failed_seeds`) and, for falls of the fall test, [seed, case] of each (`failed`)."""
    out = _row(rs)
    out["by_getup"] = {g: [sum(r.up for r in rs if r.getup == g), sum(r.getup == g for r in rs)]
                       for g in GETUP.values() if any(r.getup == g for r in rs)}
    failed = sorted((r.fall.seed, r.fall.case) for r in rs if not r.up)
    out["failed_seeds"] = [s for s, _ in failed]
    if any(c in CASES for _, c in failed):
        out["failed"] = [[s, c] for s, c in failed]
    return out


def summary(results: Sequence[GetUpResult]) -> dict:
    """Success rates (one try) per case, per direction, sideways falls (also split by the side
    they lean to at the fall, `by_side`: Fall.side), natural falls; mean time to up."""
    row = _row
    out = {"all": row(results), "by_direction": {}, "by_side": {}, "by_case": {}}
    for d in ("front", "back"):
        out["by_direction"][d] = row([r for r in results if r.fall.direction == d])
        out["by_direction"][d + " (sideways)"] = row([r for r in results if r.fall.direction == d and r.fall.sideways])
    for side in SIDES:
        out["by_side"][side + " (sideways)"] = _side_row([r for r in results if r.fall.side == side])
    for c in CASES:
        rs = [r for r in results if r.fall.case == c]
        if rs:
            out["by_case"][c] = row(rs)
    out["natural"] = row([r for r in results if r.fall.natural])
    out["failures"] = [{"seed": r.fall.seed, "case": r.fall.case, "skill": r.fall.skill, "dir": r.fall.direction,
                        "bearing_deg": r.fall.bearing_deg, "natural": r.fall.natural, "then": r.end_direction,
                        "roll": r.end_roll_deg, "pitch": r.end_pitch_deg, "tries": r.tries,
                        "up_then_fell": r.up and not r.stays_up}
                       for r in results if not r.stays_up]
    return out


def side_summary(results: Sequence[GetUpResult]) -> dict:
    """The clean side starts' results (`side_start`) per side: a row with the get-ups the
    detector chose ("by_getup": [up in one try, tries]) and the seeds not up in one try."""
    return {side: _side_row([r for r in results if r.fall.case == "lying " + side]) for side in SIDES}


def parse_seeds(text: str) -> list[int]:
    """"0-29" or "1,5,9" or "0-9,100-109"."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if "-" in part[1:]:
            a, b = part.split("-", 1) if not part.startswith("-") else (part, part)
            out.extend(range(int(a), int(b) + 1))
        elif part:
            out.append(int(part))
    return out


def _skills(paths: Sequence[str], robot_type: int, params: Sequence[str] = ()) -> dict:
    from ..sim.load import compile_file, library_skills
    skills = library_skills(robot_type)
    for p in paths:
        sk, diags = compile_file(p, tuple(params), robot_type)
        if not sk:
            raise SystemExit("\n".join(d.render() for d in diags) or f"{p}: no skills")
        skills.update(sk)
    return skills


def _line(name: str, r: dict) -> str:
    if not r["falls"]:
        return f"{name:22s} no falls"
    t = "-" if r["mean_time_to_up_s"] is None else f"{r['mean_time_to_up_s']:.2f} s"
    return (f"{name:22s} {r['up_one_try']:4d}/{r['falls']:<4d} up in one try ({100 * r['rate']:5.1f}%), "
            f"{r['stays_up']} still up {STAY:g} s later, {r['up_within_retries']} within {MAX_GETUPS} tries, "
            f"mean time to up {t}")


def _getups(r: dict) -> str:
    """"; GetUp_Back 17/17, GetUp_Front 0/13; not up in one try: seeds 100, 103 (Side_L)" (a
    side row's extras: the first get-up's one-try ups per get-up played, the failed seeds)."""
    g = ", ".join(f"{k} {u}/{n}" for k, (u, n) in r.get("by_getup", {}).items())
    failed = r.get("failed") or [[s, None] for s in r.get("failed_seeds") or []]
    seeds = ", ".join(f"{s} ({c})" if c else str(s) for s, c in failed)
    return (f"; {g}" if g else "") + (f"; not up in one try: seeds {seeds}" if seeds else "")


def _print(s: dict, title: str, failures: bool) -> None:
    print(title)
    print(_line("all", s["all"]))
    for k, r in s["by_direction"].items():
        print(_line(k, r))
    for k, r in s["by_side"].items():
        print(_line(k, r) + _getups(r))
    for k, r in s["clean_sides"].items() if s.get("clean_sides") else ():
        print(_line(f"{k} (clean start)", r) + _getups(r))
    for k, r in s["by_case"].items():
        print(_line(k, r))
    print(_line("natural falls", s["natural"]))
    if failures:
        for f in s["failures"]:
            print(f"  failed: {f}")


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m skilldsl.tasks.falls", description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="0-29", help="seeds, e.g. 0-29 or 100-129 (default 0-29)")
    ap.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    ap.add_argument("--skills", nargs="*", default=[], metavar="FILE",
                    help=".skill files whose skills replace the library's (e.g. a candidate getup.skill)")
    ap.add_argument("--params", action="append", default=[], metavar="FILE",
                    help="parameter file for the --skills files' PARAMs (e.g. a getup run's best_params.toml); "
                         "repeatable, later ones override earlier")
    ap.add_argument("--compare", metavar="FILE",
                    help="also run the get-ups of this .skill file (e.g. an older getup.skill) from the same falls")
    ap.add_argument("--robot-type", type=int, default=0)
    ap.add_argument("--format", choices=("text", "json"), default="text")
    ap.add_argument("--show-failures", action="store_true", help="one line per failed get-up (text format)")
    ap.add_argument("--first", default=FIRST, metavar="SKILL",
                    help=f"the skill every fall plays before the get-up is chosen by how the robot lies at rest "
                         f"(A0's ON FALL FIRST rule; default {FIRST}); 'none': choose at the fall cycle")
    ap.add_argument("--no-clean-sides", action="store_true",
                    help="skip the clean starts lying on the left and on the right side (one per seed and side)")
    a = ap.parse_args(argv)
    from ..sim import Simulator
    world = Simulator(robot_type=a.robot_type, noise=True)
    if a.params and not a.skills:
        ap.error("--params sets the PARAMs of the --skills files: give --skills too")
    skills = _skills(a.skills, a.robot_type, a.params)
    first = None if a.first.lower() == "none" else a.first
    if first is not None and first not in skills:
        ap.error(f"--first {a.first}: no such skill (the library's and --skills files' are: "
                 f"{', '.join(sorted(skills))})")
    t0 = time.perf_counter()
    seeds = parse_seeds(a.seeds)
    falls = collect(world, skills, seeds, a.cases)
    starts = [] if a.no_clean_sides else side_starts(world, skills, seeds)
    runs = [("get-ups: " + (", ".join(a.skills) or "the library's"), skills)]
    if a.compare:
        other = dict(skills)
        other.update({n: s for n, s in _skills([a.compare], a.robot_type).items() if n in GETUP.values()})
        runs.append((f"get-ups: {a.compare}", other))
    out = []
    for title, sk in runs:
        s = summary(measure(world, sk, (), falls=falls, first=first))
        s.update(getups=title, seeds=a.seeds, first=first)
        if starts:
            s["clean_sides"] = side_summary(measure(world, sk, (), falls=starts, first=first))
        out.append(s)
    wall = round(time.perf_counter() - t0, 1)
    if a.format == "json":
        print(json.dumps(out if a.compare else out[0], indent=1))
        return 0
    print(f"seeds {a.seeds}, cases {', '.join(a.cases)}: {len(falls)} falls "
          f"({sum(f.direction == 'front' for f in falls)} front, {sum(f.direction == 'back' for f in falls)} back; "
          f"sideways {sum(f.side == 'left' for f in falls)} to the left, {sum(f.side == 'right' for f in falls)} "
          f"to the right)" + (f"; clean starts lying on each side: {len(seeds)}" if starts else ""))
    for s in out:
        _print(s, s["getups"], a.show_failures)
    print(f"wall {wall} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
