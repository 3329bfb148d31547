"""Agent file -> AgentGraph: read the text, load the skills it USEs, resolve aliases and their
parameter files, collect the edges and rules. Problems are returned as diagnostics (G0xx, G1xx
for names), never raised. The graph checks proper live in checks.py."""

from __future__ import annotations

import glob as _glob
import os
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path

from ..diagnostics import did_you_mean, error, warning
from ..span import Span
from .model import AgentGraph, Edge, LoadedSkill, SkillNode
from .parser import AgentDecl, Alias, EdgeStmt, Initial, Require, Use, parse_agent_text


def load_agent(path: str | Path, *, skills: Mapping[str, object] | None = None) -> AgentGraph:
    """Read and resolve an agent file. `skills` (name -> SkillTemplate or CompiledSkill) adds
    skills as if USEd, for callers that have them in memory."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        g = AgentGraph(name=p.stem, path=str(path), file=parse_agent_text("", str(path)))
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        g.diagnostics.append(error("G002", f"cannot read agent file {path}: {reason}"))
        return g
    return load_agent_text(text, str(path), base_dir=p.parent, skills=skills)


def load_agent_text(text: str, path: str = "<agent>", *, base_dir: str | Path | None = None,
                    skills: Mapping[str, object] | None = None) -> AgentGraph:
    af = parse_agent_text(text, path)
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    g = AgentGraph(name=Path(path).stem if not path.startswith("<") else "agent", path=path, file=af)
    diags = g.diagnostics
    diags.extend(af.diagnostics)

    def err(code, msg, span, hint=None):
        diags.append(error(code, msg, span, hint, af.source_line(span)))

    def warn(code, msg, span, hint=None):
        diags.append(warning(code, msg, span, hint, af.source_line(span)))

    # -- AGENT, INITIAL ------------------------------------------------------------------------
    agent_decl = None
    for st in af.statements:
        if isinstance(st, AgentDecl):
            if agent_decl is not None:
                err("G102", f"AGENT declared twice (first as '{agent_decl.name}' on line {agent_decl.span.line})",
                    st.span)
            else:
                agent_decl = st
                g.name = st.name.text
        elif isinstance(st, Initial):
            if g.initial is not None:
                err("G102", f"INITIAL given twice (first '{g.initial}' on line {g.initial_span.line})", st.span)
            else:
                g.initial, g.initial_span = st.name.text, st.name.span

    # -- USE: load skills ----------------------------------------------------------------------
    for name, obj in (skills or {}).items():
        g.loaded[name] = _loaded_from_object(name, obj, None, None)
    for st in af.statements:
        if isinstance(st, Use):
            for item in st.items:
                found, item_diags = _use(item, base)
                diags.extend(item_diags)
                for ls in found:
                    prev = g.loaded.get(ls.name)
                    if prev is not None:
                        if _same_file(prev.file, ls.file):
                            continue
                        where = prev.file or "memory"
                        err("G102", f"skill '{ls.name}' is defined twice: in {where} and in {ls.file}",
                            item.span, "USE each skill once; give a second parameter set with "
                            "SKILL name = template WITH \"params.toml\"")
                        continue
                    g.loaded[ls.name] = ls

    # -- one robot for every skill -------------------------------------------------------------
    robots: dict[tuple[str, int], LoadedSkill] = {}
    for ls in g.loaded.values():
        c = ls.compiled
        if c is not None:
            robots.setdefault((c.robot, c.robot_type), ls)
    if len(robots) > 1:
        (first, a), *rest = robots.items()
        for (robot, rtype), ls in rest:
            err("G107", f"skill '{ls.name}' is for {robot} type {rtype}, but '{a.name}' is for "
                f"{first[0]} type {first[1]}: one agent, one robot", ls.use_span,
                "give every skill file the same ROBOT line")

    # -- names mentioned, in order --------------------------------------------------------------
    first_span: dict[str, Span] = {}
    mentions: list[tuple[str, Span]] = []
    for st in af.statements:
        names = []
        if isinstance(st, Initial):
            names = [st.name]
        elif isinstance(st, Alias):
            names = [st.name] + ([st.template] if st.template else [])
        elif isinstance(st, EdgeStmt):
            names = [st.src, *st.targets]
        elif isinstance(st, Require):
            names = [st.skill, *st.allowed]
        for n in names:
            first_span.setdefault(n.text, n.span)
            mentions.append((n.text, n.span))

    # -- aliases (SKILL x = t WITH "p") ----------------------------------------------------------
    aliases: dict[str, Alias] = {}
    for st in af.statements:
        if not isinstance(st, Alias):
            continue
        nm = st.name.text
        if nm in aliases:
            err("G102", f"skill '{nm}' is defined twice (first on line {aliases[nm].span.line})", st.name.span)
            continue
        if st.template is not None and st.template.text != nm and nm in g.loaded:
            where = g.loaded[nm].file or "memory"
            err("G102", f"'{nm}' is already a skill (from {where}); an alias needs a new name", st.name.span,
                f"to give '{nm}' its own parameters write: SKILL {nm} WITH \"params.toml\"")
            continue
        aliases[nm] = st

    def resolve_template(nm: str, seen=()) -> str | None:
        if nm in aliases and aliases[nm].template is not None and aliases[nm].template.text != nm:
            t = aliases[nm].template.text
            if t in seen:
                return None
            return resolve_template(t, seen + (nm,))
        return nm if nm in g.loaded else None

    # -- nodes -----------------------------------------------------------------------------------
    known = list(g.loaded) + list(aliases)
    for nm, span in mentions:
        if nm in g.nodes:
            continue
        template = resolve_template(nm)
        alias = aliases.get(nm)
        node = SkillNode(name=nm, template=template or nm, loaded=g.loaded.get(template) if template else None,
                         alias_span=alias.span if alias else None, first_span=first_span.get(nm))
        g.nodes[nm] = node
    unknown_at: dict[str, list[Span]] = {}
    for nm, span in mentions:
        if g.nodes[nm].loaded is None:
            alias = aliases.get(nm)
            if alias is not None and alias.template is not None:
                continue      # reported at its template's name
            unknown_at.setdefault(nm, []).append(span)
    for nm, spans in unknown_at.items():
        hint = did_you_mean(nm, known)
        if hint is None:
            try:
                in_library = nm in library_skills()
            except Exception:  # noqa: BLE001 - a broken library must not break this agent's check
                in_library = False
            if in_library:
                hint = f"'{nm}' is a library skill: add it to a USE line (USE {nm})"
        if not g.loaded:
            hint = hint or "no skills are loaded: add a USE line (USE \"skills/*.skill\" or USE Stand, Kick_L)"
        more = sorted({s.line for s in spans[1:]} - {spans[0].line})
        also = f" (also on line{'s' if len(more) > 1 else ''} {', '.join(map(str, more))})" if more else ""
        err("G101", f"unknown skill '{nm}'{also}", spans[0], hint)

    # -- parameter files and compiled skills ----------------------------------------------------
    for nm, node in g.nodes.items():
        alias = aliases.get(nm)
        if node.loaded is None:
            continue
        if alias is not None and alias.params is not None:
            node.params_file = Path(os.path.normpath(base / alias.params))
            values, pdiags = _read_params(node.params_file, alias.params_span, af)
            diags.extend(pdiags)
            node.params = values
            tmpl = node.loaded.template
            if tmpl is not None and values:
                unknown = sorted(k for k in values if k not in tmpl.params)
                if unknown:
                    warn("G105", f"{alias.params} sets {', '.join('$' + k for k in unknown)}, which "
                         f"'{node.template}' does not have", alias.params_span,
                         did_you_mean(unknown[0], tmpl.params.names))
        elif alias is not None and alias.template is not None:
            # SKILL x = t without WITH: t's parameter values (t may be another alias)
            src = g.nodes.get(alias.template.text)
            if src is not None:
                node.params = dict(src.params)
        node.compiled = _compile(node, af, diags)

    # -- edges and rules ---------------------------------------------------------------------------
    for st in af.statements:
        if isinstance(st, EdgeStmt):
            for t in st.targets:
                pairs = [(st.src.text, t.text)] + ([(t.text, st.src.text)] if st.both else [])
                for a, b in pairs:
                    if (a, b) in g.edges:
                        prev = g.edges[(a, b)]
                        warn("G103", f"transition {a} -> {b} is listed twice (first on line {prev.line})", t.span)
                        continue
                    g.edges[(a, b)] = Edge(a, b, st.anytime, t.span, st.span.line)
        elif isinstance(st, Require):
            g.rules.append(st)
    if g.initial is None and g.nodes:
        first = next(iter(af.statements), None)
        diags.append(error("G104", "the agent has no INITIAL skill",
                           Span(path, first.span.line if first else 1, 1), "add a line such as: INITIAL Stand",
                           af.source_line(Span(path, first.span.line, 1)) if first else None))
    return g


# ---------------------------------------------------------------------------------------------
# skills

def _same_file(a: str | None, b: str | None) -> bool:
    if a is None or b is None:
        return a is b
    try:
        return Path(a).resolve() == Path(b).resolve()
    except OSError:
        return a == b


def _loaded_from_object(name, obj, file, span) -> LoadedSkill:
    from ..skill import CompiledSkill
    if isinstance(obj, CompiledSkill):
        return LoadedSkill(name, None, obj, file, span)
    compiled = None
    try:
        compiled = obj.compile()
    except Exception:  # noqa: BLE001 - reported by the skill's own lint; the graph still loads
        compiled = None
    mirror = getattr(getattr(obj, "mirror_of", None), "name", None)
    return LoadedSkill(name, obj, compiled, file, span, mirror)


def _front_end():
    try:
        from ..lang import load_file
    except ImportError:  # the skill language front end is not installed in this build
        return None
    return load_file


def _load_skill_file(path: Path):
    """(name -> LoadedSkill, error diagnostics) for one skill file."""
    load_file = _front_end()
    if load_file is None:
        return {}, [error("G009", f"cannot load {path}: the skill language front end (skilldsl.lang) is missing")]
    mod = load_file(str(path))
    errs = [d for d in mod.diagnostics if d.is_error]
    out = {}
    for name, tmpl in mod.skills.items():
        out[name] = _loaded_from_object(name, tmpl, str(path), None)
    return out, errs


@lru_cache(maxsize=8)
def _library_index(root: str) -> dict[str, tuple[str, LoadedSkill]]:
    index: dict[str, tuple[str, LoadedSkill]] = {}
    for f in sorted(Path(root).glob("*.skill")):
        skills, _ = _load_skill_file(f)
        for name, ls in skills.items():
            index.setdefault(name, (str(f), ls))
    return index


def library_skills() -> dict[str, str]:
    """Skill names of the standard library (library/skills/) -> the file defining each."""
    from ..resources import library_path
    return {n: f for n, (f, _) in _library_index(str(library_path("skills"))).items()}


def _use(item, base: Path):
    from dataclasses import replace
    diags = []
    if item.kind == "name":
        from ..resources import library_path
        index = _library_index(str(library_path("skills")))
        if item.value not in index:
            return [], [error("G003", f"no library skill named '{item.value}'", item.span,
                              did_you_mean(item.value, index) or
                              (f"library skills: {', '.join(sorted(index))}" if index else
                               "the skill library (library/skills/) is empty"))]
        f, ls = index[item.value]
        return [replace(ls, use_span=item.span)], []
    pattern = os.path.normpath(base / item.value)
    files = sorted(Path(p) for p in _glob.glob(pattern, recursive=True))
    files = [f for f in files if f.is_file()]
    if not files:
        return [], [error("G003", f"USE \"{item.value}\" matches no files (looked in {base})", item.span,
                          "paths are relative to the agent file")]
    found = []
    for f in files:
        skills, errs = _load_skill_file(f)
        diags.extend(errs)
        if errs:
            diags.append(error("G008", f"skill file {f} has errors (above); the agent uses it", item.span))
        found.extend(replace(ls, use_span=item.span) for ls in skills.values())
    return found, diags


def _read_params(path: Path, span: Span | None, af):
    if not path.is_file():
        return {}, [error("G004", f"parameter file {path} does not exist", span,
                          "paths are relative to the agent file", af.source_line(span))]
    try:
        from ..lang.paramfile import read_params
    except ImportError:
        return {}, [error("G009", "cannot read parameter files: skilldsl.lang.paramfile is missing", span)]
    values, diags = read_params(str(path))
    return {k.lstrip("$"): float(v) for k, v in (values or {}).items()}, list(diags)


def _compile(node: SkillNode, af, diags):
    tmpl = node.loaded.template if node.loaded else None
    if tmpl is None:
        return node.loaded.compiled if node.loaded else None
    if not node.params and not node.is_alias:
        return node.loaded.compiled
    try:
        c = tmpl.compile(node.params or None)
    except Exception as exc:  # noqa: BLE001 - a bad value in a parameter file: report, keep going
        span = node.alias_span
        diags.append(error("G106", f"cannot compile '{node.name}' with its parameters: {exc}", span,
                           None, af.source_line(span)))
        return None
    from dataclasses import replace
    return replace(c, name=node.name)
