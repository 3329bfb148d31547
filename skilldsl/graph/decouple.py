"""Decoupling (the paper, Section 4): give a skill a twin that runs the same template with its
own parameters, entered from and left to the original only.

    skilldsl decouple A1.agent WalkFront_S --fast WalkFront_F -o A2.agent

adds to the agent, as text (comments and layout of the rest are kept):

    SKILL WalkFront_F = WalkFront_S WITH "walk_front_f.toml"   # after the last SKILL line
    WalkFront_S -> ..., WalkFront_F                             # appended to WalkFront_S's first '->' line
    WalkFront_F -> WalkFront_S, WalkFront_F                     # the line after it
    REQUIRE WalkFront_F ONLY_VIA WalkFront_S                    # after the last REQUIRE line

and writes walk_front_f.toml: a copy of WalkFront_S's current values (its template's defaults
overridden by its own parameter file, if it has one). Every other line (ON FALL rules, the
BEHAVIOUR line, comments) is kept as it is; the new skill falls to the same get-ups as any other.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..diagnostics import Diagnostic, did_you_mean, error, has_errors
from .model import AgentGraph
from .ast import AgentDecl, Alias, BehaviourStmt, EdgeStmt, Initial, Require, Use

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_KEYWORDS = {"AGENT", "USE", "INITIAL", "SKILL", "WITH", "REQUIRE", "FROM", "ONLY_VIA", "ANYTIME", "AT_END",
             "ON", "FALL", "BEHAVIOUR", "BEHAVIOR"}


def _check_agent_file_name(out: Path) -> None:
    if out.suffix.lower() != ".agent" or not _NAME.match(out.stem):
        raise ValueError(f"{out}: the new agent's file must be NAME.agent with NAME a valid agent name")


def behaviour_file_for(out_agent: str | Path) -> Path:
    """Where with_behaviour writes a new agent's behaviour file by default: behaviour_NAME.toml
    beside it."""
    out = Path(out_agent)
    return out.parent / f"behaviour_{out.stem.lower()}.toml"


def skill_stage_agent(out_agent: str | Path) -> Path:
    """The intermediate agent of a skill optimised with thresholds (NAME_skill.agent beside the
    new agent): its skill's file is written first, then the behaviour's from it."""
    out = Path(out_agent)
    return out.with_name(f"{out.stem}_skill.agent")


def params_file_name(name: str) -> str:
    """WalkFront_F -> walk_front_f.toml"""
    snake = re.sub(r"(?<=[a-z0-9])([A-Z])", r"_\1", name).lower()
    return re.sub(r"_+", "_", snake).strip("_") + ".toml"


@dataclass
class Decoupled:
    text: str | None                       # the rewritten agent file (None on errors)
    values: dict[str, float] = field(default_factory=dict)   # the fast skill's parameter values
    params_with: str = ""                  # the path written after WITH
    diagnostics: list[Diagnostic] = field(default_factory=list)
    carried: list = field(default_factory=list)    # (path, text): copies written beside the new agent

    @property
    def ok(self) -> bool:
        return self.text is not None and not has_errors(self.diagnostics)

    def __post_init__(self):
        if has_errors(self.diagnostics):
            self.text = None


def decouple_text(agent: AgentGraph, skill: str, fast: str, params_with: str | None = None,
                  rebase: tuple[Path, Path] | None = None, carry: tuple = ()) -> Decoupled:
    """The rewritten text of `agent` with `fast` decoupled from `skill` (nothing written).
    `rebase` (from_dir, to_dir): the new file lives elsewhere, so relative paths in USE and WITH
    strings are rewritten to point at the same files from to_dir. With `carry` (the paths the
    caller writes besides: the new agent and its parameter file), a file the rebased path would
    reach outside to_dir and the library is carried instead, as `optimize --out-agent` does
    (_carry_edits): the text names the copy, and `carried` holds the copies to write."""
    af = agent.file
    params_with = params_with or params_file_name(fast)
    syntax = [d for d in agent.diagnostics if d.code in ("G001", "G002")]
    if syntax:
        return Decoupled(None, diagnostics=syntax + [error("G180", f"cannot decouple: {agent.path} does not parse")])
    diags = []
    node = agent.nodes.get(skill)
    if node is None or node.loaded is None:
        diags.append(error("G101", f"unknown skill '{skill}' in agent {agent.name}", None,
                           did_you_mean(skill, agent.nodes) or f"skills: {', '.join(agent.nodes)}"))
    if not _NAME.match(fast) or fast.upper() in _KEYWORDS:
        diags.append(error("G180", f"'{fast}' is not a skill name (letters, digits and _; not a keyword)"))
    elif fast in agent.nodes or fast in agent.loaded:
        n = agent.nodes.get(fast)
        diags.append(error("G102", f"'{fast}' is already a skill of agent {agent.name}", n.span if n else None,
                           None, af.source_line(n.span) if n else None))
    if diags:
        return Decoupled(None, diagnostics=diags)
    tmpl = node.loaded.template
    if tmpl is None:
        return Decoupled(None, diagnostics=[error("G180", f"'{skill}' has no template to copy (only compiled numbers)")])
    values = dict(zip(tmpl.params.names, (float(v) for v in tmpl.params.vector(node.params))))

    nl = "\r\n" if "\r\n" in af.text else "\n"
    lines = af.text.splitlines()
    stmts = af.statements
    inline: dict[int, list[tuple[int, int, str]]] = {}   # line -> [(start, end) 0-based columns replaced by text]
    inserts: list[tuple[int, str]] = []               # (after line, 0 = at the top; text)

    def last_line(types) -> int:
        return max((s.span.line for s in stmts if isinstance(s, types)), default=0)

    after = last_line(Alias) or last_line(Initial) or last_line(Use) or last_line(AgentDecl)
    inserts.append((after, f'SKILL {fast} = {node.template} WITH "{params_with}"'))
    home = next((s for s in stmts if isinstance(s, EdgeStmt) and s.src.text == skill and not s.both
                 and not s.anytime), None)
    if home is not None:
        last = home.targets[-1].span
        inline.setdefault(home.span.line, []).append((last.end_column - 1, last.end_column - 1, f", {fast}"))
        inserts.append((home.span.line, f"{fast} -> {skill}, {fast}"))
    else:
        where = max((s.span.line for s in stmts if isinstance(s, EdgeStmt)), default=len(lines))
        inserts.append((where, f"{skill} -> {fast}"))
        inserts.append((where, f"{fast} -> {skill}, {fast}"))
    rule_line = last_line(Require)
    rule = f"REQUIRE {fast} ONLY_VIA {skill}"
    if rule_line:
        inserts.append((rule_line, rule))
    else:
        inserts.append((len(lines), ""))
        inserts.append((len(lines), rule))

    base_inline = {ln: list(edits) for ln, edits in inline.items()}
    _rebase_edits(stmts, rebase, inline)
    new_text = _apply(lines, inline, inserts, nl)
    errors = _new_errors(agent, new_text, params_with, rebase)    # checked as rebased: the copies do not exist yet
    carried = []
    if carry and rebase is not None and not has_errors(errors):
        try:
            carried = _carry_edits(stmts, Path(rebase[0]), Path(rebase[1]), base_inline, taken=carry)
        except ValueError as exc:
            return Decoupled(None, diagnostics=[error("G184", f"{exc}; nothing written")])
        new_text = _apply(lines, base_inline, inserts, nl)
    return Decoupled(new_text, values, params_with, errors, carried)


def _path_strings(stmts) -> list[tuple[str, object, bool]]:
    """The agent file's relative-path strings: (value, span, is a USE path) of its USE paths,
    WITH parameter files and BEHAVIOUR file."""
    out = [(it.value, it.span, True) for st in stmts if isinstance(st, Use) for it in st.items if it.kind == "path"]
    out += [(st.params, st.params_span, False) for st in stmts if isinstance(st, Alias) and st.params is not None]
    out += [(st.path, st.path_span, False) for st in stmts if isinstance(st, BehaviourStmt) and st.path is not None]
    return out


def _rebase_edits(stmts, rebase, inline, skip=()) -> None:
    """Edits that make the relative paths of USE, WITH and BEHAVIOUR strings point at the same
    files from rebase[1] as they did from rebase[0] (spans in `skip` are left to the caller)."""
    if rebase is None or Path(rebase[0]).resolve() == Path(rebase[1]).resolve():
        return
    for value, span, _ in _path_strings(stmts):
        if Path(value).is_absolute() or span in skip:
            continue
        new = os.path.relpath(Path(rebase[0]).resolve() / value, Path(rebase[1]).resolve()).replace(os.sep, "/")
        inline.setdefault(span.line, []).append((span.column - 1, span.end_column - 1, f'"{new}"'))


def _carry_edits(stmts, src_dir: Path, out_dir: Path, inline, skip=(), taken=(),
                 freeze: bool = False) -> list[tuple[Path, str]]:
    """Rebase the agent's relative USE, WITH and BEHAVIOUR paths from src_dir to out_dir, as
    _rebase_edits does, except that a file the rebased path would reach outside out_dir (and
    outside the library) is copied beside the new agent and named by its file name: score and
    optimize read only the agent's folder and the library (G005), so the new agent must carry
    what it reads to be ready for the next step. With `freeze`, a WITH or BEHAVIOUR file in the
    library is copied too (USE paths are still rebased): the new agent's folder then holds every
    value it runs with, can be moved, and does not change when the library does. Returns the
    copies to write, (path, text). Raises ValueError for a USE glob that would leave out_dir,
    or two such files of one name."""
    from .load import _MAGIC, _inside, _roots
    if Path(src_dir).resolve() == Path(out_dir).resolve():
        return []
    roots = _roots(Path(out_dir), ())        # what the loader lets the new agent read (G005)
    own = (os.path.realpath(out_dir),)
    copies: dict[str, tuple[Path, Path]] = {}
    names = {Path(t).name for t in taken}
    for value, span, is_use in _path_strings(stmts):
        if Path(value).is_absolute() or span in skip:
            continue
        target = Path(src_dir) / value
        if _inside(target, own if freeze and not is_use else roots):
            new = os.path.relpath(target.resolve(), Path(out_dir).resolve()).replace(os.sep, "/")
        else:
            if is_use and _MAGIC.search(value):
                raise ValueError(f'USE "{value}" is a glob outside {out_dir}: the new agent could not read '
                                 "it there (G005); copy those skill files beside it first, or write it in "
                                 f"{src_dir}")
            name = target.name
            seen = copies.get(name)
            if (seen is not None and seen[0].resolve() != target.resolve()) or (seen is None and name in names):
                raise ValueError(f"two files the new agent reads are named {name} ({value} and another): "
                                 f"it cannot carry both into {out_dir}; write it in {src_dir}")
            copies[name] = (target, Path(out_dir) / name)
            new = name
        inline.setdefault(span.line, []).append((span.column - 1, span.end_column - 1, f'"{new}"'))
    out = []
    for target, dest in copies.values():
        try:
            text = target.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ValueError(f"cannot carry {target} beside the new agent: {exc}") from None
        if dest.exists():
            try:
                same = dest.read_text(encoding="utf-8") == text
            except (OSError, UnicodeDecodeError):
                same = False
            if not same:
                raise ValueError(f"{dest} exists and differs from {target}, which the new agent reads: "
                                 "refusing to overwrite it; write the new agent in another folder")
        out.append((dest, text))
    return out


def _apply(lines, inline, inserts, nl) -> str:
    lines = list(lines)
    for ln, edits in inline.items():
        line = lines[ln - 1]
        for start, end, text in sorted(edits, reverse=True):
            line = line[:start] + text + line[end:]
        lines[ln - 1] = line
    # apply from the bottom up; inserts after the same line keep their order
    for i, (ln, text) in sorted(enumerate(inserts), key=lambda t: (-t[1][0], -t[0])):
        lines.insert(ln, text)
    return nl.join(lines) + nl


def agent_inputs(agent: AgentGraph) -> list[Path]:
    """Every file the loaded agent reads: the agent file, its skill files, its nodes' parameter
    files and its behaviour file (what a derived agent must never be written onto)."""
    files = [Path(agent.path)] + [Path(ls.file) for ls in agent.loaded.values() if ls.file]
    files += [Path(n.params_file) for n in agent.nodes.values() if n.params_file is not None]
    if agent.behaviour is not None and agent.behaviour.path is not None:
        files.append(Path(agent.behaviour.path))
    return files


def with_params(agent_path: str | Path, node: str, values, out_agent: str | Path, *,
                params: str | Path | None = None, note: str = "", allow=(),
                comment: str | None = None, freeze: bool = False) -> tuple[Path, Path]:
    """Write a copy of the agent as `out_agent` (AGENT named after its file) in which skill
    `node` runs `values` from its own parameter file (`params`, default beside out_agent:
    walk_front_s.toml for WalkFront_S): the optimiser's answer, ready for the next step of the
    progression. Every other line is kept; relative paths are rebased (with `freeze`, the
    parameter and behaviour files it reads in the library are copied beside it: _carry_edits).
    All files or none; never onto a file the agent reads. `comment` replaces the agent's leading
    comment block.
    Returns (agent file, parameter file); raises ValueError (with what is wrong) or OSError."""
    from ..files import write_all
    from ..lang.paramfile import format_toml
    from .load import load_agent
    src = Path(agent_path)
    agent = load_agent(src, allow=allow)
    n = agent.nodes.get(node)
    if n is None or n.loaded is None:
        raise ValueError(f"agent {agent.name} has no skill '{node}'")
    out = Path(out_agent)
    _check_agent_file_name(out)
    ppath = Path(params) if params is not None else out.parent / params_file_name(node)
    with_path = os.path.relpath(ppath, out.parent).replace(os.sep, "/")
    af = agent.file
    nl = "\r\n" if "\r\n" in af.text else "\n"
    lines = af.text.splitlines()
    stmts = af.statements
    inline: dict = {}
    inserts: list = []
    skip = set()
    for st in stmts:
        if isinstance(st, AgentDecl):
            sp = st.name.span
            inline.setdefault(sp.line, []).append((sp.column - 1, sp.end_column - 1, out.stem))
    tied = set(agent.tied_nodes(node))        # nodes reading the same file: they take the new one too
    for st in stmts:
        if isinstance(st, Alias) and st.name.text in tied and st.params_span is not None:
            sp = st.params_span
            skip.add(sp)
            inline.setdefault(sp.line, []).append((sp.column - 1, sp.end_column - 1, f'"{with_path}"'))
    alias = next((st for st in stmts if isinstance(st, Alias) and st.name.text == node), None)
    if alias is not None and alias.params_span is not None:
        sp = alias.params_span
        skip.add(sp)
        inline.setdefault(sp.line, []).append((sp.column - 1, sp.end_column - 1, f'"{with_path}"'))
    elif alias is not None:
        end = len(lines[alias.span.line - 1].split("#", 1)[0].rstrip())
        inline.setdefault(alias.span.line, []).append((end, end, f' WITH "{with_path}"'))
    else:
        def last_line(types) -> int:
            return max((s.span.line for s in stmts if isinstance(s, types)), default=0)
        after = last_line(Alias) or last_line(Initial) or last_line(Use) or last_line(AgentDecl)
        inserts.append((after, f'SKILL {node} WITH "{with_path}"'))
    carried = _carry_edits(stmts, src.parent, out.parent, inline, skip, taken=[ppath, out], freeze=freeze)
    text = with_comment(_apply(lines, inline, inserts, nl), comment)
    inputs = agent_inputs(agent)
    header = note or f"{node}'s own values under agent {out.stem} (from agent {agent.name})"
    vals = {k: float(v) for k, v in dict(values).items()}
    write_all([(ppath, format_toml(vals, header)), *carried, (out, text)], inputs, newline="")
    return out, ppath


def frozen_copy(agent_path: str | Path, out_agent: str | Path, *, comment: str | None = None,
                reserved=()) -> list[Path]:
    """Write a copy of the agent as `out_agent` (AGENT named after its file) that holds every
    value it runs with: the parameter and behaviour files it reads, in the library or not, are
    copied beside it by file name and read from there; USE paths are rebased (_carry_edits with
    freeze). A carried file named in `reserved` (a name something else will write there) is
    refused. All files or none; never onto a file the agent reads. Returns the files written,
    the agent last; raises ValueError (with what is wrong) or OSError."""
    from ..files import write_all
    from .load import load_agent
    src = Path(agent_path)
    agent = load_agent(src)
    bad = [d for d in agent.diagnostics if d.is_error]
    if bad:
        raise ValueError(f"{src}: {bad[0].message}")
    out = Path(out_agent)
    _check_agent_file_name(out)
    if Path(os.path.realpath(src.parent)) == Path(os.path.realpath(out.parent)):
        raise ValueError(f"{out}: a frozen copy must be written in another folder than {src}'s")
    af = agent.file
    nl = "\r\n" if "\r\n" in af.text else "\n"
    inline: dict = {}
    for st in af.statements:
        if isinstance(st, AgentDecl):
            sp = st.name.span
            inline.setdefault(sp.line, []).append((sp.column - 1, sp.end_column - 1, out.stem))
    carried = _carry_edits(af.statements, src.parent, out.parent, inline, (), taken=[out], freeze=True)
    clash = sorted(d.name for d, _ in carried if d.name in set(reserved))
    if clash:
        raise ValueError(f"{src} reads {', '.join(clash)}, which would be copied into {out.parent} where "
                         f"{'it is' if len(clash) == 1 else 'they are'} written later: rename "
                         f"{'that file' if len(clash) == 1 else 'those files'} (and the agent's WITH) first")
    text = with_comment(_apply(af.text.splitlines(), inline, [], nl), comment)
    write_all([*carried, (out, text)], agent_inputs(agent), newline="")
    return [d for d, _ in carried] + [out]


def check_out_agent(agent_path: str | Path, out_agent: str | Path, *, node: str | None = None,
                    behaviour: bool = False, allow=()) -> None:
    """What with_params (`node`), with_behaviour (`behaviour`) or both (a skill with thresholds)
    would refuse once the run is over, checked before it starts: the new agent's name, a file it
    would write onto one the agent reads (its own parameter file beside the source agent, say),
    and the files it must carry. Raises ValueError or files.OutputRefused; writes nothing."""
    from ..files import check_outputs
    from .load import load_agent
    src, out = Path(agent_path), Path(out_agent)
    _check_agent_file_name(out)
    agent = load_agent(src, allow=allow)
    if node is not None and (agent.nodes.get(node) is None or agent.nodes[node].loaded is None):
        raise ValueError(f"agent {agent.name} has no skill '{node}'")
    if behaviour and (agent.behaviour is None or agent.behaviour.path is None):
        raise ValueError(f"agent {agent.name} has no BEHAVIOUR file to start from")
    outputs = [out.parent / params_file_name(node)] if node is not None else []
    if behaviour:
        outputs.append(behaviour_file_for(out))
    if node is not None and behaviour:
        outputs.append(skill_stage_agent(out))
    stmts = agent.file.statements
    mine = {node, *agent.tied_nodes(node)} if node is not None else set()
    skip = {st.params_span for st in stmts if isinstance(st, Alias) and st.name.text in mine
            and st.params_span is not None}            # the node's own file: the new one replaces it
    if behaviour:
        skip |= {st.path_span for st in stmts if isinstance(st, BehaviourStmt) and st.path_span is not None}
    carried = _carry_edits(stmts, src.parent, out.parent, {}, skip, taken=[*outputs, out])
    check_outputs([*outputs, *(p for p, _ in carried), out], agent_inputs(agent))


def _new_errors(agent: AgentGraph, new_text: str, params_with: str, rebase) -> list[Diagnostic]:
    """Errors the rewritten agent would have that the original has not (e.g. decoupling a skill
    that is itself under an ONLY_VIA rule). The new parameter file does not exist yet: not counted."""
    from .checks import check
    from .load import load_agent_text
    base = Path(rebase[1]) if rebase is not None else Path(agent.path).parent
    before = {(d.code, d.message) for d in check(agent, max_jump=None) if d.is_error}
    # rebased, the new agent reads the original's files from its own folder: allowed for this check
    allow = (*agent.allow, *([rebase[0]] if rebase is not None else []))
    after = load_agent_text(new_text, agent.path, base_dir=base, skills=None, allow=allow)
    # the new skill's WITH file: where the rewritten agent names it (its G004 is expected)
    new_file = {st.params_span for st in after.file.statements if isinstance(st, Alias) and st.params == params_with}
    out = []
    for d in check(after, max_jump=None):
        if not d.is_error or (d.code, d.message) in before:
            continue
        if d.code == "G004" and d.span in new_file:
            continue
        out.append(d)
    if out:
        out.append(error("G183", "not decoupled: the rewritten agent would have the errors above",
                         None, "fix them in the agent first, or decouple another skill"))
    return out


def decouple(agent_path: str | Path, skill: str, fast: str, *, out: str | Path | None = None,
             params: str | Path | None = None, force: bool = False, write: bool = True,
             allow=()) -> Decoupled:
    """Decouple `fast` from `skill` in the agent file: writes the parameter file (next to `out`,
    or to `params`) and, when `out` is given, the new agent file (both, or neither; never onto
    a file the agent reads, G184). Returns what it did."""
    from ..files import OutputRefused, check_outputs, write_all
    from ..lang.paramfile import format_toml
    from .load import load_agent

    src = Path(agent_path)
    agent = load_agent(src, allow=allow)
    dest_dir = Path(out).parent if out is not None else src.parent
    ppath = Path(params) if params is not None else dest_dir / params_file_name(fast)
    with_path = os.path.relpath(ppath, dest_dir).replace(os.sep, "/")
    res = decouple_text(agent, skill, fast, with_path, rebase=(src.parent, dest_dir),
                        carry=(ppath, Path(out)) if out is not None else ())
    if not res.ok or not write:
        return res
    targets = [ppath] + ([Path(out)] if out is not None else [])
    inputs = [src] + [ls.file for ls in agent.loaded.values() if ls.file] + [
        n.params_file for n in agent.nodes.values() if n.params_file is not None]
    if agent.behaviour is not None and agent.behaviour.path is not None:
        inputs.append(agent.behaviour.path)
    try:
        check_outputs(targets + [p for p, _ in res.carried], inputs)
    except OutputRefused as exc:
        res.diagnostics.append(error("G184", f"{exc}; nothing written"))
        res.text = None
        return res
    for t in targets:
        if t.exists() and not force:
            res.diagnostics.append(error("G181", f"{t} exists; not overwriting it", None, "pass --force to replace it"))
            res.text = None
            return res
    header = (f"{fast}: decoupled from {skill} of agent {agent.name} "
              f"(a copy of its current values; optimise it on its own)")
    try:
        write_all([(ppath, format_toml(res.values, header)), *res.carried]
                  + ([(out, res.text)] if out is not None else []), inputs, newline="")
    except OutputRefused as exc:
        res.diagnostics.append(error("G184", f"{exc}; nothing written"))
        res.text = None
    except OSError as exc:
        res.diagnostics.append(error("G182", f"cannot write {exc.filename or ''}: {exc.strerror}"))
        res.text = None
    return res


def with_behaviour(agent_path: str | Path, values, out_agent: str | Path, *, params: str | Path | None = None,
                   allow=(), comment: str | None = None, origin: str | None = None) -> tuple[Path, Path]:
    """Write a copy of the agent as `out_agent` whose BEHAVIOUR reads `values` (threshold ->
    number) from its own behaviour file (`params`, default beside out_agent:
    behaviour_NAME.toml), the role -> skill table copied from the agent's behaviour file.
    `origin` says in the file's header where the values come from (default: "from agent NAME").
    Both files or neither; never onto a file the agent reads. Returns (agent file, behaviour
    file); raises ValueError or OSError."""
    import tomllib

    from ..files import write_all
    from ..lang.paramfile import format_toml
    from .load import load_agent
    src = Path(agent_path)
    agent = load_agent(src, allow=allow)
    ref = agent.behaviour
    if ref is None or ref.path is None:
        raise ValueError(f"agent {agent.name} has no BEHAVIOUR file to start from")
    out = Path(out_agent)
    _check_agent_file_name(out)
    bpath = Path(params) if params is not None else behaviour_file_for(out)
    try:
        old = tomllib.loads(Path(ref.path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(f"cannot read the behaviour file {ref.path}: {exc}") from None
    roles = old.get("skills", {}) if isinstance(old.get("skills"), dict) else {}
    name = old["behaviour"] if isinstance(old.get("behaviour"), str) else str(ref.name)
    body = format_toml({k: float(v) for k, v in dict(values).items()},
                       f"{name} for agent {out.stem}: thresholds tuned under time-to-score ({origin or f'from agent {agent.name}'})")
    head, _, rest = body.partition("[params]")
    text = (head + f'behaviour = "{name}"\n\n[params]' + rest + "\n[skills]\n"
            + "".join(f'{k} = "{v}"\n' for k, v in roles.items() if isinstance(v, str)))
    from ..behaviours import parse_behaviour
    _, bdiags = parse_behaviour(text, str(bpath), list(agent.nodes))
    bad = [d for d in bdiags if d.is_error]
    if bad:
        raise ValueError(f"the behaviour's new thresholds would not load ({bad[0].code}: {bad[0].message}); "
                         "nothing written")
    with_path = os.path.relpath(bpath, out.parent).replace(os.sep, "/")
    af = agent.file
    nl = "\r\n" if "\r\n" in af.text else "\n"
    stmts = af.statements
    inline: dict = {}
    skip = set()
    for st in stmts:
        if isinstance(st, AgentDecl):
            sp = st.name.span
            inline.setdefault(sp.line, []).append((sp.column - 1, sp.end_column - 1, out.stem))
        if isinstance(st, BehaviourStmt) and st.path_span is not None:
            skip.add(st.path_span)
            sp = st.path_span
            inline.setdefault(sp.line, []).append((sp.column - 1, sp.end_column - 1, f'"{with_path}"'))
    carried = _carry_edits(stmts, src.parent, out.parent, inline, skip, taken=[bpath, out])
    agent_text = with_comment(_apply(af.text.splitlines(), inline, [], nl), comment)
    inputs = agent_inputs(agent)
    write_all([(bpath, text), *carried, (out, agent_text)], inputs, newline="")
    return out, bpath


def with_params_and_behaviour(agent_path: str | Path, node: str, own, thresholds, out_agent: str | Path, *,
                              params: str | Path | None = None, behaviour: str | Path | None = None,
                              note: str = "", origin: str | None = None,
                              comment: str | None = None) -> tuple[Path, Path, Path]:
    """A skill optimised together with some thresholds: write the node's parameter file (`own`),
    a behaviour file holding `thresholds` (every threshold's value, the roles copied) and the
    agent `out_agent` reading both. The node's file and an intermediate agent (skill_stage_agent)
    are written first, with copies of the files the agent must carry into its folder; then the
    behaviour's and the agent; the intermediate agent is removed again, with whatever it carried
    that the new agent does not read. On a failure only those copies stay. Returns (agent, node's
    parameter file, behaviour file); raises as with_params and with_behaviour do."""
    from .load import load_agent
    out = Path(out_agent)
    before = set(out.parent.iterdir()) if out.parent.is_dir() else set()
    written = list(with_params(agent_path, node, own, skill_stage_agent(out), params=params, note=note))
    try:
        agent, bpath = with_behaviour(written[0], thresholds, out, params=behaviour, origin=origin, comment=comment)
    except BaseException:
        for f in written:
            Path(f).unlink(missing_ok=True)
        raise
    Path(written[0]).unlink()
    reads = {f.resolve() for f in agent_inputs(load_agent(agent))}
    for f in set(out.parent.iterdir()) - before:
        if f.is_file() and f.resolve() not in reads:
            f.unlink()
    return agent, Path(written[1]), bpath


# ---------------------------------------------------------------------------------------------
# The progression's steps (skilldsl progression, docs/optimize.md "The progression")

def with_comment(text: str, comment: str | None) -> str:
    """`text` with its leading comment block (the '#' lines before the first statement) replaced
    by `comment` (one '# ' line per line of it); None keeps the text as it is."""
    if comment is None:
        return text
    nl = "\r\n" if "\r\n" in text else "\n"
    lines = text.splitlines()
    i = 0
    while i < len(lines) and lines[i].lstrip().startswith("#"):
        i += 1
    head = [("# " + c).rstrip() for c in comment.splitlines()]
    return nl.join(head + lines[i:]) + nl


def _set_in_table(text: str, table: str, entries, *, after_commented: bool, missing_first: bool) -> str:
    """`text` (TOML) with each (key, line) of `entries` set in its [table]: an active `key = ...`
    line is replaced by `line`; with `after_commented`, a commented-out one (`# key = ...`) is
    kept and `line` follows it and its continuation lines; else `line` goes after the table's last
    entry. A missing table is added before the first table (`missing_first`) or at the end."""
    nl = "\r\n" if "\r\n" in text else "\n"
    lines = text.splitlines()
    hdr = next((i for i, ln in enumerate(lines) if re.match(rf"\s*\[\s*{table}\s*\]\s*(#.*)?$", ln)), None)
    if hdr is None and missing_first:
        hdr = next((i for i, ln in enumerate(lines) if re.match(r"\s*\[", ln)), len(lines))
        lines[hdr:hdr] = [f"[{table}]", ""]
    elif hdr is None:
        lines += ["", f"[{table}]"]
        hdr = len(lines) - 1
    for key, line in entries:
        end = next((j for j in range(hdr + 1, len(lines)) if re.match(r"\s*\[", lines[j])), len(lines))
        active = re.compile(rf"\s*{re.escape(key)}\s*=")
        i = next((j for j in range(hdr + 1, end) if active.match(lines[j])), None)
        if i is not None:
            lines[i] = line
            continue
        commented = re.compile(rf"\s*#\s*{re.escape(key)}\s*=")
        i = next((j for j in range(hdr + 1, end) if commented.match(lines[j])), None) if after_commented else None
        if i is not None:
            i += 1
            while i < end and re.match(r"\s*#\s+#", lines[i]):     # the comment's continuation lines
                i += 1
        else:
            i = max((j + 1 for j in range(hdr + 1, end) if re.match(r"\s*[A-Za-z_]", lines[j])), default=hdr + 1)
        lines.insert(i, line)
    return nl.join(lines) + nl


def behaviour_with_values(text: str, values, note: str = "") -> str:
    """A behaviour file's text with each threshold of `values` (name -> number) set in its
    [params] table: an active `name = ...` line has its value replaced (a comment after it gives
    way to `note`), else the line is added after the table's last one (a missing [params] table
    is added before [skills]). Everything else is kept as written."""
    tail = f"   # {note}" if note else ""
    entries = []
    for name, value in dict(values).items():
        if not _NAME.match(str(name)):
            raise ValueError(f"threshold {name!r}: not a name")
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"threshold {name} = {value!r}: not a finite number")
        entries.append((name, f"{name} = {v!r}{tail}"))
    return _set_in_table(text, "params", entries, after_commented=False, missing_first=True)


def behaviour_with_roles(text: str, roles, note: str = "") -> str:
    """A behaviour file's text with its [skills] table giving each role of `roles` (role ->
    skill name) that skill: an active `role = ...` line has its value replaced; a commented-out
    one (`# role = ...`) is kept and the active line follows it; else the line is added at the
    table's end (a missing [skills] table is appended). Everything else is kept as written."""
    tail = f"   # {note}" if note else ""
    entries = []
    for role, skill in dict(roles).items():
        if not _NAME.match(str(role)) or not _NAME.match(str(skill)):
            raise ValueError(f"role {role!r} = {skill!r}: a role and its skill are names")
        entries.append((role, f'{role} = "{skill}"{tail}'))
    return _set_in_table(text, "skills", entries, after_commented=True, missing_first=False)


def derive_agent(agent_path: str | Path, out_agent: str | Path, *, decouple: tuple[str, str] | None = None,
                 fast_params: str | Path | None = None, roles=None, behaviour: str | Path | None = None,
                 comment: str | None = None, role_note: str | None = None, allow=(),
                 values=None) -> dict[str, Path]:
    """Write a copy of the agent as `out_agent` (AGENT named after its file), optionally with
    `decouple` = (skill, fast): `fast` decoupled from `skill` as `decouple()` does (its starting
    values written to `fast_params`, default beside out_agent: params_file_name(fast)); and with
    `roles` (role -> skill): the behaviour file copied to `behaviour` (default beside out_agent:
    behaviour_NAME.toml) with those roles set (behaviour_with_roles) and the thresholds of
    `values` (threshold -> number, behaviour_with_values), the BEHAVIOUR line reading it.
    `comment` replaces the leading comment block. Relative paths are rebased. Every file or
    none; never onto a file the agent reads. Returns {"agent": ..., "params": ..., "behaviour": ...}
    (those written); raises ValueError (with what is wrong) or OSError."""
    from ..files import write_all
    from ..lang.paramfile import format_toml
    from .load import load_agent
    from .parser import parse_agent_text
    src = Path(agent_path)
    agent = load_agent(src, allow=allow)
    bad = [d for d in agent.diagnostics if d.is_error]
    if bad:
        raise ValueError(f"{src}: {bad[0].message}")
    out = Path(out_agent)
    _check_agent_file_name(out)
    files: list[tuple[Path, str]] = []
    written: dict[str, Path] = {}
    names = list(agent.nodes)
    if decouple is not None:
        skill, fast = decouple
        ppath = Path(fast_params) if fast_params is not None else out.parent / params_file_name(fast)
        with_path = os.path.relpath(ppath, out.parent).replace(os.sep, "/")
        res = decouple_text(agent, skill, fast, with_path, rebase=(src.parent, out.parent))
        if not res.ok:
            d = next(d for d in res.diagnostics if d.is_error)
            raise ValueError(f"cannot decouple {fast} from {skill} in {src}: {d.message}")
        header = (f"{fast}: decoupled from {skill} of agent {agent.name} "
                  f"(a copy of its current values; the starting point of {fast}'s optimisation)")
        files.append((ppath, format_toml(res.values, header)))
        written["params"] = ppath
        names.append(fast)
        text, rebased = res.text, True
    else:
        text, rebased = agent.file.text, False
    af = parse_agent_text(text, str(out))
    nl = "\r\n" if "\r\n" in text else "\n"
    inline: dict = {}
    skip = set()
    for st in af.statements:
        if isinstance(st, AgentDecl):
            sp = st.name.span
            inline.setdefault(sp.line, []).append((sp.column - 1, sp.end_column - 1, out.stem))
    if roles or values:
        ref = agent.behaviour
        bst = next((st for st in af.statements if isinstance(st, BehaviourStmt) and st.path_span is not None), None)
        if ref is None or ref.path is None or bst is None:
            raise ValueError(f"agent {agent.name} has no BEHAVIOUR file whose roles or thresholds could be set")
        bpath = Path(behaviour) if behaviour is not None else out.parent / f"behaviour_{out.stem.lower()}.toml"
        try:
            from ..files import read_source
            note = role_note if role_note is not None else f"agent {out.stem} and later"
            btext = read_source(ref.path)
            if roles:
                btext = behaviour_with_roles(btext, roles, note=note)
            if values:
                btext = behaviour_with_values(btext, values, note=f"{note}: its starting value")
        except (OSError, UnicodeDecodeError) as exc:
            raise ValueError(f"cannot read the behaviour file {ref.path}: {exc}") from None
        from ..behaviours import parse_behaviour
        _, bdiags = parse_behaviour(btext, str(bpath), names)
        berr = [d for d in bdiags if d.is_error]
        if berr:
            what = " and ".join(x for x in (f"roles {dict(roles)}" if roles else "",
                                            f"thresholds {dict(values)}" if values else "") if x)
            raise ValueError(f"the behaviour with {what} would not load "
                             f"({berr[0].code}: {berr[0].message}); nothing written")
        sp = bst.path_span
        skip.add(sp)
        new = os.path.relpath(bpath, out.parent).replace(os.sep, "/")
        inline.setdefault(sp.line, []).append((sp.column - 1, sp.end_column - 1, f'"{new}"'))
        files.append((bpath, btext))
        written["behaviour"] = bpath
    if not rebased:
        _rebase_edits(af.statements, (src.parent, out.parent), inline, skip)
    files.append((out, with_comment(_apply(text.splitlines(), inline, [], nl), comment)))
    written["agent"] = out
    inputs = agent_inputs(agent)
    write_all(files, inputs, newline="")
    return written
