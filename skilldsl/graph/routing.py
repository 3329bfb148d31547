"""Routes through an agent's legal transitions: what the run-time skill machine asks.

    route(agent, "WalkFront_F", "Turn_L")      -> ["WalkFront_F", "WalkFront_S", "Turn_L"]
    next_skill(agent, "WalkFront_F", "Turn_L") -> "WalkFront_S"

Routes are shortest in the number of transitions; ties go to the transition written first in
the agent file. No route raises `NoRoute` carrying a located diagnostic (G160/G101). Routes use
the ordinary transitions only: a fall rule (ON FALL FRONT -> GetUp_Front) is no route into its
get-up; the skill machine switches to it on a fall, and routes out of it as from any skill.
"""

from __future__ import annotations

from ..diagnostics import Diagnostic, did_you_mean, error
from .model import AgentGraph


class NoRoute(LookupError):
    """No legal sequence of transitions leads from `current` to `wanted`."""

    def __init__(self, diagnostic: Diagnostic):
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic

    def __reduce__(self):         # picklable: a worker process hands it back
        return (type(self), (self.diagnostic,))


def find_route(agent: AgentGraph, current: str, wanted: str) -> tuple[list[str] | None, list[Diagnostic]]:
    """The shortest legal skill sequence from `current` to `wanted` (both included), or
    (None, [diagnostic]). `current == wanted` gives [current]: the skill keeps running."""
    diags = []
    for role, name in (("current", current), ("wanted", wanted)):
        if name not in agent.nodes:
            diags.append(error("G101", f"unknown skill '{name}' ({role} skill) in agent {agent.name}", None,
                               did_you_mean(name, agent.nodes) or f"skills: {', '.join(agent.nodes)}"))
    if diags:
        return None, diags
    if current == wanted:
        return [current], []
    path = _paths_from(agent, current).get(wanted)
    broken = [n for n in path or () if agent.nodes[n].loaded is None]
    if broken:    # an unknown skill, or an alias of a cycle: nothing to run (graph check says why)
        node = agent.nodes[broken[0]]
        return None, [error("G101", f"skill '{broken[0]}' on the route has no loaded template", node.span,
                            "run 'skilldsl graph check' on the agent", agent.file.source_line(node.span))]
    if path is None:
        node = agent.nodes[wanted]
        import networkx as nx
        reach = nx.descendants(agent.graph, current) | {current}
        hint = (f"from {current} the agent can reach {', '.join(sorted(reach - {current}))}"
                if len(reach) > 1 else f"{current} has no transition to another skill")
        entered = agent.predecessors(wanted)
        if entered:
            hint += f"; {wanted} is entered only from {', '.join(entered)}"
        dirs = agent.fall_directions(wanted)
        if dirs:
            rule = agent.fall_rules[dirs[0]]
            hint += (f"; {wanted} is a get-up (ON FALL {', '.join(d.upper() for d in dirs)}, line "
                     f"{rule.span.line}): it is entered on a fall, not by a route")
        span = node.span
        return None, [error("G160", f"no route from {current} to {wanted} in agent {agent.name}", span, hint,
                            agent.file.source_line(span))]
    return path, []


def route(agent: AgentGraph, current: str, wanted: str) -> list[str]:
    """The shortest legal skill sequence from `current` to `wanted`; raises NoRoute."""
    path, diags = find_route(agent, current, wanted)
    if path is None:
        raise NoRoute(diags[0])
    return path


def next_skill(agent: AgentGraph, current: str, wanted: str) -> str:
    """The first step of route(current, wanted): the skill to run after `current`."""
    path = route(agent, current, wanted)
    return path[1] if len(path) > 1 else path[0]


def _paths_from(agent: AgentGraph, a: str) -> dict[str, list[str]]:
    """Shortest paths from `a` to every skill it reaches. networkx's breadth-first search takes
    each skill's transitions in insertion (file) order and keeps the first path it finds to a
    skill: so ties go to the transition written first."""
    import networkx as nx
    return nx.single_source_shortest_path(agent.graph, a)


def route_table(agent: AgentGraph) -> dict[tuple[str, str], str]:
    """next_skill for every (current, wanted) pair with a route: a lookup table for controllers."""
    table = {}
    for a in agent.nodes:
        paths = _paths_from(agent, a)
        for b in agent.nodes:
            if a == b:
                table[(a, b)] = a
            elif b in paths:
                table[(a, b)] = paths[b][1]
    return table
