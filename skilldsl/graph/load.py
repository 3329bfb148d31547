"""Agent file -> AgentGraph: read the text, load the skills it USEs, resolve aliases and their
parameter files, collect the edges and rules. Problems are returned as diagnostics (G0xx, G1xx
for names), never raised. The graph checks proper live in checks.py."""

from __future__ import annotations

import fnmatch
import os
import re
from collections.abc import Iterable, Mapping
from functools import lru_cache
from pathlib import Path

from ..diagnostics import did_you_mean, error, warning
from ..files import read_source
from ..span import Span
from .model import AgentGraph, BehaviourRef, Edge, FallRule, LoadedSkill, SkillNode
from .ast import AgentDecl, Alias, BehaviourStmt, EdgeStmt, FallStmt, Initial, Require, Use
from .parser import parse_agent_text


MAX_GLOB_ENTRIES = 10_000     # files and folders one USE glob may visit
MAX_USE_FILES = 500           # skill files one USE item may load
SKILL_SUFFIXES = (".skill",)
PARAM_SUFFIXES = (".toml", ".txt", ".params", ".param")


def load_agent(path: str | Path, *, skills: Mapping[str, object] | None = None,
               allow: Iterable[str | Path] = ()) -> AgentGraph:
    """Read and resolve an agent file. `skills` (name -> SkillTemplate or CompiledSkill) adds
    skills as if USEd, for callers that have them in memory. USE and WITH paths must lie in the
    agent's folder (or below it) or the library; `allow` names more folders they may read."""
    p = Path(path)
    try:
        text = read_source(p)
    except (OSError, UnicodeDecodeError) as exc:
        g = AgentGraph(name=p.stem, path=str(path), file=parse_agent_text("", str(path)))
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        g.diagnostics.append(error("G002", f"cannot read agent file {path}: {reason}"))
        return g
    return load_agent_text(text, str(path), base_dir=p.parent, skills=skills, allow=allow)


def load_agent_text(text: str, path: str = "<agent>", *, base_dir: str | Path | None = None,
                    skills: Mapping[str, object] | None = None, allow: Iterable[str | Path] = ()) -> AgentGraph:
    af = parse_agent_text(text, path)
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    roots = _roots(base, allow)
    g = AgentGraph(name=Path(path).stem if not path.startswith("<") else "agent", path=path, file=af,
                   allow=tuple(allow))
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
        elif isinstance(st, BehaviourStmt):
            if g.behaviour is not None:
                err("G102", f"BEHAVIOUR given twice (first '{g.behaviour.name}' on line {g.behaviour.span.line})",
                    st.span, "an agent has one behaviour")
                continue
            path = None
            if st.path is not None:
                path = Path(os.path.normpath(base / st.path))
                diags.extend(_check_behaviour_file(path, st.path, st.path_span, af, roots))
            g.behaviour = BehaviourRef(st.name.text, path, st.span, st.path_span)

    # -- USE: load skills ----------------------------------------------------------------------
    for name, obj in (skills or {}).items():
        g.loaded[name] = _loaded_from_object(name, obj, None, None)
    for st in af.statements:
        if isinstance(st, Use):
            for item in st.items:
                found, item_diags = _use(item, base, roots, af)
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
    fall_stmts: list[FallStmt] = []
    alias_names = {st.name.text for st in af.statements if isinstance(st, Alias)}
    fall_seen: set[str] = set()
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
        elif isinstance(st, FallStmt):
            fall_stmts.append(st)
            # a get-up is a node of the agent; an unknown one is reported below (G190), not as
            # G101, and so is a direction given twice (G191)
            if st.direction not in fall_seen and (st.skill.text in g.loaded or st.skill.text in alias_names):
                names = [st.skill]
            fall_seen.add(st.direction)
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
    in_cycle: set[str] = set()
    for nm, st in aliases.items():     # SKILL A = B, SKILL B = A: no template at all
        chain, cur = [nm], nm
        while cur in aliases and aliases[cur].template is not None and aliases[cur].template.text != cur:
            cur = aliases[cur].template.text
            if cur in chain:
                cycle = chain[chain.index(cur):]
                if not in_cycle & set(cycle):
                    first = min(cycle, key=lambda n: aliases[n].span.line)
                    err("G108", f"alias cycle: {' -> '.join(cycle[cycle.index(first):] + cycle[:cycle.index(first)] + [first])}",
                        aliases[first].template.span, "one alias of the cycle must name a loaded skill")
                in_cycle.update(cycle)
                break
            chain.append(cur)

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
        hint = _unknown_hint(nm, known)
        if not g.loaded:
            hint = hint or "no skills are loaded: add a USE line (USE \"skills/*.skill\" or USE Stand, Kick_L)"
        more = sorted({s.line for s in spans[1:]} - {spans[0].line})
        also = f" (also on line{'s' if len(more) > 1 else ''} {', '.join(map(str, more))})" if more else ""
        err("G101", f"unknown skill '{nm}'{also}", spans[0], hint)

    # -- fall rules (ON FALL FRONT -> GetUp_Front) ------------------------------------------------
    for st in fall_stmts:
        nm = st.skill.text
        prev = g.fall_rules.get(st.direction)
        if prev is not None:
            err("G191", f"ON FALL {st.direction.upper()} is given twice (first -> {prev.skill} on line "
                f"{prev.span.line})", st.direction_span, "one get-up per fall direction")
            continue
        node = g.nodes.get(nm)
        if node is None or (node.loaded is None and nm not in aliases):
            hint = _unknown_hint(nm, known)
            err("G190", f"fall rule names an unknown skill '{nm}'", st.skill.span,
                hint or "a get-up must be a skill of the agent: USE it (USE GetUp_Front, GetUp_Back)")
        g.fall_rules[st.direction] = FallRule(st.direction, nm, st.span, st.skill.span)

    # -- parameter files and compiled skills ----------------------------------------------------
    for nm, node in g.nodes.items():
        alias = aliases.get(nm)
        if node.loaded is None:
            continue
        if alias is not None and alias.params is not None:
            node.params_file = Path(os.path.normpath(base / alias.params))
            values, pdiags = _read_params(node.params_file, alias.params_span, af, roots)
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
    first = next(iter(af.statements), None)
    at = Span(str(path), first.span.line if first else 1, 1)
    if not g.nodes and not g.loaded and not any(d.code == "G002" for d in diags):
        diags.append(error("G109", "the agent has no skills", at,
                           "an agent is USE lines, an INITIAL skill and its transitions (docs/agents.md)",
                           af.source_line(at) if first else None))
    if g.initial is None:
        diags.append(error("G104", "the agent has no INITIAL skill", at, "add a line such as: INITIAL Stand",
                           af.source_line(at) if first else None))
    return g


# ---------------------------------------------------------------------------------------------
# skills

def _unknown_hint(name: str, known) -> str | None:
    """"did you mean ..." for a name close to a known skill, else "add it to a USE line" for a
    library skill the agent did not USE, else None."""
    hint = did_you_mean(name, known)
    if hint is None:
        try:
            in_library = name in library_skill_files()
        except Exception:  # noqa: BLE001 - a broken library must not break this agent's check
            in_library = False
        if in_library:
            hint = f"'{name}' is a library skill: add it to a USE line (USE {name})"
    return hint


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


def _load_skill_file(path: Path):
    """(name -> LoadedSkill, error diagnostics) for one skill file."""
    from ..lang import load_file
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


def library_skill_files() -> dict[str, str]:
    """Skill names of the standard library (library/skills/) -> the file defining each."""
    from ..resources import library_path
    return {n: f for n, (f, _) in _library_index(str(library_path("skills"))).items()}


def _roots(base: Path, allow: Iterable[str | Path]) -> tuple[str, ...]:
    from ..resources import library_path
    return tuple(os.path.realpath(r) for r in (base, library_path(), *allow))


def _inside(path: str | Path, roots: Iterable[str]) -> bool:
    """True where `path`, links resolved, lies in one of the folders `roots` (or below)."""
    real = os.path.realpath(path)
    return any(real == r or real.startswith(r.rstrip(os.sep) + os.sep) for r in roots)


class _GlobTooLarge(Exception):
    pass


_MAGIC = re.compile(r"[*?\[]")


def _glob_match(pat: tuple[str, ...], path: tuple[str, ...]) -> bool:
    """Does `path` (folder names, then the file's) match `pat`, glob components where '**' stands
    for any number of folders? Component by component with fnmatch, no recursion."""
    def closure(states):
        out, todo = set(states), list(states)
        while todo:
            i = todo.pop()
            if i < len(pat) and pat[i] == "**" and i + 1 not in out:
                out.add(i + 1)
                todo.append(i + 1)
        return out
    states = {0}
    for comp in path:
        nxt = set()
        for i in closure(states):
            if i < len(pat):
                if pat[i] == "**":
                    nxt.add(i)
                elif fnmatch.fnmatchcase(comp, pat[i]):
                    nxt.add(i + 1)
        if not nxt:
            return False
        states = nxt
    return len(pat) in closure(states)


def bounded_glob(pattern: str, limit: int | None = None) -> list[Path]:
    """glob.glob(pattern, recursive=True) without following symlinked folders (no loops, no
    walks out of the tree through a link) and visiting at most `limit` entries (_GlobTooLarge)."""
    limit = MAX_GLOB_ENTRIES if limit is None else limit
    parts = Path(pattern).parts
    fixed = 0
    while fixed < len(parts) and not _MAGIC.search(parts[fixed]):
        fixed += 1
    if fixed == len(parts):
        return [Path(pattern)] if os.path.lexists(pattern) else []
    top = os.path.join(*parts[:fixed]) if fixed else "."
    rest = tuple(parts[fixed:])
    hidden = any(part.startswith(".") for part in rest)     # as glob: '*' does not match '.name'
    found, seen = [], 0
    for d, dirs, files in os.walk(top, followlinks=False):
        seen += len(dirs) + len(files)
        if seen > limit:
            raise _GlobTooLarge(top)
        dirs[:] = sorted(x for x in dirs if hidden or not x.startswith("."))
        rel = os.path.relpath(d, top)
        folders = () if rel == "." else tuple(Path(rel).parts)
        for name in sorted(files):
            if (hidden or not name.startswith(".")) and _glob_match(rest, folders + (name,)):
                found.append(Path(d, name))
    return found


def _use(item, base: Path, roots=None, af=None):
    from dataclasses import replace
    roots = roots if roots is not None else _roots(base, ())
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
    src = af.source_line(item.span) if af is not None else None
    pattern = os.path.normpath(base / item.value)
    top = Path(pattern).parts
    fixed = next((i for i, part in enumerate(top) if _MAGIC.search(part)), len(top))
    if not _inside(os.path.join(*top[:fixed]) if fixed else ".", roots) and not (
            fixed == len(top) and _inside(pattern, roots)):
        return [], [error("G005", f"USE \"{item.value}\" leaves the agent's folder", item.span,
                          "USE and WITH paths stay in the agent's folder (or below it) and the library; "
                          "pass --allow-path DIR to read another folder", src)]
    try:
        matched = bounded_glob(pattern)
    except _GlobTooLarge:
        return [], [error("G007", f"USE \"{item.value}\" visits more than {MAX_GLOB_ENTRIES} files and folders",
                          item.span, "name a smaller folder", src)]
    files = []
    for f in matched:
        if not _inside(f, roots):
            diags.append(error("G005", f"USE \"{item.value}\": {f} links out of the agent's folder", item.span,
                               "pass --allow-path DIR to read another folder", src))
        elif f.is_file() and f.suffix not in SKILL_SUFFIXES:
            diags.append(error("G006", f"USE \"{item.value}\": {f.name} is not a skill file (.skill)", item.span,
                               "USE loads .skill files (globs such as \"skills/*.skill\") and library skills by name",
                               src))
        elif f.is_file():
            files.append(f)
    if diags:
        return [], diags[:5]
    if len(files) > MAX_USE_FILES:
        return [], [error("G007", f"USE \"{item.value}\" matches {len(files)} skill files, more than "
                                  f"{MAX_USE_FILES}", item.span, "name a smaller folder", src)]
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


def _read_params(path: Path, span: Span | None, af, roots=None):
    value = str(path)
    if roots is not None and not _inside(path, roots):
        return {}, [error("G005", f"WITH \"{value}\" leaves the agent's folder", span,
                          "USE and WITH paths stay in the agent's folder (or below it) and the library; "
                          "pass --allow-path DIR to read another folder", af.source_line(span))]
    if path.suffix.lower() not in PARAM_SUFFIXES:
        return {}, [error("G006", f"WITH \"{path.name}\" is not a parameter file ({', '.join(PARAM_SUFFIXES)})",
                          span, "WITH names a TOML or UT tab-form parameter file", af.source_line(span))]
    if not path.is_file():
        return {}, [error("G004", f"parameter file {path} does not exist", span,
                          "paths are relative to the agent file", af.source_line(span))]
    from ..lang.paramfile import read_params
    values, diags = read_params(str(path))
    return {k.lstrip("$"): float(v) for k, v in (values or {}).items()}, list(diags)


def _check_behaviour_file(path: Path, written: str, span: Span | None, af, roots) -> list:
    """A BEHAVIOUR's file: confined as a WITH file (G005) and must exist (G004); not read here
    (skilldsl.behaviours reads it)."""
    if not _inside(path, roots):
        return [error("G005", f"BEHAVIOUR file \"{written}\" leaves the agent's folder", span,
                      "USE and WITH paths stay in the agent's folder (or below it) and the library; "
                      "pass --allow-path DIR to read another folder", af.source_line(span))]
    if not path.is_file():
        return [error("G004", f"behaviour file {path} does not exist", span,
                      "paths are relative to the agent file", af.source_line(span))]
    return []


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
