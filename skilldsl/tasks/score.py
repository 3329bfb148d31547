"""The paper's time-to-score task (its Table 3): one robot, an empty 18 x 12 m field, the ball at
rest at the centre (9 m from the opponent goal), the robot standing 1 m behind it facing that
goal in its agent's INITIAL skill, noise on. The agent's behaviour drives the ball; the clock runs
until the ball is wholly inside the goal, capped at 300 s (scored as 300).

    trial = score_trial("library/agents/A0.agent", seed=3)
    trial.time_s, trial.outcome, trial.falls

"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

CAP_S = 300.0              # a trial that has not scored by then scores this
BALL_START = (0.0, 0.0)    # the centre spot
ROBOT_START = (-1.0, 0.0)  # 1 m behind the ball, facing the opponent goal (+x)
PATH_PERIOD = 0.1          # s between the samples of the recorded robot and ball paths


@dataclass
class ScoreTrial:
    seed: int
    time_s: float                  # time to score; CAP_S for a cap, an own goal or a stuck robot
    outcome: str                   # "goal" | "cap" | "own_goal" | "stuck" (lying with no get-up left, or unstable)
    falls: int = 0
    kicks: int = 0                 # kick skills entered
    kick_ins: int = 0              # times the ball left the field and was put back on its line
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    time_in: dict = field(default_factory=dict)          # skill -> seconds spent in it
    transitions: dict = field(default_factory=dict)      # (from, to) -> count (edges and fall switches)
    edge_falls: dict = field(default_factory=dict)       # (from, to) -> falls in the skill that edge entered
    log: list = field(default_factory=list)              # [(t, from, to, reason)] the paper's game log
    fall_log: list = field(default_factory=list)         # [(t, skill, direction, (from, to) before it)]
    path: np.ndarray | None = None  # (n, 3): robot x, y, yaw_deg every PATH_PERIOD s (ground truth)
    ball_path: np.ndarray | None = None   # (n, 2): ball x, y at the same times
    note: str | None = None        # why a stuck trial stopped
    trace: object = None           # the machine's Trace (not serialised)

    @property
    def scored(self) -> bool:
        return self.outcome == "goal"

    def record(self) -> tuple:
        """(counts, edge_falls, log, time_in, fall_log): what the machine's stats_json reads."""
        return self.transitions, self.edge_falls, self.log, self.time_in, self.fall_log

    def to_json(self, paths: bool = False) -> dict:
        out = {"seed": self.seed, "time_s": round(self.time_s, 3), "outcome": self.outcome, "scored": self.scored,
               "falls": self.falls, "kicks": self.kicks, "kick_ins": self.kick_ins,
               "sim_seconds": round(self.sim_seconds, 3), "wall_seconds": round(self.wall_seconds, 3),
               "time_in": {k: round(v, 3) for k, v in self.time_in.items()},
               "transitions": [{"from": a, "to": b, "count": n, "falls": self.edge_falls.get((a, b), 0)}
                               for (a, b), n in self.transitions.items()],
               "log": [[round(t, 3), a, b, r] for t, a, b, r in self.log],
               "fall_log": [[round(t, 3), s, d, list(e) if e else None] for t, s, d, e in self.fall_log],
               "note": self.note}
        if paths and self.path is not None:
            out["path"] = np.round(self.path, 3).tolist()
            out["ball_path"] = np.round(self.ball_path, 3).tolist()
        return out

    @classmethod
    def from_json(cls, d: dict) -> "ScoreTrial":
        tr = cls(int(d["seed"]), float(d["time_s"]), str(d["outcome"]), int(d.get("falls", 0)),
                 int(d.get("kicks", 0)), int(d.get("kick_ins", 0)), float(d.get("sim_seconds", 0.0)),
                 float(d.get("wall_seconds", 0.0)), {str(k): float(v) for k, v in d.get("time_in", {}).items()})
        for row in d.get("transitions", []):
            key = (str(row["from"]), str(row["to"]))
            tr.transitions[key] = int(row.get("count", 0))
            if row.get("falls"):
                tr.edge_falls[key] = int(row["falls"])
        tr.note = d.get("note")
        tr.log = [(float(t), a, b, r) for t, a, b, r in d.get("log", [])]
        tr.fall_log = [(float(t), s, dr, tuple(e) if e else None) for t, s, dr, e in d.get("fall_log", [])]
        if d.get("path") is not None:
            tr.path = np.asarray(d["path"], dtype=float).reshape(-1, 3)
            tr.ball_path = np.asarray(d.get("ball_path", []), dtype=float).reshape(-1, 2)
        return tr


def summarise(trials: list[ScoreTrial]) -> dict:
    """The figures `skilldsl score` prints: runs, goals, caps, falls, mean_s, stderr_s, median_s,
    time share per skill and transition counts over all trials."""
    times = np.array([t.time_s for t in trials], dtype=float)
    n = len(trials)
    from ..runtime.machine import stats_json
    st = stats_json([t.record() for t in trials])
    total_time: dict[str, float] = {}
    for t in trials:
        for k, v in t.time_in.items():
            total_time[k] = total_time.get(k, 0.0) + v
    all_time = sum(total_time.values()) or 1.0
    return {
        "runs": n,
        "goals": sum(t.outcome == "goal" for t in trials),
        "caps": sum(t.outcome != "goal" for t in trials),
        "own_goals": sum(t.outcome == "own_goal" for t in trials),
        "stuck": sum(t.outcome == "stuck" for t in trials),
        "falls": int(sum(t.falls for t in trials)),
        "falls_per_trial": float(np.mean([t.falls for t in trials])) if n else math.nan,
        "mean_s": float(times.mean()) if n else math.nan,
        "stderr_s": float(times.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan,
        "median_s": float(np.median(times)) if n else math.nan,
        "min_s": float(times.min()) if n else math.nan,
        "max_s": float(times.max()) if n else math.nan,
        "share": {k: v / all_time for k, v in sorted(total_time.items(), key=lambda kv: -kv[1])},
        "transitions": st["transitions"],
        "sim_seconds": float(sum(t.sim_seconds for t in trials)),
        "wall_seconds": float(sum(t.wall_seconds for t in trials)),
    }


class _Watch:
    """The referee, after every stretch the machine plays: a goal ends the trial at the cycle
    the ball was wholly inside; a ball wholly over a touchline or goal line (not in a goal) is
    put back on that line where it left (the league's kick-in) while the clock runs; the paths
    are sampled every PATH_PERIOD s."""

    def __init__(self, world, record: bool):
        from ..sim.model import BALL_RADIUS, FIELD_LENGTH, FIELD_WIDTH, GOAL_HEIGHT, GOAL_WIDTH
        self.world = world
        self.r = BALL_RADIUS
        self.hx, self.hy = FIELD_LENGTH / 2, FIELD_WIDTH / 2
        self.gy, self.gz = GOAL_WIDTH / 2, GOAL_HEIGHT
        self.goal: tuple[str, float] | None = None      # ("opp" | "own", time)
        self.kick_ins = 0
        self.record = record
        self.next_sample = 0.0
        self.samples: list = []

    def __call__(self, machine, ob) -> bool:
        b = ob.ball_pos
        x, y, z = b[:, 0], b[:, 1], b[:, 2]
        mouth = (np.abs(y) < self.gy - self.r) & (z < self.gz - self.r)
        opp = (x > self.hx + self.r) & mouth
        own = (x < -self.hx - self.r) & mouth
        out = ((np.abs(y) > self.hy + self.r) | (np.abs(x) > self.hx + self.r)) & ~opp & ~own
        if self.record:
            self._sample(ob)
        for kind, hit in (("opp", opp), ("own", own), ("out", out)):
            if hit.any():
                i = int(np.argmax(hit))
                # the earliest event of the stretch decides
                if any(h[:i].any() for h in (opp, own, out) if h is not hit):
                    continue
                if kind == "out":
                    self._kick_in(b[i])
                    return False
                self.goal = (kind, float(ob.time[i]))
                return True
        return False

    def _kick_in(self, where) -> None:
        x = float(np.clip(where[0], -self.hx + self.r, self.hx - self.r))
        y = float(np.clip(where[1], -self.hy + self.r, self.hy - self.r))
        self.world.place_ball((x, y))
        self.kick_ins += 1

    def _sample(self, ob) -> None:
        from ..runtime.falls import angles_from_quat
        t = ob.time
        take = []
        for i in range(len(t)):
            if t[i] + 1e-9 >= self.next_sample:
                take.append(i)
                self.next_sample += PATH_PERIOD
        if take:
            yaw = np.degrees(angles_from_quat(ob.torso_quat[take])[0])
            for j, i in enumerate(take):
                self.samples.append((ob.torso_pos[i, 0], ob.torso_pos[i, 1], yaw[j], ob.ball_pos[i, 0], ob.ball_pos[i, 1]))


def run_trial(agent, world, behaviour, seed: int, *, cap_s: float = CAP_S, record_paths: bool = False,
              kick_skills=(), ball=BALL_START, robot=(*ROBOT_START, 0.0), skills=None,
              behaviour_values=None) -> ScoreTrial:
    """One time-to-score trial with built objects: `agent` (AgentGraph), `world` (Simulator),
    `behaviour(senses) -> object with reset(seed) and decide(view)` (a factory, given the
    trial's Senses). Places robot (x, y, yaw_deg) and ball (x, y) — the paper's protocol by
    default — runs the agent's skill machine and referees. `skills` overrides compiled skills by
    node name, `behaviour_values` the behaviour's thresholds (an optimiser's candidates)."""
    import time

    from ..runtime.machine import SkillMachine
    wall0 = time.perf_counter()
    world.reset(seed, x=float(robot[0]), y=float(robot[1]), yaw=float(robot[2]))
    world.place_ball(ball)
    beh = behaviour(seed) if behaviour_values is None else behaviour(seed, behaviour_values)
    machine = SkillMachine(agent, world, seed=seed, limit_s=cap_s, skills=skills)
    watch = _Watch(world, record_paths)
    trace = machine.run(beh.decide, until_s=cap_s, on_segment=watch)
    if watch.goal is not None:
        kind, t = watch.goal
        outcome, time_s = ("goal", t) if kind == "opp" else ("own_goal", cap_s)
    elif trace.stuck is not None and machine.time < cap_s - 1e-9:
        outcome, time_s = "stuck", cap_s
    else:
        outcome, time_s = "cap", cap_s
    kicks = set(kick_skills) or {n for n in agent.nodes if n.lower().startswith("kick")}
    res = ScoreTrial(int(seed), float(time_s), outcome, falls=len(trace.falls),
                     kicks=sum(1 for _, _, b, _ in trace.transitions if b in kicks), kick_ins=watch.kick_ins,
                     sim_seconds=machine.time, time_in=dict(trace.time_in), transitions=dict(trace.counts),
                     edge_falls=dict(trace.edge_falls), log=list(trace.transitions), fall_log=list(trace.falls))
    res.note = trace.stuck
    res.trace = trace
    if record_paths and watch.samples:
        a = np.array(watch.samples)
        res.path, res.ball_path = a[:, :3], a[:, 3:5]
    res.wall_seconds = time.perf_counter() - wall0
    return res


class ScoreSetupError(ValueError):
    """The agent (or its behaviour) cannot be run: carries the located diagnostics."""

    def __init__(self, diagnostics):
        super().__init__("; ".join(d.message for d in diagnostics if d.severity == "error"))
        self.diagnostics = diagnostics

    def __reduce__(self):         # picklable: raised in a worker process, it must reach the caller
        return (type(self), (self.diagnostics,))  # (unpicklable, a multiprocessing.Pool hangs)


def load_scoring(agent_path: str, *, truth: bool = False, robot_type: int = 0, noise: bool = True):
    """(agent, behaviour factory seed -> behaviour, kick skill names) for `agent_path`, checked
    before any simulation: raises ScoreSetupError with located diagnostics."""
    from ..behaviours import Senses, load_behaviour
    from ..graph import checks
    from ..graph.load import load_agent
    agent = load_agent(agent_path)
    pre = getattr(checks, "runnable_diagnostics", None)
    diags = list(pre(agent, need_behaviour=True)) if pre else list(agent.diagnostics) + list(checks.check(agent))
    if any(d.severity == "error" for d in diags):
        raise ScoreSetupError(diags)
    ref = agent.behaviour
    spec, bdiags = load_behaviour(ref.path if ref is not None else None, list(agent.nodes))
    if spec is None or any(d.severity == "error" for d in bdiags):
        raise ScoreSetupError(bdiags or diags)
    from ..sim import Simulator
    world = Simulator(robot_type=robot_type, noise=noise)

    def factory(seed, values=None):
        beh = spec.build(Senses(world, seed, noise=noise, truth=truth), values)
        beh.reset(seed)
        return beh
    factory.spec = spec
    kicks = tuple(v for k, v in getattr(spec, "roles", {}).items() if k.startswith("kick") and v)
    return agent, world, factory, kicks


_CACHE: dict = {}


def _scoring(agent_path: str, truth: bool):
    """load_scoring's objects for this process, built once (one agent at a time)."""
    import os
    key = (os.path.abspath(agent_path), bool(truth))
    if key not in _CACHE:
        _CACHE.clear()
        _CACHE[key] = load_scoring(agent_path, truth=truth)
    return _CACHE[key]


def score_trial(agent_path: str, seed: int, *, truth: bool = False, record_paths: bool = False,
                cap_s: float = CAP_S) -> ScoreTrial:
    """One time-to-score trial of the agent in `agent_path`, seeded. Picklable (a module-level
    function of plain arguments): the process pool and Dask call it. The agent, its skills, its
    behaviour and the world are built once per process and cached."""
    agent, world, factory, kicks = _scoring(agent_path, truth)
    res = run_trial(agent, world, factory, seed, cap_s=cap_s, record_paths=record_paths, kick_skills=kicks)
    res.trace = None          # everything a report needs is in the result's own fields: keep the pickle small
    return res


class TimeToScore:
    """The time-to-score task for the optimiser (the paper's Section 4): the candidate's values
    go into one skill node of the agent (`node`), or, with node "behaviour", into the
    behaviour's thresholds (the paper's A5, tuned by hand there); everything else keeps its own. Fitness is
    the negative time to score (the harness maximises), so a cap costs -300.

        task = TimeToScore("library/agents/A0.agent", "WalkFront_S")
        task.evaluate(task.space().defaults, seed=3).fitness      # e.g. -142.6

    With `thresholds` (names of the behaviour's thresholds) the candidate is the node's
    parameters followed by those thresholds, optimised together: a skill and the behaviour that
    plays it depend on each other (how long the robot settles before a walk, say), and this is
    the paper's interdependence at the grain of one skill. With node "behaviour" and `thresholds`
    the candidate is those thresholds alone; the behaviour's others keep the agent's values.

    Picklable and small: it holds the agent's path; each worker loads the agent, its behaviour
    and the world once (the per-process cache of score_trial) and compiles only the node."""

    name = "time_to_score"
    unit = "s"
    penalty = -CAP_S               # a simulation that raised scores as a cap
    blowup = 1e6
    heading_limit_deg = None

    BEHAVIOUR = "behaviour"        # `node` for the behaviour's thresholds instead of a skill

    def __init__(self, agent_path: str, node: str, *, cap_s: float = CAP_S, truth: bool = False,
                 thresholds=()):
        self.agent_path = str(agent_path)
        self.node = str(node)
        self.skill = self.node
        self.cap_s = float(cap_s)
        self.truth = bool(truth)
        self.thresholds = tuple(str(t) for t in thresholds)

    @classmethod
    def load(cls, agent_path: str, node: str, **kw):
        """(task | None, diagnostics): the agent checked as `skilldsl score` checks it, and the
        node one of its skills with a template (an alias of a loaded skill counts)."""
        from ..diagnostics import did_you_mean, error
        try:
            agent = _scoring(agent_path, kw.get("truth", False))[0]
        except ScoreSetupError as exc:
            return None, list(exc.diagnostics)
        thresholds = tuple(kw.get("thresholds") or ())
        if thresholds:
            factory = _scoring(agent_path, kw.get("truth", False))[2]
            names = factory.spec.space.names
            for t in thresholds:
                if t not in names:
                    return None, [error("T004", f"the behaviour of agent {agent.name} has no threshold '{t}'",
                                        hint=did_you_mean(t, names) or f"thresholds: {', '.join(names)}")]
            if len(set(thresholds)) != len(thresholds):
                return None, [error("T004", f"--thresholds names a threshold twice: {', '.join(thresholds)}")]
        if node == cls.BEHAVIOUR:          # with thresholds: only those, the others keep the agent's values
            return cls(agent_path, node, **kw), cls._inert_warning(agent_path, agent.name, thresholds,
                                                                   kw.get("truth", False))
        n = agent.nodes.get(node)
        if n is None or n.loaded is None or n.loaded.template is None:
            return None, [error("T002", f"agent {agent.name} has no skill node '{node}' with a template",
                                hint=did_you_mean(node, agent.nodes) or f"skills: {', '.join(agent.nodes)}")]
        if thresholds:
            clash = sorted(set(thresholds) & set(n.param_space().names))
            if clash:
                return None, [error("T004", f"{node} has a PARAM named like the threshold {clash[0]}: "
                                            "the two cannot be optimised together")]
        return cls(agent_path, node, **kw), []

    @staticmethod
    def _inert_warning(agent_path, name: str, thresholds, truth: bool) -> list:
        """T006 (a warning) where some of the thresholds a behaviour run searches do nothing in
        this agent: their roles are not in its behaviour file (drive.NEEDS_ROLES). They are
        searched all the same (the search's space stays the behaviour's, so a run repeats)."""
        from ..behaviours.drive import inert_thresholds
        from ..diagnostics import warning
        factory = _scoring(agent_path, truth)[2]
        searched = tuple(thresholds) or factory.spec.space.names
        inert = {t: r for t, r in inert_thresholds(factory.spec.skills).items() if t in searched}
        if not inert:
            return []
        lacks = sorted({r for rs in inert.values() for r in rs})
        return [warning("T006", f"{len(inert)} of the {len(searched)} thresholds searched do nothing in agent "
                                f"{name}, whose behaviour has no role {', '.join(lacks)}: {', '.join(inert)}",
                        hint="they are searched all the same; --thresholds NAMES searches only the ones named")]

    def _setup(self):
        return _scoring(self.agent_path, self.truth)

    @functools.cached_property
    def tied(self) -> tuple[str, ...]:
        """The other skill nodes that read the node's parameter file and have its PARAMs (the
        agent's WalkCurve_L and WalkCurve_R, say, or curves reading the walk's file): the
        candidate's values go into them too, as the file's values would. Empty for the behaviour
        and for a node without its own file."""
        if self.node == self.BEHAVIOUR:
            return ()
        return self._setup()[0].tied_nodes(self.node)

    def space(self):
        """The node's parameters, its own values (the agent's parameter file) as the defaults."""
        agent, _, factory, _ = self._setup()
        if self.node == self.BEHAVIOUR:
            if self.thresholds:
                from ..params import ParamSpace
                return ParamSpace(factory.spec.space[t] for t in self.thresholds)
            return factory.spec.space
        sp = agent.nodes[self.node].param_space()
        if self.thresholds:
            from ..params import ParamSpace
            sp = sp.merge(ParamSpace(factory.spec.space[t] for t in self.thresholds))
        return sp

    def split(self, x) -> tuple[dict, dict]:
        """(the node's values, the thresholds' values) of a candidate (vector or mapping) of a
        task with `thresholds`; each complete (the node's and the behaviour's own values where
        the candidate leaves one out)."""
        agent, _, factory, _ = self._setup()
        node = agent.nodes[self.node]
        names = tuple(node.loaded.template.params.names)
        if not isinstance(x, dict):
            vec = np.asarray(x, dtype=float).ravel()
            allnames = names + self.thresholds
            if len(vec) != len(allnames):
                raise ValueError(f"{self.node} with {len(self.thresholds)} threshold(s): a vector of "
                                 f"{len(allnames)} values is needed, got {len(vec)}")
            x = dict(zip(allnames, vec.tolist()))
        thr = {**factory.spec.values, **{k: float(v) for k, v in x.items() if k in self.thresholds}}
        own = {**node.values(), **{k: v for k, v in x.items() if k not in self.thresholds}}
        return own, thr

    def env(self, x) -> dict:
        agent, _, factory, _ = self._setup()
        if self.node == self.BEHAVIOUR:
            if isinstance(x, dict):
                return {**factory.spec.values, **x}
            sp = self.space()
            vec = np.asarray(x, dtype=float).ravel()
            if len(vec) != len(sp.names):
                raise ValueError(f"the behaviour's {len(sp.names)} threshold(s) need a vector of as many values, "
                                 f"got {len(vec)}")
            return {**factory.spec.values, **dict(zip(sp.names, vec.tolist()))}
        if self.thresholds:
            return self.split(x)[0]
        node = agent.nodes[self.node]
        vals = node.values()
        if isinstance(x, dict):
            return {**vals, **x}
        names = node.loaded.template.params.names
        vec = np.asarray(x, dtype=float).ravel()
        if len(vec) != len(names):
            raise ValueError(f"{self.node}: a vector of {len(names)} values is needed, got {len(vec)}")
        return {**vals, **dict(zip(names, vec.tolist()))}

    def evaluate(self, x, seed: int):
        from .base import Evaluation
        agent, world, factory, kicks = self._setup()
        if self.node == self.BEHAVIOUR:
            from ..behaviours.params import CONSISTENCY
            vals = self.env(x)
            broken = [msg for ok, msg in CONSISTENCY if not ok(vals)]
            if broken:       # thresholds the behaviour file would refuse: scored as the cap, not simulated
                return Evaluation(-self.cap_s, {"fell": False, "falls": 0, "outcome": "inconsistent",
                                                "scored": False, "time_s": self.cap_s, "kicks": 0,
                                                "inconsistent": broken[0]})
            r = run_trial(agent, world, factory, seed, cap_s=self.cap_s, kick_skills=kicks,
                          behaviour_values=vals)
        else:
            own, thr = self.split(x) if self.thresholds else (self.env(x), None)
            if thr is not None:
                from ..behaviours.params import CONSISTENCY
                broken = [msg for ok, msg in CONSISTENCY if not ok(thr)]
                if broken:
                    return Evaluation(-self.cap_s, {"fell": False, "falls": 0, "outcome": "inconsistent",
                                                    "scored": False, "time_s": self.cap_s, "kicks": 0,
                                                    "inconsistent": broken[0]})
            # a tied node with PARAMs of its own (a curve's $c_yaw) keeps its values for them
            compiled = {n: agent.nodes[n].loaded.template.compile({**agent.nodes[n].values(), **own})
                        for n in (self.node, *self.tied)}
            r = run_trial(agent, world, factory, seed, cap_s=self.cap_s, kick_skills=kicks,
                          skills=compiled, behaviour_values=thr)
        # falls are paid for in time (the get-ups run on the clock); only a stuck robot counts as the
        # harness's "fell" (the run could not go on)
        return Evaluation(-float(r.time_s), {"fell": r.outcome == "stuck", "falls": r.falls, "outcome": r.outcome,
                                             "scored": r.scored, "time_s": r.time_s, "kicks": r.kicks})

    def evaluate_many(self, x, seeds) -> list:
        return [self.evaluate(x, s) for s in seeds]

    def describe(self) -> dict:
        d = {"task": self.name, "unit": self.unit, "penalty": self.penalty, "agent": self.agent_path,
             "skill": self.node, "cap_s": self.cap_s, "truth": self.truth}
        if self.thresholds:
            d["thresholds"] = list(self.thresholds)
        if self.tied:
            d["tied"] = list(self.tied)
        return d

    def extra_summary(self, mean: float) -> dict:
        return {"time_to_score_s": -mean}
