"""Graph checks over a loaded AgentGraph (networkx algorithms; located diagnostics).

    G110 error    skill unreachable from INITIAL
    G111 error    trap: no way back to INITIAL from a reachable skill
    G112 error    one-shot skill with no outgoing transition
    G120 error    transition breaks REQUIRE X FROM ...
    G121 error    transition breaks REQUIRE X ONLY_VIA Y
    G130 warning  skill loaded (USE) but never used
    G140 warning  pose jump over a transition above the threshold (degrees)
    G150 warning  mirrored pair of skills whose transitions are not mirrored
    G192 error    a get-up (named by ON FALL) has no route back to INITIAL
    G193 warning  a get-up is a LOOP skill (a get-up must finish to be left)
    G194 warning  no fall rule covers a fall to the front (or back): such a fall ends the run

and, for the run-time skill machine's pre-flight, `runnable_diagnostics` (errors only):

    G195 error    no get-up for a fall to the front (or back)
    G196 error    no BEHAVIOUR line

(G190, an unknown skill in a fall rule, and G191, a direction given twice, are found while loading.)
"""

from __future__ import annotations

from ..diagnostics import Diagnostic, error, warning
from ..span import Span
from .model import AgentGraph

# The fall directions a runnable agent must cover: the fall detector reports a fall to the side
# as front or back when the torso ends up face down or face up (left/right rules are optional).
REQUIRED_FALLS = ("front", "back")

# About what a joint at Nao's top speed (6.14 rad/s = 352 deg/s) covers in 0.17 s, two of the
# walks' 80 ms keyframes: a larger jump cannot be finished before the next skill's second keyframe.
DEFAULT_MAX_JUMP_DEG = 60.0


def check(agent: AgentGraph, *, max_jump: float | None = DEFAULT_MAX_JUMP_DEG) -> list[Diagnostic]:
    """Every diagnostic for the agent: those found while loading, then the graph checks.
    `max_jump` (degrees) is the pose continuity threshold; None turns that check off."""
    out = list(agent.diagnostics)
    out += check_reachability(agent)
    out += check_rules(agent)
    out += check_unused(agent)
    if max_jump is not None:
        out += check_pose_continuity(agent, max_jump)
    out += check_mirrored_edges(agent)
    out += check_falls(agent)
    return out


def runnable_diagnostics(agent: AgentGraph, *, need_behaviour: bool = True) -> list[Diagnostic]:
    """The skill machine's pre-flight, before any simulation: every error of `check`, plus errors
    where a fall to the front or back has no get-up (G195) and, when `need_behaviour`, where no
    BEHAVIOUR is declared (G196). A missing INITIAL is G104 (found while loading). Errors only."""
    out = [d for d in check(agent, max_jump=None) if d.is_error]
    if any(d.code == "G002" for d in out):
        return out        # the file cannot be read: nothing more to say
    at = _agent_line(agent)
    for direction in REQUIRED_FALLS:
        if agent.getup_for(direction) is None:
            out.append(_diag(agent, error, "G195",
                             f"agent {agent.name} cannot run: no get-up for a fall to the {direction}",
                             at, _fall_hint(direction)))
    if need_behaviour and agent.behaviour is None:
        out.append(_diag(agent, error, "G196", f"agent {agent.name} cannot run: it has no BEHAVIOUR line", at,
                         'add a line such as: BEHAVIOUR DriveBallToGoal WITH "../behaviours/drive_ball_to_goal.toml"'))
    return out


def _diag(agent, make, code, msg, span, hint=None):
    return make(code, msg, span, hint, agent.file.source_line(span))


def _agent_line(agent: AgentGraph) -> Span:
    """Where an agent-wide problem is reported: its AGENT line, else its first statement."""
    from .ast import AgentDecl
    stmts = agent.file.statements
    st = next((s for s in stmts if isinstance(s, AgentDecl)), None) or next(iter(stmts), None)
    return st.span if st is not None else Span(agent.path, 1, 1)


def _fall_hint(direction: str) -> str:
    getup = "GetUp_Front" if direction == "front" else "GetUp_Back"
    return (f"add: ON FALL {direction.upper()} -> {getup} (USE {getup}, and {getup} -> Stand), "
            "or ON FALL ANY -> a get-up")


def _reach(agent: AgentGraph) -> set[str]:
    """The skills the agent can be in: those reached from INITIAL, and from the get-ups (a fall
    can happen in any skill, so every get-up is entered) and what they lead to."""
    import networkx as nx
    g = agent.graph
    starts = [agent.initial] + [u for u in agent.getups if u in g]
    reach: set[str] = set()
    for s in starts:
        if s not in reach:
            reach |= nx.descendants(g, s) | {s}
    return reach


def check_reachability(agent: AgentGraph) -> list[Diagnostic]:
    import networkx as nx
    out = []
    g = agent.graph
    init = agent.initial
    if init is None or init not in g:
        return out
    reach = _reach(agent)
    back = nx.ancestors(g, init) | {init}
    getups = set(agent.getups)
    for n, node in agent.nodes.items():
        if node.loaded is None:
            continue          # unknown skill: reported as G101
        if n not in reach:
            preds = agent.predecessors(n)
            hint = (f"it is entered only from {', '.join(preds)}, themselves unreachable" if preds
                    else f"add a transition into it, e.g. {init} -> {n}")
            out.append(_diag(agent, error, "G110", f"skill '{n}' cannot be reached from INITIAL {init}",
                             node.span, hint))
    for n, node in agent.nodes.items():
        if node.loaded is None or n in getups:
            continue          # a get-up with no way back: G192 (check_falls)
        one_shot_dead_end = node.loop is False and g.out_degree(n) == 0
        if one_shot_dead_end:
            out.append(_diag(agent, error, "G112",
                             f"one-shot skill '{n}' has no outgoing transition: the agent stops when it ends",
                             node.span, f"add a transition out of it, e.g. {n} -> {init}"))
            continue
        if n in reach and n not in back:
            succ = [s for s in agent.successors(n) if s != n]
            hint = (f"from '{n}' the agent can only go on to {', '.join(succ)}, none of which leads back"
                    if succ else f"add a transition out of it, e.g. {n} -> {init}")
            out.append(_diag(agent, error, "G111", f"trap: no way back to INITIAL {init} from '{n}'",
                             node.span, hint))
    return out


def check_falls(agent: AgentGraph) -> list[Diagnostic]:
    """Fall rules: each get-up leads back to INITIAL (G192) and is a one-shot skill (G193); falls to
    the front and back are covered (G194). Every skill reaches a get-up by construction: a fall
    rule applies from every skill."""
    import networkx as nx
    out = []
    g = agent.graph
    init = agent.initial
    back = nx.ancestors(g, init) | {init} if init is not None and init in g else None
    for skill in agent.getups:
        node = agent.nodes.get(skill)
        if node is None or node.loaded is None:
            continue          # unknown: G190
        rule = next(r for r in agent.fall_rules.values() if r.skill == skill)
        span = rule.skill_span or rule.span
        dirs = ", ".join(d.upper() for d in agent.fall_directions(skill))
        first_only = agent.fall_directions(skill) == ["first"]   # hands over to a get-up, not by a route
        if back is not None and skill not in back and not first_only:
            succ = [s for s in agent.successors(skill) if s != skill]
            hint = (f"from '{skill}' the agent can only go on to {', '.join(succ)}, none of which leads back"
                    if succ else f"add a transition out of it, e.g. {skill} -> {init}")
            out.append(_diag(agent, error, "G192", f"get-up '{skill}' (ON FALL {dirs}) has no route back to "
                             f"INITIAL {init}: after getting up the agent is stuck", span, hint))
        if node.loop:
            out.append(_diag(agent, warning, "G193", f"get-up '{skill}' (ON FALL {dirs}) is a LOOP skill: a get-up "
                             "must finish to be left", span, "use a one-shot skill (no LOOP line) as the get-up"))
    if not agent.nodes or any(d.code == "G002" for d in agent.diagnostics):
        return out
    at = _agent_line(agent)
    for direction in REQUIRED_FALLS:
        if agent.getup_for(direction) is None:
            out.append(_diag(agent, warning, "G194", f"no fall rule covers a fall to the {direction}: such a fall "
                             "ends the run", at, _fall_hint(direction)))
    return out


def check_rules(agent: AgentGraph) -> list[Diagnostic]:
    out = []
    for rule in agent.rules:
        x = rule.skill.text
        allowed = {a.text for a in rule.allowed}
        text = " ".join(agent.file.source_line(rule.span).split("#", 1)[0].split())
        for (a, b), e in agent.edges.items():
            if a == b:
                continue          # staying in a skill is neither entering nor leaving it
            if rule.kind == "from" and b == x and a not in allowed:
                out.append(_diag(agent, error, "G120",
                                 f"transition {a} -> {x} breaks '{text}' (line {rule.span.line})", e.span,
                                 f"{x} may be entered only from {', '.join(sorted(allowed))}"))
            elif rule.kind == "only_via":
                y = rule.allowed[0].text
                if b == x and a != y:
                    out.append(_diag(agent, error, "G121",
                                     f"transition {a} -> {x} breaks '{text}' (line {rule.span.line})", e.span,
                                     f"{x} may be entered only from {y}: route through it ({a} -> {y} -> {x})"))
                elif a == x and b != y:
                    out.append(_diag(agent, error, "G121",
                                     f"transition {x} -> {b} breaks '{text}' (line {rule.span.line})", e.span,
                                     f"{x} may be left only to {y}: route through it ({x} -> {y} -> {b})"))
    return out


def check_unused(agent: AgentGraph) -> list[Diagnostic]:
    used = set(agent.nodes) | {n.template for n in agent.nodes.values()}
    # a skill defined as another's mirror image needs its source loaded
    used |= {agent.loaded[u].mirror_of for u in list(used) if u in agent.loaded and agent.loaded[u].mirror_of}
    out = []
    for name, ls in agent.loaded.items():
        if name not in used:
            where = f" (from {ls.file})" if ls.file else ""
            out.append(_diag(agent, warning, "G130", f"skill '{name}'{where} is loaded but never used", ls.use_span,
                             "add transitions for it or load fewer skills"))
    return out


def pose_jump(a_compiled, b_compiled, *, anytime: bool = False) -> tuple[float, str | None, float, float]:
    """The largest joint jump (degrees) from A's last pose (any of A's poses when `anytime`) to B's
    first: (jump, joint, from_deg, to_deg)."""
    if not a_compiled or not b_compiled or not a_compiled.keyframes or not b_compiled.keyframes:
        return 0.0, None, 0.0, 0.0
    first = b_compiled.keyframes[0].targets
    frames = a_compiled.keyframes if anytime else a_compiled.keyframes[-1:]
    best = (0.0, None, 0.0, 0.0)
    for k in frames:
        for j, v in k.targets.items():
            if j in first:
                d = abs(first[j] - v)
                if d > best[0]:
                    best = (d, j, v, first[j])
    return best


def check_pose_continuity(agent: AgentGraph, max_jump: float = DEFAULT_MAX_JUMP_DEG) -> list[Diagnostic]:
    out = []
    for (a, b), e in agent.edges.items():
        if a == b:
            continue      # a LOOP skill's wrap (last keyframe to first) is the skill's own, not a transition
        na, nb = agent.nodes.get(a), agent.nodes.get(b)
        if na is None or nb is None:
            continue
        jump, joint, v0, v1 = pose_jump(na.compiled, nb.compiled, anytime=e.anytime)
        own = pose_jump(nb.compiled, nb.compiled)[0] if nb.loop else 0.0   # B's own wrap, last to first
        if joint is not None and jump > max_jump and jump > own + 1e-9:
            which = "one of its poses" if e.anytime else "its last pose"
            out.append(_diag(agent, warning, "G140",
                             f"{a} -> {b}: joint {joint} jumps {jump:.1f} deg (from {v0:.1f} in {which} to "
                             f"{v1:.1f} in {b}'s first), more than {max_jump:g}", e.span,
                             "insert a skill in between, soften the keyframes, or raise --max-jump"))
    return out


def check_mirrored_edges(agent: AgentGraph) -> list[Diagnostic]:
    m = agent.mirror_map()
    if not m:
        return []
    out = []
    for (a, b), e in agent.edges.items():
        if a not in m and b not in m:
            continue
        if agent.nodes[a].loaded is None or agent.nodes[b].loaded is None:
            continue
        ma, mb = m.get(a, a), m.get(b, b)
        if (ma, mb) not in agent.edges:
            pair = next(p for p in agent.mirror_pairs() if a in p or b in p)
            out.append(_diag(agent, warning, "G150",
                             f"{a} -> {b} has no mirror image: {ma} -> {mb} is missing "
                             f"({pair[0]} and {pair[1]} are a mirrored pair)", e.span,
                             f"add {ma} -> {mb}, or drop {a} -> {b}"))
    return out
