"""Where the controller meets the world: a `Trial` plays compiled skills on a world (the
simulator) through one servo model and one fall detector, and `run_plan` / `run_many` give the
plan semantics that tasks, the command line and the seed checks use.

Execution: between decisions the commands of a keyframe skill depend only on time and seeded
noise, so a stretch of cycles (a *segment*) is computed first and rolled out by the world in C
(`Simulator.rollout`, i.e. `mujoco.rollout`). Events that depend on the state (a fall, the
physics blowing up) are found afterwards from the segment's per-cycle observations; when one
happens at cycle c, the world is put back at the segment's start and rolled out again to c
exactly, and the run continues from there. Results equal those of the per-cycle path
(`segments=False`, one `mj_step` call per cycle) bit for bit: the commands are the same
numbers, rollout steps the same physics, and the warm start travels with every snapshot.
Keyframes with gain scales (setScale) change the servos mid-segment and run per cycle.

    world = Simulator(robot_type=0)
    res = run_plan(world, skills, [("Stand", 0.5), ("WalkFront_S", 15.0)], seed=3)
    many = run_many(world, skills, plan, seeds=range(10))      # one rollout call for all seeds
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence

import numpy as np

from .falls import FallDetector, angles_from_quat, nose_down_from_quat, side_from_quat
from .player import EPS, KeyframePlayer
from .result import RunResult, measure
from .servo import Servo

GETUP = {"front": "GetUp_Front", "back": "GetUp_Back", "left": "GetUp_Back", "right": "GetUp_Back"}


def getup_key(falls) -> str:
    """What a get-up is chosen by: the side a robot lies squarely on, else front or back."""
    return falls.side or falls.direction or "front"
SUPPORT_SKILLS = ("Stand", *GETUP.values())   # what a run uses besides its own skills: the lead-in and recovery
STAND_AFTER_GETUP = 0.5   # s of Stand after a get-up before the plan resumes
MAX_GETUPS = 3            # get-up attempts per fall
GETUP_SLACK = 30.0        # s a get-up may run past its plan entry's end before the run gives up
HARD_LIMIT_S = 600.0      # no run simulates longer than this, whatever its skills' waits say
TIME_LIMIT_SLACK = 60.0   # a plan may run this much past the sum of its entries (get-ups)
CHUNK = 50                # cycles of a segment's first rollout call (a fall there replays at most this)
CHUNK_MAX = 200           # each call that ends without a fall doubles the next, up to this
BATCH_CHUNK = 125         # the same in run_many (2.5 s: fewer calls; a fall wastes at most this)


class PlanError(ValueError):
    """A plan that names a skill the run was not given (or is otherwise malformed)."""


def cycles_for(seconds: float, cycle: float) -> int:
    """Cycles until `seconds` have passed: the smallest n with n * cycle >= seconds - 1e-9."""
    if seconds <= 1e-9:
        return 0
    n = max(0, int(math.ceil((seconds - 1e-9) / cycle)))
    while n > 0 and (n - 1) * cycle >= seconds - 1e-9:
        n -= 1
    while n * cycle < seconds - 1e-9:
        n += 1
    return n


def cycles_to_done(skill, cycle: float) -> int:
    """Cycles a one-shot skill takes to play all its keyframes (0 for a LOOP skill)."""
    if skill.loop:
        return 0
    return cycles_for(sum(k.wait for k in skill.keyframes) - EPS, cycle)


def _uses_scales(skill) -> bool:
    return any(any(v != 1.0 for v in k.scales.values()) for k in skill.keyframes)


class Trial:
    """The controller side of one run: keyframe player, servo (with the run's command noise)
    and fall detector, driving `world` from its current state. `play(n)` runs n cycles."""

    def __init__(self, world, seed: int = 0, *, segments: bool = True, noise_deg: float | None = None,
                 limit_s: float = HARD_LIMIT_S):
        self.world = world
        self.cycle = world.cycle
        robot = world.robot
        self.max_torque = robot.control.max_torque
        if noise_deg is None:
            noise_deg = world.noise_cmd_deg if world.noise else 0.0
        self.servo = Servo(robot, noise_deg)
        self.noise = self.servo.noise(seed)
        self.player = KeyframePlayer(robot.joint_names, self.cycle)
        self.falls = FallDetector(robot.standing_torso_z)
        self.segments = bool(segments)
        self.k = 0
        self.limit_cycles = cycles_for(min(float(limit_s), HARD_LIMIT_S), self.cycle)
        self.command = world.joint_angles()
        self.desired = np.degrees(self.command)
        self.unstable = False
        self.time_limited = False
        self._scaled = False
        self.log: list = []          # (Observations, lying, skill name) per played segment
        self.initial = world.observe_now()

    # -- skills ----------------------------------------------------------------------------------
    def set_skill(self, skill) -> None:
        self.player.start(skill, self.desired)

    @property
    def skill(self):
        return self.player.skill

    @property
    def done(self) -> bool:
        return self.player.done

    @property
    def stopped(self) -> bool:
        return self.unstable or self.time_limited

    # -- cycles ----------------------------------------------------------------------------------
    def play(self, n: int, stop_at_fall: bool = False) -> float | None:
        """Play the active skill for up to `n` cycles. Stops early at a fall (when asked), when
        the physics blows up, or at the run's time limit. Returns the fall's time, or None."""
        if self.stopped or n <= 0:
            return None
        if self.k + n > self.limit_cycles:
            n = self.limit_cycles - self.k
            if n <= 0:
                self.time_limited = True
                return None
            hit_limit = True
        else:
            hit_limit = False
        w = self.world
        n0 = self.player.n
        desired, scales = self.player.segment(n)
        cmds = self.servo.commands(desired, self.command, self.noise.block(self.k, n))
        scaled = bool(np.any(scales != 1.0))
        if self.segments and not scaled and not self._scaled:
            ob, ob_lying, cut, fell = self._roll(cmds, CHUNK, stop_at_fall)
        else:
            parts, lyings = [], []
            cut, fell = n, None
            for i in range(n):
                if scaled or self._scaled:
                    w.set_gain_scales(scales[i])
                    self._scaled = bool(np.any(scales[i] != 1.0))
                o = w.step_cycle(cmds[i])
                c, f, lying = self._detect(o, stop_at_fall)
                if c == 0:                     # the physics blew up in this cycle: drop it
                    cut = i
                    break
                parts.append(o)
                lyings.append(lying)
                if f is not None and fell is None:
                    fell = f
                if f is not None and stop_at_fall:
                    cut = i + 1
                    break
            ob = _concat(parts) if parts else w.observe_now().head(0)
            ob_lying = np.concatenate(lyings) if lyings else np.zeros(0, dtype=bool)
        if cut < n:
            self.player.n = n0 + cut
        if cut > 0:
            self.command = cmds[cut - 1]
            self.desired = desired[cut - 1]
        self.k += cut
        self.log.append((ob, ob_lying, getattr(self.player.skill, "name", None)))
        if hit_limit and cut == n and not self.unstable:
            self.time_limited = True
        return fell

    def _roll(self, cmds: np.ndarray, chunk: int, stop_at_fall: bool):
        """Roll `cmds` (cycles, joints) out from the world's state in chunks of `chunk` cycles.
        At a fall (when asked to stop there) or a blow-up the world is put back at its chunk's
        start and rolled to that cycle. A chunk that ends without a fall doubles the next, up to
        `max(chunk, CHUNK_MAX)` cycles: a long open-loop segment costs a few calls, a fall early in
        it replays at most `chunk`. Returns (observations, lying per cycle, cycles played, time of
        the first fall or None)."""
        w = self.world
        n = len(cmds)
        parts, lyings = [], []
        cut, fell = 0, None
        top = max(chunk, CHUNK_MAX)
        while cut < n:
            m = min(chunk, n - cut)
            snap = w.snapshot()
            ob = w.rollout(cmds[None, cut:cut + m], [snap])[0]
            c, f, lying = self._detect(ob, stop_at_fall)
            if c < m:
                w.restore(snap)
                if c > 0:
                    w.rollout(cmds[None, cut:cut + c], [snap])
                ob = ob.head(c)
            parts.append(ob)
            lyings.append(lying)
            if f is not None and fell is None:
                fell = f
            cut += c
            if c < m or (f is not None and stop_at_fall):
                break
            if f is None:
                chunk = min(2 * chunk, top)
        return _concat(parts), np.concatenate(lyings), cut, fell

    def _detect(self, ob, stop_at_fall: bool) -> tuple[int, float | None, np.ndarray]:
        """(cycles to keep, time of the first fall or None, lying per kept cycle) of a segment's
        observations; sets `unstable` when the physics blew up (the cycle that did is dropped)."""
        bad = np.nonzero(ob.unstable)[0]
        end = int(bad[0]) if len(bad) else len(ob)
        yaw, pitch, roll = angles_from_quat(ob.torso_quat[:end])
        first, lying = self.falls.scan(ob.time[:end], ob.torso_pos[:end, 2], pitch, roll,
                                       nose_down_from_quat(ob.torso_quat[:end]), stop_at_fall=stop_at_fall,
                                       side=side_from_quat(ob.torso_quat[:end]))
        t_fall = None if first is None else float(ob.time[first])
        if first is not None and stop_at_fall:
            return first + 1, t_fall, lying
        if len(bad):
            self.unstable = True
        return end, t_fall, lying

    # -- what happened -----------------------------------------------------------------------------
    def history(self) -> dict:
        """Per-cycle arrays of everything played so far (time, torso pos / yaw / pitch / roll,
        feet, max force, lying, skill name)."""
        obs = [o for o, _, _ in self.log if len(o)]
        if not obs:
            z = np.zeros((0,))
            return {"t": z, "pos": np.zeros((0, 3)), "yaw": z, "pitch": z, "roll": z, "feet": np.zeros((0, 2)),
                    "max_force": z, "lying": np.zeros(0, dtype=bool), "skill": []}
        ob = _concat(obs)
        yaw, pitch, roll = angles_from_quat(ob.torso_quat)
        names = [nm for o, _, nm in self.log for _ in range(len(o))]
        return {"t": ob.time, "pos": ob.torso_pos, "yaw": yaw, "pitch": pitch, "roll": roll, "feet": ob.feet_force,
                "max_force": ob.max_force, "lying": np.concatenate([l for o, l, _ in self.log if len(o)]),
                "skill": names}


def _concat(parts):
    return type(parts[0]).concat(parts)


# ---------------------------------------------------------------------------------------------
# Plans: [(skill name, seconds), ...]

def _measure_to(plan, measure_to, mi):
    """The last measured entry's index (None: to the end of the run)."""
    if measure_to is None:
        return None
    mt = measure_to if measure_to >= 0 else len(plan) + measure_to
    if not mi <= mt < len(plan):
        raise PlanError(f"measure_to {measure_to} is outside entries {mi}..{len(plan) - 1} of the plan")
    return None if mt == len(plan) - 1 else mt


def _check_plan(skills, plan, measure_from):
    plan = [(str(n), float(s)) for n, s in plan]
    if not plan:
        raise PlanError("empty plan")
    for name, secs in plan:
        if name not in skills:
            known = ", ".join(sorted(skills)) or "none"
            raise PlanError(f"plan names skill '{name}', which is not among the skills given ({known})")
        if not math.isfinite(secs) or secs < 0:
            raise PlanError(f"plan entry {name}: seconds must be a finite number >= 0, not {secs}")
    mi = measure_from if measure_from >= 0 else len(plan) + measure_from
    if not 0 <= mi < len(plan):
        raise PlanError(f"measure_from {measure_from} is outside the plan of {len(plan)} entries")
    return plan, mi


def _time_limit(plan, limit_s):
    if limit_s is None:
        limit_s = sum(s for _, s in plan) + TIME_LIMIT_SLACK
    return min(float(limit_s), HARD_LIMIT_S)


def run_plan(world, skills: Mapping, plan: Sequence[tuple[str, float]], seed: int = 0, *,
             recover: bool = True, ball: Sequence[float] | None = None, measure_from: int = -1,
             start: str | None = None, record: bool = False, segments: bool = True,
             limit_s: float | None = None, measure_to: int | None = None,
             at: Sequence[float] = (0.0, 0.0, 0.0)) -> RunResult:
    """Run `plan` (a list of (skill name, seconds)) from the reset pose, seeded.

    A LOOP skill runs for its seconds; a one-shot runs to its end, then holds its last pose
    until its seconds have passed. On a fall, with recover=True and GetUp_Front / GetUp_Back
    (by fall direction) in `skills`, the get-up runs, then Stand (if given) for 0.5 s, then the
    plan entry resumes from its first keyframe while its time lasts; the entry's clock keeps
    running. Without recovery, or when 3 get-up tries fail, the run stops there.
    `start="front"|"back"` starts lying down; `at` = (x, y, yaw in degrees) is where on the
    field (default: the centre spot, facing the opponent's goal). Displacement, turn and gait
    statistics are measured from the start of plan entry `measure_from` (negative: counted from
    the end) to the end of entry `measure_to` (default: the end of the run); falls count over
    the whole run.
    No run simulates past `limit_s` (default: the plan's seconds + 60 s; never past 600 s)."""
    plan, mi = _check_plan(skills, plan, measure_from)
    mt = _measure_to(plan, measure_to, mi)
    wall0 = time.perf_counter()
    world.reset(seed, x=float(at[0]), y=float(at[1]), yaw=float(at[2]), lying=start)
    if ball is not None:
        world.place_ball(ball)
    tr = Trial(world, seed, segments=segments, limit_s=_time_limit(plan, limit_s))
    run = _PlanRun(tr, skills, plan, mi, recover, mt)
    if start is not None:
        tr.falls.lying, tr.falls.direction = True, start
        if recover and run.get_up(start, 0):
            run.res.recovered += 1
    run.entries(0)
    _finish(tr, run.res, run.m0, start, world.ball_home if ball is not None else None, world.ball_position(), record,
            run.m1)
    run.res.wall_seconds = time.perf_counter() - wall0
    return run.res


class _PlanRun:
    """The plan semantics over a Trial: entries in order, get-ups after falls. `entries(i)` plays
    from entry i; `entries(i, fell=(t, end_k))` resumes entry i just after a fall at time t
    (the Trial already at that cycle), as run_many does for a seed that fell."""

    def __init__(self, tr: Trial, skills, plan, mi: int, recover: bool, mt: int | None = None):
        self.tr, self.skills, self.plan, self.mi, self.recover, self.mt = tr, skills, plan, mi, recover, mt
        self.res = RunResult()
        self.m0 = None
        self.m1 = None               # the cycle the measured stretch ends (None: the run's end)

    def get_up(self, direction: str | None, until_k: int) -> bool:
        tr, skills, cyc = self.tr, self.skills, self.tr.cycle
        for _ in range(MAX_GETUPS):
            name = GETUP.get(direction or "front")
            if name not in skills or tr.stopped:
                return False
            tr.set_skill(skills[name])
            need = cycles_to_done(skills[name], cyc)
            cap = until_k + cycles_for(GETUP_SLACK, cyc) - tr.k
            tr.play(min(need, max(cap, 0) + 1))
            if need > cap:
                return False
            if "Stand" in skills and not tr.stopped:
                tr.set_skill(skills["Stand"])
                tr.play(int(round(STAND_AFTER_GETUP / cyc)))
            if tr.stopped:
                return False
            if not tr.falls.lying:
                return True
            direction = getup_key(tr.falls) if tr.falls.direction else direction
        return False

    def entries(self, first: int, fell: tuple[float, int] | None = None) -> None:
        tr, res, cyc = self.tr, self.res, self.tr.cycle
        for idx in range(first, len(self.plan)):
            name, secs = self.plan[idx]
            skill = self.skills[name]
            pending = None
            if fell is not None and idx == first:
                pending, end_k = fell
            else:
                if tr.stopped:
                    break
                if idx == self.mi:
                    self.m0 = tr.k
                if self.mt is not None and idx == self.mt + 1:
                    self.m1 = tr.k
                end_k = tr.k + cycles_for(secs, cyc)
                tr.set_skill(skill)
            while not tr.stopped or pending is not None:
                if pending is None:
                    n = max(end_k - tr.k, 0 if skill.loop else cycles_to_done(skill, cyc) - tr.player.n)
                    if n <= 0:
                        break
                    t_fall = tr.play(n, stop_at_fall=True)
                    if t_fall is None:
                        break
                else:
                    t_fall, pending = pending, None
                res.falls.append(round(t_fall, 4))
                if self.recover and self.get_up(getup_key(tr.falls), end_k):
                    res.recovered += 1
                    if tr.k >= end_k:
                        break
                    tr.set_skill(skill)
                else:
                    if not tr.stopped:
                        res.stopped_early = True
                    break
            if res.stopped_early:
                break


def _finish(tr: Trial, res: RunResult, k0: int | None, start, ball_home, ball_now, record, k1: int | None = None) -> None:
    """Fill `res` from the trial's history; statistics from cycle k0 on (None: not measured)."""
    h = tr.history()
    init = tr.initial
    if k0 is not None:
        if k0 == 0:
            opos, oquat = init.torso_pos[0], init.torso_quat[0]
        else:
            opos, oquat = h["pos"][k0 - 1], None
        yaw0 = float(angles_from_quat(oquat)[0]) if oquat is not None else float(h["yaw"][k0 - 1])
        sl = slice(k0, len(h["t"]) if k1 is None else max(k0, min(k1, len(h["t"]))))
        measure(res, cycle=tr.cycle, max_torque=tr.max_torque, origin=opos, yaw0=yaw0, pos=h["pos"][sl],
                yaw=h["yaw"][sl], pitch=h["pitch"][sl], roll=h["roll"][sl], feet=h["feet"][sl],
                max_force=h["max_force"][sl], lying=h["lying"][sl])
    res.fell = bool(res.falls) or (start is None and tr.falls.lying)
    res.unstable = tr.unstable
    res.time_limited = tr.time_limited
    if tr.time_limited:
        res.stopped_early = True
    res.sim_seconds = tr.k * tr.cycle
    if len(h["t"]):
        res.final_pos = np.array(h["pos"][-1])
        res.final_yaw_deg = math.degrees(float(h["yaw"][-1]))
    else:
        res.final_pos = np.array(init.torso_pos[0])
        res.final_yaw_deg = math.degrees(float(angles_from_quat(init.torso_quat[0])[0]))
    if ball_home is not None:
        res.ball_displacement = np.asarray(ball_now[:2], dtype=float) - ball_home
    if record:
        res.trace = h


def run_many(world, skills: Mapping, plan: Sequence[tuple[str, float]], seeds: Sequence[int], *,
             recover: bool = True, ball: Sequence[float] | None = None, measure_from: int = -1,
             limit_s: float | None = None, measure_to: int | None = None,
             at: Sequence[float] = (0.0, 0.0, 0.0)) -> list[RunResult]:
    """`run_plan` for many seeds of one plan: each result equals `run_plan(world, skills, plan,
    seed, ...)`'s, bit for bit. The seeds' commands for the whole plan are computed together
    (the servo's speed cap runs once over every seed's rows), then each seed is rolled out in
    chunks of BATCH_CHUNK cycles; a seed that falls stops at its fall and, when it must get up,
    goes on from exactly there as run_plan would."""
    plan, mi = _check_plan(skills, plan, measure_from)
    mt = _measure_to(plan, measure_to, mi)
    seeds = [int(s) for s in seeds]
    if len(seeds) <= 1 or any(_uses_scales(skills[n]) for n, _ in plan):
        return [run_plan(world, skills, plan, s, recover=recover, ball=ball, measure_from=measure_from,
                         limit_s=limit_s, measure_to=measure_to, at=at) for s in seeds]
    wall0 = time.perf_counter()
    cyc = world.cycle
    lim = _time_limit(plan, limit_s)
    # commands of the whole plan per seed, as run_plan plays them when nothing falls
    trials, snaps, desired, bounds = [], [], [], None
    for s in seeds:
        world.reset(s, x=float(at[0]), y=float(at[1]), yaw=float(at[2]))
        if ball is not None:
            world.place_ball(ball)
        tr = Trial(world, s, limit_s=lim)
        segs, b, k, needed = [], [], 0, 0
        tr.entry_poses = []
        for name, secs in plan:
            sk = skills[name]
            tr.entry_poses.append(tr.desired.copy())
            tr.set_skill(sk)
            n = max(cycles_for(secs, cyc), cycles_to_done(sk, cyc))
            needed += n
            n = max(0, min(n, tr.limit_cycles - k))
            b.append(k)
            if n > 0:
                d, _ = tr.player.segment(n)
                segs.append(d)
                tr.desired = d[-1]
                k += n
        bounds = b + [k]
        trials.append(tr)
        snaps.append(world.snapshot())
        desired.append(np.concatenate(segs) if segs else np.zeros((0, len(world.joint_names))))
    C = bounds[-1]
    if C == 0:
        return [run_plan(world, skills, plan, s, recover=recover, ball=ball, measure_from=measure_from,
                         limit_s=limit_s, measure_to=measure_to) for s in seeds]
    servo = trials[0].servo
    noise = np.array([t.noise.block(0, C) for t in trials])
    prev = np.array([t.command for t in trials])
    cmds = servo.commands(np.array(desired), prev, noise)
    home = None if ball is None else np.array(ball[:2], dtype=float)
    setup = (time.perf_counter() - wall0) / len(seeds)
    out = []
    for b, s in enumerate(seeds):
        t0 = time.perf_counter()
        tr = trials[b]
        world.restore(snaps[b])
        ob, lying, k, fell = tr._roll(cmds[b], BATCH_CHUNK, stop_at_fall=True)
        tr.log = [(ob, lying, None)]
        tr.k = k
        if fell is not None and recover:
            res = _resume_after_fall(world, skills, plan, mi, tr, k, fell, bounds, cmds[b], desired[b], mt)
        else:
            res = RunResult()
            if fell is not None:
                res.falls.append(round(fell, 4))
                res.stopped_early = True
            elif not tr.unstable and needed > C:
                tr.time_limited = True
            started = k > bounds[mi] if fell is not None else (k >= bounds[mi])
            ended = mt is not None and k >= bounds[mt + 1]
            _finish(tr, res, bounds[mi] if started else None, None, home, world.ball_position(), False,
                    bounds[mt + 1] if ended else None)
        res.wall_seconds = time.perf_counter() - t0 + setup
        out.append(res)
    return out


def _resume_after_fall(world, skills, plan, mi, tr: Trial, cut: int, fell: float, bounds, cmds, desired,
                       mt: int | None = None) -> RunResult:
    """A seed of run_many that fell at cycle cut-1 and must get up, the world already at that
    cycle: put the trial exactly where run_plan would have it, then go on as run_plan does."""
    j = cut - 1
    e = max(i for i in range(len(plan)) if bounds[i] <= j)       # the entry playing at the fall
    tr.desired = tr.entry_poses[e]
    tr.set_skill(skills[plan[e][0]])
    tr.player.n = cut - bounds[e]
    tr.command = cmds[j]
    tr.desired = desired[j]
    run = _PlanRun(tr, skills, plan, mi, True, mt)
    if mi <= e:
        run.m0 = bounds[mi]
    if mt is not None and mt < e:
        run.m1 = bounds[mt + 1]
    run.entries(e, fell=(fell, bounds[e] + cycles_for(plan[e][1], tr.cycle)))
    _finish(tr, run.res, run.m0, None, world.ball_home, world.ball_position(), False, run.m1)
    return run.res
