"""The checked agent: skills as nodes, legal transitions as edges, REQUIRE rules, fall rules and
the behaviour, as data.

`AgentGraph.graph` is a `networkx.DiGraph` (node attribute `skill`: the `SkillNode`; edge
attributes `edge`: the `Edge`). Algorithms over it are plain functions (checks.py, routing.py).
Fall rules (`ON FALL FRONT -> GetUp_Front`) are not edges: they apply from every skill, so the
graph holds only the ordinary transitions (a get-up is a node, left along its ordinary edges).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..span import Span
from .ast import AgentFile, Require


@dataclass
class LoadedSkill:
    """A skill loaded by a USE line: its template (None where only compiled numbers are known)."""
    name: str
    template: object | None          # skilldsl.skill.SkillTemplate
    compiled: object | None          # skilldsl.skill.CompiledSkill with its default values
    file: str | None
    use_span: Span | None            # the USE item that brought it in
    mirror_of: str | None = None     # SKILL x MIRROR y in its skill file: y

    @property
    def loop(self) -> bool | None:
        if self.compiled is not None:
            return bool(self.compiled.loop)
        if self.template is not None:
            return bool(self.template.loop)
        return None


@dataclass
class SkillNode:
    name: str
    template: str                    # the loaded skill whose template it runs (its own name unless aliased)
    loaded: LoadedSkill | None       # None: unknown skill (reported as G101)
    params_file: Path | None = None
    params: dict[str, float] = field(default_factory=dict)   # values from params_file
    compiled: object | None = None   # CompiledSkill with this node's values
    alias_span: Span | None = None   # the SKILL line defining it, if any
    first_span: Span | None = None   # first mention in the agent file

    @property
    def own_params(self) -> bool:
        """True where the agent gives the skill its own (optimised) parameter set (thick border)."""
        return self.params_file is not None

    @property
    def is_alias(self) -> bool:
        return self.template != self.name

    @property
    def loop(self) -> bool | None:
        if self.compiled is not None:
            return bool(self.compiled.loop)
        return self.loaded.loop if self.loaded else None

    @property
    def span(self) -> Span | None:
        return self.alias_span or self.first_span

    def values(self) -> dict[str, float]:
        """Every parameter of its template: the defaults overridden by its own parameter file."""
        tmpl = self.loaded.template if self.loaded else None
        if tmpl is None:
            return {}
        return dict(zip(tmpl.params.names, (float(v) for v in tmpl.params.vector(self.params))))

    def param_space(self):
        """Its template's ParamSpace with this node's values as the defaults: what an optimiser
        of this skill (under this agent) starts from. None for an unknown skill."""
        tmpl = self.loaded.template if self.loaded else None
        return tmpl.params.with_defaults(self.params) if tmpl is not None else None


@dataclass
class Edge:
    src: str
    dst: str
    anytime: bool
    span: Span                       # where the edge is written (the target's name on its line)
    line: int

    def fires(self, src_loop: bool | None) -> str:
        """When the transition may fire: "anytime", "cycle_end" (LOOP source) or "finish" (one-shot)."""
        if self.anytime:
            return "anytime"
        if src_loop is None:
            return "end"
        return "cycle_end" if src_loop else "finish"


@dataclass
class FallRule:
    """`ON FALL <direction> -> <skill>`: on a fall in that direction, from any skill, switch at
    once to the get-up `skill`."""
    direction: str                   # "front" | "back" | "left" | "right" | "any" | "first"
    skill: str
    span: Span                       # the ON FALL line
    skill_span: Span | None = None   # the get-up's name on that line


@dataclass
class BehaviourRef:
    """`BEHAVIOUR name WITH "file"`: the behaviour that drives the agent and its parameter file
    (resolved like a SKILL ... WITH file: relative to the agent file; None without WITH)."""
    name: str
    path: Path | None
    span: Span                       # the BEHAVIOUR line
    path_span: Span | None = None    # the quoted path on that line


@dataclass
class AgentGraph:
    name: str
    path: str
    file: AgentFile
    initial: str | None = None
    initial_span: Span | None = None
    loaded: dict[str, LoadedSkill] = field(default_factory=dict)
    nodes: dict[str, SkillNode] = field(default_factory=dict)
    edges: dict[tuple[str, str], Edge] = field(default_factory=dict)
    rules: list[Require] = field(default_factory=list)
    fall_rules: dict[str, FallRule] = field(default_factory=dict)    # direction -> rule, file order
    behaviour: BehaviourRef | None = None
    diagnostics: list = field(default_factory=list)     # found while loading (syntax, files, names)
    allow: tuple = ()                # folders besides its own and the library that USE/WITH may read
    _graph: object = None

    # -- structure -----------------------------------------------------------------------------
    @property
    def graph(self):
        """The transitions as a networkx.DiGraph, nodes and edges in file order."""
        if self._graph is None:
            import networkx as nx
            g = nx.DiGraph(name=self.name)
            for n, node in self.nodes.items():
                g.add_node(n, skill=node)
            for (a, b), e in self.edges.items():
                g.add_edge(a, b, edge=e)
            self._graph = g
        return self._graph

    def successors(self, name: str) -> list[str]:
        """The skills `name` has a transition to, in file order."""
        g = self.graph
        return list(g.successors(name)) if name in g else []

    def predecessors(self, name: str) -> list[str]:
        """The skills with a transition to `name`, in file order."""
        g = self.graph
        return list(g.predecessors(name)) if name in g else []

    def tied_nodes(self, name: str) -> tuple[str, ...]:
        """The skill nodes other than `name` that read the same parameter file (WITH) as `name`
        and have every PARAM `name` has (WalkCurve_L and WalkCurve_R, both WITH "curve.toml"; or
        curves reading the walk's own file, WalkFront_S's twelve PARAMs and a `$c_yaw` of their
        own): a change to that file's values for `name`'s PARAMs changes them all, so an
        optimiser's candidate for `name` goes into each. Not the other way round: a node with a
        PARAM `name` lacks would get it from a file `name` itself reads (warning G105). Empty
        for a node without its own file."""
        import os

        def key(m):
            if m is None or m.params_file is None or m.loaded is None or m.loaded.template is None:
                return None
            return os.path.realpath(m.params_file), frozenset(m.loaded.template.params.names)

        own = key(self.nodes.get(name))
        if own is None:
            return ()
        others = ((k, key(m)) for k, m in self.nodes.items() if k != name)
        return tuple(k for k, o in others if o is not None and o[0] == own[0] and own[1] <= o[1])

    def getup_for(self, direction: str, side: str | None = None) -> str | None:
        """The get-up for a fall in `direction` ("front", "back", "left", "right"): with `side`
        ("left"/"right": the robot lies squarely on that side), that side's rule first; then the
        direction's own rule, else the ON FALL ANY rule, else None (a fall then ends the run)."""
        if side and str(side).lower() in self.fall_rules:
            return self.fall_rules[str(side).lower()].skill
        rule = self.fall_rules.get(str(direction).lower()) or self.fall_rules.get("any")
        return rule.skill if rule is not None else None

    @property
    def first_on_fall(self) -> str | None:
        """The skill of `ON FALL FIRST -> skill`: played on every fall before any get-up, so that
        the get-up is chosen (`getup_for`) by how the robot lies once it has come to rest, not by
        the way it was falling when the detector tripped. None without that rule."""
        rule = self.fall_rules.get("first")
        return rule.skill if rule is not None else None

    @property
    def getups(self) -> list[str]:
        """The distinct get-up skills named by fall rules, in file order."""
        return list(dict.fromkeys(r.skill for r in self.fall_rules.values()))

    def fall_directions(self, skill: str) -> list[str]:
        """The directions whose rule names `skill` (empty for a skill that is not a get-up)."""
        return [d for d, r in self.fall_rules.items() if r.skill == skill]

    def compiled_skills(self) -> dict[str, object]:
        """name -> CompiledSkill (with each node's own values) for every known skill of the agent."""
        return {n: node.compiled for n, node in self.nodes.items() if node.compiled is not None}

    def fires(self, src: str, dst: str) -> str:
        node = self.nodes.get(src)
        return self.edges[(src, dst)].fires(node.loop if node else None)

    def mirror_pairs(self) -> list[tuple[str, str]]:
        """Pairs of nodes that are mirror images: by MIRROR in their skill files, else by an
        _L/_R (or _Left/_Right) name suffix with the same stem. Each node has one partner at most."""
        pairs: list[tuple[str, str]] = []
        taken: set[str] = set()
        by_template: dict[str, list[str]] = {}
        for n, node in self.nodes.items():
            by_template.setdefault(node.template, []).append(n)
        for n, node in self.nodes.items():
            if n in taken or node.loaded is None or node.is_alias or not node.loaded.mirror_of:
                continue
            partner = node.loaded.mirror_of
            if partner in self.nodes and partner not in taken and partner != n:
                pairs.append(tuple(sorted((n, partner), key=_lr_key)))
                taken.update((n, partner))
        suffixes = (("_L", "_R"), ("_Left", "_Right"), ("_l", "_r"))
        for n in self.nodes:
            if n in taken:
                continue
            for left, right in suffixes:
                if n.endswith(left):
                    partner = n[: -len(left)] + right
                    if partner in self.nodes and partner not in taken:
                        pairs.append((n, partner))
                        taken.update((n, partner))
                        break
        return pairs

    def mirror_map(self) -> dict[str, str]:
        m = {}
        for a, b in self.mirror_pairs():
            m[a], m[b] = b, a
        return m

    # -- output --------------------------------------------------------------------------------
    def to_json(self) -> dict:
        return {
            "agent": self.name, "file": self.path, "initial": self.initial,
            "skills": [{"name": n, "template": node.template, "loop": node.loop,
                        "own_params": node.own_params,
                        "params_file": str(node.params_file) if node.params_file else None,
                        "known": node.loaded is not None}
                       for n, node in self.nodes.items()],
            "transitions": [{"from": a, "to": b, "fires": self.fires(a, b), "line": e.line}
                            for (a, b), e in self.edges.items()],
            "rules": [{"kind": r.kind, "skill": r.skill.text, "allowed": [x.text for x in r.allowed],
                       "line": r.span.line} for r in self.rules],
            "mirror_pairs": [list(p) for p in self.mirror_pairs()],
            "fall_rules": [{"direction": r.direction, "skill": r.skill, "line": r.span.line}
                           for r in self.fall_rules.values()],
            "behaviour": ({"name": self.behaviour.name,
                           "file": str(self.behaviour.path) if self.behaviour.path is not None else None,
                           "line": self.behaviour.span.line} if self.behaviour is not None else None),
        }


def _lr_key(name: str):
    return (0 if name.endswith(("_L", "_Left", "_l")) else 1, name)
