"""Tasks that run skills on the simulated robot: walk_front, walk_back, walk_back_stop, walk_side,
walk_front_interleaved, turn, kick, getup (skilldsl/tasks/getup.py).

    task, diags = make_task("walk_front", "library/skills/walk.skill", "WalkFront_S")
    space = task.space()                       # the skill's parameters (defaults = the seed)
    task.evaluate(space.mapping(space.defaults), seed=3).fitness   # metres in 15 s

A task holds the *text* of its skill files (not paths), so it pickles small and runs on any
worker, a Dask cluster node included. Each worker process builds its Simulator and parses the
files once (a module-level cache keyed by the files' text and the robot), then only compiles the
candidate's parameters per evaluation. Stand and the get-ups come from the standard library
unless the skill file defines its own.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..diagnostics import Diagnostic, error
from .base import Evaluation, Task

SUPPORT_FILES = ("stand.skill", "getup.skill")
CENTRE_SPOT = (0.0, 0.0, 0.0)   # (x, y, yaw in degrees): the kick-off spot, facing the opponent's goal
_CACHE: dict = {}          # per process: task key -> _World


class _World(NamedTuple):
    sim: object                # the Simulator
    template: object           # the optimised skill's SkillTemplate
    fixed: dict                # every other skill, compiled once with the base values
    names: tuple               # the optimised skill's parameter names (the vector's order)


class SkillTask(Task):
    """Runs `plan` with the candidate skill and scores the result (subclasses: `score`)."""

    name = "skill"
    unit = ""
    seconds = 15.0              # length of the measured plan entry
    stand_seconds = 0.5         # Stand before it
    after: tuple = ()           # plan entries after it (not measured; falls there count)
    support = SUPPORT_FILES     # library files the plan's other skills come from
    recover = True
    fall_cost_option = False    # takes --fall-cost (opts["fall_cost"])

    def __init__(self, files: dict[str, str], skill: str, *, robot_type: int = 0, noise: bool = True,
                 base_values: dict | None = None, seconds: float | None = None,
                 robot: tuple[str, str] | None = None, **opts):
        self.files = dict(files)           # path -> text; the first holds the skill optimised
        self.skill = skill
        self.robot_type = int(robot_type)
        # (path, text) of a robot profile of the user's own (skilldsl optimize --robot); None: the library's Nao
        self.robot = (str(robot[0]), str(robot[1])) if robot else None
        self.noise = bool(noise)
        self.base_values = dict(base_values or {})
        if seconds is not None:
            self.seconds = float(seconds)
        self.opts = opts
        key = (sorted(self.files.items()), self.robot_type, self.noise, self.skill, sorted(self.base_values.items()))
        self._key = hashlib.sha1(repr(key + ((self.robot,) if self.robot else ())).encode()).hexdigest()

    # -- set-up ----------------------------------------------------------------------------------
    @classmethod
    def load(cls, skill_file: str | Path, skill: str, *, extra_files=(), params: dict | None = None,
             robot_file: str | Path | None = None, **kw) -> tuple["SkillTask | None", list[Diagnostic]]:
        """Read the skill file (and the library's Stand / get-ups), check it, build the task.
        `robot_file`: a robot profile (TOML, as library/robots/nao.toml) to run on instead of the
        library's Nao. Returns (None, diagnostics) when the files have errors or the skill is missing."""
        from ..diagnostics import did_you_mean
        from ..lang import load_text
        from ..resources import library_path
        from ..files import read_source
        path = Path(skill_file)
        try:
            text = read_source(path)
        except (OSError, UnicodeDecodeError) as e:
            return None, [error("T001", f"cannot read {path}: {_why(e)}")]
        files = {str(path): text}
        mod = load_text(text, str(path))
        diags = list(mod.diagnostics)
        if not mod.ok:
            return None, diags
        if skill not in mod.skills:
            return None, diags + [error("T002", f"no skill '{skill}' in {path}",
                                        hint=did_you_mean(skill, mod.skills) or
                                        f"skills in the file: {', '.join(mod.skills) or 'none'}")]
        for extra in extra_files:
            p = Path(extra)
            try:
                files[str(p)] = read_source(p)
            except (OSError, UnicodeDecodeError) as e:
                return None, diags + [error("T001", f"cannot read {p}: {_why(e)}")]
        have = set(mod.skills)
        for f in cls.support:
            p = library_path("skills", f)
            if p.exists() and str(p) not in files:
                t = p.read_text(encoding="utf-8")
                names = set(load_text(t, str(p)).skills)
                if names - have:
                    files[str(p)] = t
        if mod.robot is not None:
            kw.setdefault("robot_type", mod.robot.type)
        if robot_file is not None:
            robot, why = _robot_profile(robot_file, int(kw.get("robot_type", 0)))
            if why is not None:
                return None, diags + [why]
            kw["robot"] = robot
        task = cls(files, skill, base_values=params, **kw)
        return task, diags

    def _world(self):
        hit = _CACHE.get(self._key)
        if hit is None:
            from ..lang import load_text
            from ..sim import Simulator
            templates = {}
            for path, text in self.files.items():
                mod = load_text(text, path)
                if not mod.ok:
                    raise RuntimeError(f"{path}: the skill file has errors")
                for n, t in mod.skills.items():
                    templates.setdefault(n, t)
            sim = Simulator(robot_type=self.robot_type, noise=self.noise, robot=self.profile())
            base = dict(self.base_values)
            fixed = {n: t.compile(base) for n, t in templates.items() if n != self.skill}
            hit = _World(sim, templates[self.skill], fixed, tuple(templates[self.skill].params.names))
            if len(_CACHE) > 8:
                _CACHE.clear()
            _CACHE[self._key] = hit
        return hit

    def profile(self):
        """The robot the task runs on: the profile built from `robot`'s text, or the library's name."""
        if self.robot is None:
            return "nao"
        from ..robot import robot_from_text
        return robot_from_text(self.robot[1], self.robot_type, self.robot[0])

    def space(self):
        """The optimised skill's parameters (with `base_values` as the defaults: the seed)."""
        from ..lang import load_text
        path, text = next(iter(self.files.items()))
        sp = load_text(text, path).skills[self.skill].params
        return sp.with_defaults({k: v for k, v in self.base_values.items() if k.lstrip("$") in sp})

    def env(self, x) -> dict:
        """The optimised skill's environment for a candidate: `x` is the parameter vector (the
        order of `space().names`) or a mapping name -> value; base values fill the rest."""
        names = self._world().names
        if isinstance(x, dict):
            return {**self.base_values, **x}
        vec = np.asarray(x, dtype=float).ravel()
        if len(vec) != len(names):
            raise ValueError(f"{self.skill}: a vector of {len(names)} values is needed, got {len(vec)}")
        return {**self.base_values, **dict(zip(names, vec.tolist()))}

    def compile_skills(self, x) -> dict:
        """Every skill of the run: the fixed ones (compiled once per worker) and the candidate."""
        w = self._world()
        return {**w.fixed, self.skill: w.template.compile(self.env(x))}

    # -- evaluation ------------------------------------------------------------------------------
    def plan(self) -> list:
        return [("Stand", self.stand_seconds), (self.skill, self.seconds), *self.after]

    def _measured(self) -> dict:
        """The measured stretch: the skill's own entry (the entries after it are not measured)."""
        return {"measure_from": 1, "measure_to": 1 if self.after else None}

    def ball(self):
        return None

    # where the robot starts: (x, y, yaw in degrees) on the field; the centre spot facing the
    # opponent's goal unless a task must keep clear of the goals (WalkFront)
    start_at = CENTRE_SPOT

    def run(self, x, seed: int):
        from ..runtime import run_plan
        sim = self._world().sim
        return run_plan(sim, self.compile_skills(x), self.plan(), seed, recover=self.recover, ball=self.ball(),
                        at=self.start_at, **self._measured())

    def evaluate(self, x, seed):
        """Fitness of candidate `x` (vector or mapping) on the run seeded `seed`."""
        return self._evaluation(self.run(x, seed))

    def evaluate_many(self, x, seeds) -> list:
        """`evaluate(x, s)` for each seed, with one rollout call for all of them (the same numbers)."""
        from ..runtime import run_many
        sim = self._world().sim
        rs = run_many(sim, self.compile_skills(x), self.plan(), list(seeds), recover=self.recover, ball=self.ball(),
                      at=self.start_at, **self._measured())
        return [self._evaluation(r) for r in rs]

    def _evaluation(self, res):
        if res.unstable:
            raise FloatingPointError("the physics diverged (NaN state); the run stopped there")
        f = float(self.score(res))
        info = {"fell": bool(res.fell), "falls": len(res.falls), "forward_m": res.forward_m,
                "lateral_m": res.lateral_m, "turn_deg": res.turn_deg, "pitch_mean_deg": res.pitch_mean_deg,
                "pitch_peak_deg": res.pitch_peak_deg, "flight_fraction": res.flight_fraction,
                "lateral_drift_m": res.lateral_drift_m, "measured_seconds": res.measured_seconds}
        if res.ball_displacement is not None:
            info["ball_dx"], info["ball_dy"] = (float(v) for v in res.ball_displacement)
        return Evaluation(f, info)

    def score(self, res) -> float:  # pragma: no cover - interface
        raise NotImplementedError

    def describe(self):
        return {**super().describe(), "skill": self.skill, "robot_type": self.robot_type, "noise": self.noise,
                "seconds": self.seconds, "files": sorted(map(_shown, self.files)), "files_sha1": self._key,
                "base_values": self.base_values,
                **({"robot": {"file": self.robot[0], "sha1": hashlib.sha1(self.robot[1].encode()).hexdigest()}}
                   if self.robot else {}),
                **({"start_at": list(self.start_at)} if tuple(self.start_at) != CENTRE_SPOT else {})}


def _robot_profile(path, robot_type: int):
    """((path, text), None) for a robot profile file that builds and has every joint of the
    library's Nao of that type (the skills name them), else (None, the error)."""
    from ..files import read_source
    from ..robot import ProfileError, load_robot, robot_from_text
    p = Path(path)
    try:
        text = read_source(p)
    except (OSError, UnicodeDecodeError) as e:
        return None, error("T005", f"cannot read the robot profile {p}: {_why(e)}")
    try:
        prof = robot_from_text(text, robot_type, str(p))
    except ProfileError as e:
        return None, error("T005", str(e), hint="a robot profile is a TOML file laid out as library/robots/nao.toml")
    missing = sorted({j.name for j in load_robot("nao", robot_type).joints} - {j.name for j in prof.joints})
    if missing:
        return None, error("T005", f"{p}: the robot profile lacks joints the skills drive: {', '.join(missing)}",
                           hint="a profile for these skills keeps every joint of library/robots/nao.toml")
    return (str(p), text), None


def _shown(path: str) -> str:
    """A task file as a run folder records it: the standard library's as library/..., wherever
    it is installed (so a run's config is the same on every machine), the user's as given."""
    from ..resources import library_path
    try:
        return "library/" + Path(path).resolve().relative_to(library_path().resolve()).as_posix()
    except ValueError:
        return str(path)


def _why(exc: Exception) -> str:
    """What a failed read of a source file says: the OS's reason, or that it is not UTF-8."""
    if isinstance(exc, UnicodeDecodeError):
        return f"not UTF-8 text (byte {exc.start})"
    return str(getattr(exc, "strerror", None) or exc)


class WalkFront(SkillTask):
    """The paper's metric: forward displacement of the torso in 15 s of the walk, from Stand. A
    fall costs what it costs in the paper: the get-up runs while the clock keeps going. With
    `fall_cost=M` (`--fall-cost M`) a run that falls also loses M metres: a walk that falls one
    run in four then scores below a slower one that stands (docs/optimize.md)."""

    name = "walk_front"
    unit = "m"
    fall_cost_option = True
    penalty = -2.0
    heading_limit_deg = 45.0     # the verdict calls an answer that turns more than this "veers"
    # From the centre spot facing across the field (+y): 15 s of walking either way meets no
    # goal. Facing the opponent's goal (+x), as these tasks did before, a walk that kept within
    # the goal's width ran into its net 9.5 m on and stood there, so no walk faster than 0.64 m/s
    # could score more, and a walk that veered past the post scored more (docs/results.md).
    start_at = (0.0, 0.0, 90.0)

    @property
    def fall_cost(self) -> float:
        return float(self.opts.get("fall_cost") or 0.0)

    def distance(self, res) -> float:
        return res.forward_m

    def score(self, res):
        return self.distance(res) - (self.fall_cost if res.fell else 0.0)

    def extra_summary(self, mean):
        return {"speed_mps": mean / self.seconds}

    def describe(self):
        d = super().describe()
        if self.fall_cost:
            d["fall_cost"] = self.fall_cost
        return d


class WalkBack(WalkFront):
    name = "walk_back"

    def distance(self, res):
        return -res.forward_m


class _Stops:
    """The measured entry is followed by the stop the behaviour makes after it (short bursts,
    then Stand, then a walk: docs/behaviours.md): 2 s of Stand and 2 s of WalkFront_S. A fall
    anywhere costs FALL_COST in the task's unit; a subclass says what it gains (`gain`)."""

    after = (("Stand", 2.0), ("WalkFront_S", 2.0))
    start_at = CENTRE_SPOT       # a few metres from the centre spot: no goal in reach
    support = SUPPORT_FILES + ("walk.skill",)
    FALL_COST = 0.0
    fall_cost_option = False     # FALL_COST is the task's own

    def gain(self, res) -> float:
        raise NotImplementedError

    def score(self, res):
        g = self.gain(res)
        return g - self.FALL_COST if res.fell else g

    def towards_side(self, value: float) -> float:
        """`value` (left / counter-clockwise positive) towards the skill's side: …_R is right."""
        right = self.opts.get("direction", "right" if self.skill.endswith("_R") else "left") == "right"
        return -value if right else value


class WalkBackStop(_Stops, WalkBack):
    """Metres backwards in 3 s of the back walk from Stand; then the walk must stop, as the
    behaviour uses it (back walks of one to six passes, then Stand). (The hand seed, 0.49 m/s
    on `walk_back`, fell backwards in the Stand after it in every run: docs/skills.md.)"""

    name = "walk_back_stop"
    seconds = 3.0
    FALL_COST = 3.0              # m: more than a back walk gains in 3 s

    def gain(self, res):
        return self.distance(res)


class WalkSide(_Stops, WalkFront):
    """Metres sideways in 5 s of side-walking from Stand, towards the skill's side (…_L: left,
    …_R: right); then the side walk must stop. (Scored over 15 s alone, the optimised side walk
    of 0.394 m/s made A0's robot fall in the Stand after it: docs/results.md, issue 9.)"""

    name = "walk_side"
    seconds = 5.0
    FALL_COST = 3.0              # m: more than a side walk gains in 5 s

    def gain(self, res):
        return self.towards_side(res.lateral_m)


class Turn(_Stops, SkillTask):
    """Degrees per second about the vertical over a 3 s turn from Stand, towards the skill's
    side (…_R: clockwise); then the turn must stop. (Scored over 10 s alone, CMA-ES found a
    282 deg/s hop that falls in 29 of 30 runs when stopped after 2 s: docs/results.md, issue 9.)"""

    name = "turn"
    unit = "deg/s"
    seconds = 3.0
    penalty = -50.0
    heading_limit_deg = None     # turning is the point
    FALL_COST = 300.0            # more than any turn gains: a turn that falls when it stops is no turn

    def gain(self, res):
        return self.towards_side(res.turn_deg / res.measured_seconds if res.measured_seconds > 0 else 0.0)


class WalkFrontInterleaved(WalkFront):
    """Metres forward along the starting heading while the walk is interleaved with stops and
    turns, as a behaviour plays it (the paper's game log, Section 4: "WalkFront, WalkFront,
    Turn(R), ..."): from Stand, four walks of WALK_PASSES passes, each left into SETTLE_S of Stand;
    between the first and second TURN_PASSES passes of Turn_R, between the second and third as
    many of Turn_L (each with its settling Stand), the last two walks split by a stop alone. The two turns
    cancel, so a walk that twists when it stops loses the cosine of its heading. Each fall, in any
    skill, costs `fall_cost` metres (default FALL_COST) besides the time its get-up takes. A
    scripted, low-noise stand-in for the agent's context at the cost of a 15 s walk: the walk
    must start from a settled Stand, stop and hand over to the turns; docs/optimize.md."""

    name = "walk_front_interleaved"
    WALK_PASSES = 6              # 1.92 s of a 4 x 80 ms walk: about a walk of A0's time-to-score trials
    SETTLE_S = 1.0               # s of Stand between skills: A0's settle_s
    TURN_PASSES = 2              # about a turn of A5's trials (0.4 s an entry); one pass from Stand moves 43 degrees
    FALL_COST = 3.0              # m a fall: more than the whole plan's walking gains at 0.3 m/s
    heading_limit_deg = None     # the plan turns; a walk that twists loses the cosine of its heading instead
    start_at = CENTRE_SPOT       # 7.7 s of walking in four bursts: the goal (9 m on) is out of reach
    support = SUPPORT_FILES + ("turn.skill",)

    @property
    def fall_cost(self) -> float:
        given = self.opts.get("fall_cost")
        return self.FALL_COST if given is None else float(given)

    def score(self, res):
        return res.forward_m - self.fall_cost * len(res.falls)

    @staticmethod
    def _pass_s(skill) -> float:
        return float(sum(k.wait for k in skill.keyframes))

    def _walk_s(self) -> float:
        """One walk of the plan: WALK_PASSES passes of the skill at its starting values (the
        waits of walk.skill are not PARAMs), computed once per worker."""
        if getattr(self, "_walk_cache", None) is None:
            sp = self.space()
            self._walk_cache = self.WALK_PASSES * self._pass_s(self._world().template.compile(
                self.env(sp.mapping(sp.defaults))))
        return self._walk_cache

    def plan(self) -> list:
        w = self._world()
        walk = self._walk_s()
        turn_r = self.TURN_PASSES * self._pass_s(w.fixed["Turn_R"])
        turn_l = self.TURN_PASSES * self._pass_s(w.fixed["Turn_L"])
        st = ("Stand", self.SETTLE_S)
        return [("Stand", self.stand_seconds),
                (self.skill, walk), st, ("Turn_R", turn_r), st,
                (self.skill, walk), st, ("Turn_L", turn_l), st,
                (self.skill, walk), st,
                (self.skill, walk), st]

    def _measured(self) -> dict:
        return {"measure_from": 1, "measure_to": None}

    def extra_summary(self, mean):
        return {"speed_mps": mean / (4 * self._walk_s())}     # metres a second of walking


class Kick(SkillTask):
    """Ball displacement along the kick direction (+x, the way the robot faces), the robot
    starting in Stand behind the ball, the ball in front of the kicking foot (…_R: right foot).
    A kick that sends the ball backwards scores negative. No get-up: the kick is over in 4 s."""

    name = "kick"
    unit = "m"
    seconds = 4.0
    stand_seconds = 1.0
    recover = False
    penalty = -1.0
    heading_limit_deg = None
    BALL_X = 0.19           # m ahead of the robot's origin: the toes at ~0.125, a 2 cm gap
    FOOT_Y = 0.077          # m: the foot's lateral offset at the reset pose

    @classmethod
    def ball_for(cls, skill: str) -> tuple[float, float]:
        """Where the kick task puts the ball for a kick skill: ahead of the robot, in front of the
        kicking foot (a name ending in _R: the right foot). The one source of this position (the
        seed checks and the contact sheets use it too)."""
        return (cls.BALL_X, -cls.FOOT_Y if skill.endswith("_R") else cls.FOOT_Y)

    def ball(self):
        x, y = self.ball_for(self.skill)
        return (float(self.opts.get("ball_x", x)), float(self.opts.get("ball_y", y)))

    def score(self, res):
        if res.ball_displacement is None:
            return 0.0
        return float(res.ball_displacement[0])


TASKS: dict[str, type[SkillTask]] = {"walk_front": WalkFront, "walk_back": WalkBack,
                                     "walk_back_stop": WalkBackStop, "walk_side": WalkSide,
                                     "walk_front_interleaved": WalkFrontInterleaved,
                                     "turn": Turn, "kick": Kick}


from .getup import GetUp  # noqa: E402 - getup.py builds on SkillTask above

TASKS["getup"] = GetUp


def make_task(name: str, skill_file, skill: str, **kw):
    """(task | None, diagnostics) for a task name, skill file and skill name."""
    if name not in TASKS:
        from ..diagnostics import did_you_mean
        return None, [error("T003", f"unknown task '{name}'",
                            hint=did_you_mean(name, TASKS) or f"tasks: {', '.join(TASKS)}")]
    return TASKS[name].load(skill_file, skill, **kw)


__all__ = ["SkillTask", "WalkFront", "WalkBack", "WalkBackStop", "WalkSide", "WalkFrontInterleaved", "Turn", "Kick",
           "GetUp", "TASKS", "make_task"]
