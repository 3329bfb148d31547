"""The skill machine: runs an agent graph on the robot (the paper's Section 4).

At each decision point a behaviour names the skill it wants; the machine switches only along
the agent's transitions and only at legal moments:

- a LOOP skill at the end of its cycle (after its last keyframe, when a new pass would begin);
- a one-shot skill once it has played all its keyframes (it holds its last pose until then);
- an edge marked ANYTIME at once (the machine then decides every `decide_period`).

When the wanted skill is not a direct successor, the machine takes the next hop of the
shortest legal route (`skilldsl.graph.routing.route_table`). Falls are the agent's business too:
on a fall the machine switches at once, from whatever skill, to the get-up the agent's
`ON FALL` rule names for the fall's direction. A finished get-up is left along its route to the
INITIAL skill (GetUp_Front -> Stand), which plays for `settle` seconds; the robot upright by
then, the behaviour takes over; still lying, the get-up for the direction it lies in is tried again, up to `max_getups` times in a row.
With an `ON FALL FIRST -> skill` rule the machine plays that skill first on every fall (a pose
held while the body comes to rest) and then chooses the get-up by how the robot lies at rest,
sides included; that first skill is not a get-up try.
The behaviour is not asked while a recovery plays out.

Between decision points the skill plays open loop, so each stretch is rolled out in C by the
world (`Trial.play`), falls found from the returned states at cycle resolution, and the run goes
on from the exact state of the fall's cycle.

    machine = SkillMachine(agent, world, seed=3)
    trace = machine.run(behaviour.decide, until_s=300.0, on_segment=task.watch)
    trace.log_text()          # "Stand, WalkFront_S, Turn_R, WalkFront_S, Stand, Kick_L, ..."
    trace.stats(agent.name)   # the JSON `skilldsl graph render --stats` draws
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from .episode import HARD_LIMIT_S, Trial, cycles_for, cycles_to_done
from .player import EPS

DECIDE_PERIOD = 0.06      # s between decisions where a decision can take effect at once (the vision period)
MAX_SEGMENT = 0.5         # s: the longest stretch played without looking (the task's watch runs after each)
MAX_GETUPS = 5            # get-up tries in a row before the run is given up as stuck
SETTLE = 0.5              # s after a get-up, in the skill it leads to, for the robot to be upright


class MachineError(ValueError):
    """The agent cannot be run (no INITIAL, a skill without compiled keyframes), or the
    behaviour named a skill the agent does not have."""


@dataclass(frozen=True)
class MachineView:
    """What a behaviour sees of the machine at a decision point."""
    time: float          # s since the run started
    skill: str           # the skill playing
    skill_time: float    # s since it was entered
    done: bool           # a one-shot skill that has played all its keyframes
    lying: bool          # the fall detector says the robot is down


@dataclass
class Trace:
    """What the machine did: the paper's game log, falls, and time per skill."""
    transitions: list = field(default_factory=list)   # (t, from, to, reason)
    falls: list = field(default_factory=list)         # (t, skill, direction, (from, to) that entered it or None)
    time_in: dict = field(default_factory=dict)       # skill -> seconds
    counts: dict = field(default_factory=dict)        # (from, to) -> count
    edge_falls: dict = field(default_factory=dict)    # (from, to) -> falls in the skill that transition entered
    stuck: str | None = None                          # why the run ended before its time, if it did
    no_route: dict = field(default_factory=dict)      # (from, wanted) -> times the behaviour asked for an unreachable skill

    def log_text(self, first: str | None = None) -> str:
        """The skills in the order they ran: "Stand, WalkFront_S, Turn_R, ..."."""
        names = ([first] if first else []) + [b for _, _, b, _ in self.transitions]
        return ", ".join(names)

    def stats(self, agent_name: str | None = None) -> dict:
        """Transition counts, falls per transition and per skill, time shares: the stats JSON of
        `skilldsl graph render AGENT --stats FILE` (docs/agents.md, "Numbers on edges")."""
        return stats_json([self.record()], agent_name)

    def record(self) -> tuple:
        """(counts, edge_falls, transitions, time_in, falls): what stats_json reads."""
        return self.counts, self.edge_falls, self.transitions, self.time_in, self.falls


def _is_fall_reason(reason) -> bool:
    return isinstance(reason, str) and "fall" in reason.lower()


def stats_json(records, agent_name: str | None = None) -> dict:
    """One stats JSON over many runs. Each record is (counts {(from, to): n}, edge_falls
    {(from, to): falls in the skill it entered}, log [(t, from, to, reason)], time_in {skill: s},
    fall_log [(t, skill, direction, edge)]): a Trace's `record()`, or a stored trial's fields.

    A transition's "falls" counts the falls in the skill it entered; "reason": "fall" marks a
    switch made because the robot fell (to a get-up), as the log tells. A skill's "entered"
    counts the transitions into it from another skill, its "falls" the falls that began in it."""
    counts: dict[tuple, int] = {}
    falls_on: dict[tuple, int] = {}
    by_fall: dict[tuple, int] = {}
    time_in: dict[str, float] = {}
    skill_falls: dict[str, int] = {}
    for c, ef, log, ti, fl in records:
        for k, v in c.items():
            counts[k] = counts.get(k, 0) + int(v)
        for k, v in ef.items():
            falls_on[k] = falls_on.get(k, 0) + int(v)
        for _, a, b, reason in log:
            if _is_fall_reason(reason):
                by_fall[(a, b)] = by_fall.get((a, b), 0) + 1
        for k, v in ti.items():
            time_in[k] = time_in.get(k, 0.0) + float(v)
        for entry in fl:
            skill_falls[entry[1]] = skill_falls.get(entry[1], 0) + 1
    for k in by_fall:                     # a fall switch the counts did not hold
        counts.setdefault(k, by_fall[k])
    rows = []
    for (a, b), c in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])):
        row = {"from": a, "to": b, "count": c, "falls": falls_on.get((a, b), 0)}
        if by_fall.get((a, b)):
            row["reason"] = "fall"
            if by_fall[(a, b)] < c:       # some of them were ordinary edges
                row["fall_switches"] = by_fall[(a, b)]
        rows.append(row)
    entered: dict[str, int] = {}
    for (a, b), c in counts.items():
        if a != b:
            entered[b] = entered.get(b, 0) + c
    names = list(dict.fromkeys([*sorted(time_in, key=lambda k: -time_in[k]), *entered, *skill_falls]))
    total = sum(time_in.values()) or 1.0
    skills = [{"name": n, "time_s": round(time_in.get(n, 0.0), 3), "share": round(time_in.get(n, 0.0) / total, 4),
               "entered": entered.get(n, 0), "falls": skill_falls.get(n, 0)} for n in names]
    out = {"transitions": rows, "skills": skills}
    return {"agent": agent_name, **out} if agent_name else out


class SkillMachine:
    """Runs `agent` (a checked skilldsl.graph AgentGraph) on `world` (skilldsl.sim.Simulator),
    from the world's current state, seeded. `skills` overrides the agent's compiled skills by
    node name (an optimiser's candidate for one node)."""

    def __init__(self, agent, world, *, seed: int = 0, skills: Mapping | None = None,
                 limit_s: float = HARD_LIMIT_S, segments: bool = True, decide_period: float = DECIDE_PERIOD,
                 max_segment: float = MAX_SEGMENT, max_getups: int = MAX_GETUPS, settle: float = SETTLE):
        from ..graph.routing import route_table
        if not agent.initial or agent.initial not in agent.nodes:
            raise MachineError(f"agent {agent.name} has no INITIAL skill")
        compiled = dict(agent.compiled_skills())
        if skills:
            compiled.update(skills)
        missing = [n for n in agent.nodes if n not in compiled]
        if missing:
            raise MachineError(f"agent {agent.name}: skill(s) {', '.join(missing)} have no compiled keyframes "
                               f"(run 'skilldsl graph check {agent.path}')")
        self.agent = agent
        self.world = world
        self.skills = compiled
        self.route = route_table(agent)
        self.anytime = {k: e.anytime for k, e in agent.edges.items()}
        self.anytime_out = {n: any(e.anytime for (a, _), e in agent.edges.items() if a == n) for n in agent.nodes}
        self.trial = Trial(world, seed, segments=segments, limit_s=limit_s)
        self.cycle = self.trial.cycle
        self.decide_cycles = max(1, int(round(decide_period / self.cycle)))
        self.max_cycles = max(1, int(round(max_segment / self.cycle)))
        self.max_getups = int(max_getups)
        self.trace = Trace()
        self.current = agent.initial
        self.entered_by: tuple | None = None
        self.tries = 0
        self.phase: str | None = None        # None, or a recovery in progress: "getup" | "settle"
        self.at_rest_pending = False         # the ON FALL FIRST skill plays; the get-up is chosen after it
        self.settle_end_k = 0
        self.settle_cycles = max(1, int(round(settle / self.cycle)))
        self.trial.set_skill(self.skills[self.current])

    # -- state ---------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.trial.k * self.cycle

    def view(self) -> MachineView:
        p = self.trial.player
        return MachineView(self.time, self.current, p.n * self.cycle, bool(p.done and not p.skill.loop),
                           bool(self.trial.falls.lying))

    def _duration(self) -> float:
        return float(sum(k.wait for k in self.skills[self.current].keyframes))

    def at_cycle_end(self) -> bool:
        """A LOOP skill that has just finished a pass (and has played at least one cycle)."""
        n = self.trial.player.n
        if n == 0:
            return False
        d = self._duration()
        if d <= EPS:
            return True
        c = self.cycle
        return int((n * c + EPS) // d) > int(((n - 1) * c + EPS) // d)

    def legal_now(self, dst: str) -> bool:
        """May the machine switch from the current skill to `dst` at this cycle?"""
        src = self.current
        if (src, dst) not in self.anytime:
            return False
        if self.anytime[(src, dst)]:
            return True
        sk = self.skills[src]
        if sk.loop:
            return self.at_cycle_end()
        return bool(self.trial.player.done)

    def _cycles_to_next_moment(self) -> int:
        """Cycles to play before the next decision point."""
        p = self.trial.player
        sk = self.skills[self.current]
        n = p.n
        if sk.loop:
            d = self._duration()
            if d <= EPS:
                nxt = 1
            else:
                m = int((n * self.cycle + EPS) // d) + 1
                nxt = max(1, cycles_for(m * d, self.cycle) - n)
        elif not p.done:
            nxt = max(1, cycles_to_done(sk, self.cycle) - n)
        else:
            nxt = self.decide_cycles
        if self.anytime_out[self.current]:
            nxt = min(nxt, self.decide_cycles)
        return min(nxt, self.max_cycles)

    # -- switching -----------------------------------------------------------------------------
    def switch(self, dst: str, reason: str) -> None:
        src = self.current
        tr = self.trace
        tr.transitions.append((round(self.time, 4), src, dst, reason))
        tr.counts[(src, dst)] = tr.counts.get((src, dst), 0) + 1
        self.current = dst
        self.entered_by = (src, dst)
        self.trial.set_skill(self.skills[dst])

    def _on_fall(self, t_fall: float) -> bool:
        """Record a fall and switch to its get-up. False when the agent has none for it."""
        direction = self.trial.falls.direction or "front"
        tr = self.trace
        tr.falls.append((round(t_fall, 4), self.current, direction, self.entered_by))
        if self.entered_by is not None:
            tr.edge_falls[self.entered_by] = tr.edge_falls.get(self.entered_by, 0) + 1
        g = self.agent.getup_for(direction, side=self.trial.falls.side)
        if g is None:
            tr.stuck = f"fell to the {direction} in {self.current}; the agent has no get-up for it"
            return False
        self.phase = "getup"
        first = self.agent.first_on_fall
        if first is not None:
            self.tries, self.at_rest_pending = 0, True
            self.switch(first, "fall")
            return True
        self.tries = 1
        self.switch(g, "fall")
        return True

    def _recovery(self) -> bool:
        """Advance a recovery after a fall: a get-up that has finished is left along its route
        to the INITIAL skill (GetUp_Front -> Stand), where the robot has `settle` seconds to be
        upright by the fall detector; still lying then, the get-up for the direction it lies in
        is tried again. False when the robot is stuck (no get-up, or too many tries)."""
        tr = self.trial
        if self.phase == "getup" and tr.player.done and self.at_rest_pending:
            self.at_rest_pending = False
            if tr.falls.lying:                  # at rest now: the get-up for the way it lies
                direction = tr.falls.direction or "front"
                g = self.agent.getup_for(direction, side=tr.falls.side)
                if g is None:
                    self.trace.stuck = f"lying ({direction}) with no get-up for it"
                    return False
                self.tries = 1
                self.switch(g, "fall, at rest")
                return True
            if self.current != self.agent.initial:   # came to rest upright: no get-up, to INITIAL
                self.switch(self.agent.initial, "recovered")
            self.phase = "settle"
            self.settle_end_k = tr.k + self.settle_cycles
            return True
        if self.phase == "getup" and tr.player.done:
            hop = self.route.get((self.current, self.agent.initial))
            if hop is not None and hop != self.current:
                self.switch(hop, "recovered")
            self.phase = "settle"
            self.settle_end_k = tr.k + self.settle_cycles
        if self.phase == "settle" and tr.k >= self.settle_end_k:
            if not tr.falls.lying:
                self.phase, self.tries = None, 0
            else:
                direction = tr.falls.direction or "front"
                g = self.agent.getup_for(direction, side=tr.falls.side)
                if g is None or self.tries >= self.max_getups:
                    self.trace.stuck = (f"still lying ({direction}) after {self.tries} get-up tries"
                                        if g is not None else f"lying ({direction}) with no get-up for it")
                    return False
                self.tries += 1
                self.phase = "getup"
                self.switch(g, "retry")
        return True

    def decide(self, want: Callable[[MachineView], str]) -> None:
        """One decision point: ask the behaviour, switch when the route's next hop is legal now."""
        wanted = want(self.view())
        if wanted not in self.agent.nodes:
            raise MachineError(f"the behaviour asked for skill '{wanted}', which agent {self.agent.name} does not have")
        cur = self.current
        hop = self.route.get((cur, wanted))
        if hop is None:
            key = (cur, wanted)
            self.trace.no_route[key] = self.trace.no_route.get(key, 0) + 1
            return
        if hop == cur:
            sk = self.skills[cur]
            # a finished one-shot wanted again starts over, where it may follow itself
            if not sk.loop and self.trial.player.done and (cur, cur) in self.anytime:
                self.switch(cur, "wanted")
            return
        if self.legal_now(hop):
            self.switch(hop, "wanted" if hop == wanted else f"route to {wanted}")

    # -- the run -------------------------------------------------------------------------------
    def run(self, want: Callable[[MachineView], str], *, until_s: float | None = None,
            on_segment: Callable | None = None) -> Trace:
        """Run until `until_s` seconds have passed (or the trial's limit), `on_segment(machine,
        observations)` returns True (the task's stop: a goal), the robot is stuck, or the physics
        blows up. `on_segment` is called after every stretch with that stretch's observations
        (per cycle: time, torso pose, ball, ...); it may move the ball (a kick-in)."""
        tr = self.trial
        end_k = tr.limit_cycles if until_s is None else min(tr.limit_cycles, cycles_for(until_s, self.cycle))
        while tr.k < end_k and not tr.stopped and self.trace.stuck is None:
            if self.phase is not None and not self._recovery():
                break
            recovering = self.phase is not None     # a get-up and its settling play out, whatever is wanted
            if not recovering:
                self.decide(want)
            n = min(self._cycles_to_next_moment(), end_k - tr.k)
            if self.phase == "settle":
                n = max(1, min(n, self.settle_end_k - tr.k))
            k0 = tr.k
            name = self.current
            t_fall = tr.play(n, stop_at_fall=not recovering)
            played = tr.k - k0
            self.trace.time_in[name] = self.trace.time_in.get(name, 0.0) + played * self.cycle
            if on_segment is not None and played > 0 and on_segment(self, tr.log[-1][0]):
                break
            if t_fall is not None and not recovering and not self._on_fall(t_fall):
                break
        if tr.unstable and self.trace.stuck is None:
            self.trace.stuck = "the physics became unstable"
        return self.trace
