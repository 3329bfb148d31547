"""graph check | render | route, and decouple: agent graphs on the command line.

Exit codes as lint: 0 clean (warnings allowed unless --werror), 1 errors found (or no route),
2 usage or I/O error (unreadable files, Graphviz missing for svg, refusing to overwrite).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..diagnostics import Severity, render_all
from ..files import OutputRefused, atomic_write, check_outputs
from .lang import add_allow_path
from .report import use_color


def _print_diags(diags, fmt: str, stream=None) -> None:
    stream = stream or sys.stdout
    if fmt == "json":
        print(render_all(diags, "json"), file=stream)
    elif diags:
        print(render_all(diags, color=use_color(stream)), file=stream)
        print(file=stream)


def _io_failed(diags) -> bool:
    return any(d.code == "G002" for d in diags)


def _load_readable(path, allow=()):
    """The agent and its errors, or (None, errors) after printing them when it cannot be read."""
    from ..graph import load_agent
    agent = load_agent(path, allow=allow or ())
    errs = [d for d in agent.diagnostics if d.is_error]
    if _io_failed(errs):
        _print_diags(errs, "text", sys.stderr)
        return None, errs
    return agent, errs


def cmd_check(args) -> int:
    from ..graph import check, load_agent
    all_diags, unreadable = [], False
    for path in args.agents:
        agent = load_agent(path, allow=args.allow_path or ())
        diags = check(agent, max_jump=None if args.max_jump < 0 else args.max_jump)
        unreadable |= _io_failed(diags)
        all_diags.extend(diags)
    errors = sum(d.severity is Severity.ERROR for d in all_diags)
    warnings = sum(d.severity is Severity.WARNING for d in all_diags)
    _print_diags(all_diags, args.format)
    if args.format != "json":
        print(f"{len(args.agents)} agent(s) checked: {errors} error(s), {warnings} warning(s)")
    if unreadable:
        return 2
    return 1 if errors or (args.werror and warnings) else 0


def cmd_render(args) -> int:
    from ..graph.render import RenderError, load_stats, render
    agent, diags = _load_readable(args.agent, args.allow_path)
    if agent is None:
        return 2
    inputs = [args.agent, args.stats, *agent_inputs(agent)]
    if args.output:
        try:
            check_outputs([args.output], inputs)
        except OutputRefused as exc:
            print(f"skilldsl: {exc}; nothing written", file=sys.stderr)
            return 2
    if diags:   # draw what can be drawn, but say what is wrong with it
        _print_diags(diags, "text", sys.stderr)
    stats = None
    if args.stats:
        stats, sdiags = load_stats(args.stats, agent)
        if sdiags:
            _print_diags(sdiags, "text", sys.stderr)
        if any(d.is_error for d in sdiags):
            return 2
    fmt = args.format or _format_from_suffix(args.output) or "dot"
    try:
        text = render(agent, fmt, stats)
    except RenderError as exc:
        print(f"skilldsl: {exc.diagnostic.message}", file=sys.stderr)
        return 2
    if args.output:
        try:
            atomic_write(args.output, text, inputs)
        except OutputRefused as exc:
            print(f"skilldsl: {exc}; nothing written", file=sys.stderr)
            return 2
        except OSError as exc:
            print(f"skilldsl: cannot write {args.output}: {exc.strerror}", file=sys.stderr)
            return 2
        print(f"wrote {args.output} ({fmt})", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 1 if diags else 0


def agent_inputs(agent) -> list[str]:
    """The files an agent read: its skill files, parameter files and behaviour file (outputs
    must not be these)."""
    out = [ls.file for ls in agent.loaded.values() if ls.file]
    out += [str(n.params_file) for n in agent.nodes.values() if n.params_file is not None]
    beh = getattr(agent, "behaviour", None)
    if beh is not None and beh.path is not None:
        out.append(str(beh.path))
    return out


def _format_from_suffix(path):
    if not path:
        return None
    return {".dot": "dot", ".gv": "dot", ".mmd": "mermaid", ".svg": "svg", ".html": "html", ".htm": "html",
            ".md": "md", ".json": "json"}.get(Path(path).suffix.lower())


def cmd_route(args) -> int:
    from ..graph import find_route
    agent, errs = _load_readable(args.agent, args.allow_path)
    if agent is None:
        return 2
    path, diags = find_route(agent, args.current, args.wanted)
    if args.format == "json":
        print(json.dumps({"agent": agent.name, "from": args.current, "to": args.wanted, "route": path,
                          "diagnostics": [d.to_json() for d in diags]}, indent=2))
    elif path is not None:
        print(" -> ".join(path))
    else:
        _print_diags(diags, "text", sys.stderr)
    return 0 if path is not None else 1


def cmd_decouple(args) -> int:
    from ..graph.decouple import decouple
    res = decouple(args.agent, args.skill, args.fast, out=args.output, params=args.params, force=args.force,
                   allow=args.allow_path or ())
    if res.diagnostics:
        _print_diags(res.diagnostics, args.format, sys.stderr)
    if res.text is None:
        io = any(d.code in ("G002", "G181", "G182", "G184") for d in res.diagnostics)
        return 2 if io else 1
    if args.output is None:
        sys.stdout.write(res.text)
    print(f"{args.fast}: parameters (a copy of {args.skill}'s) in {res.params_with}"
          + (f"; agent written to {args.output}" if args.output else ""), file=sys.stderr)
    if res.carried:
        print(f"carried beside it (it reads them, and an agent reads only its own folder and the library): "
              f"{', '.join(Path(p).name for p, _ in res.carried)}", file=sys.stderr)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    from ..graph.checks import DEFAULT_MAX_JUMP_DEG
    from ..graph.render import FORMATS

    g = sub.add_parser("graph", help="agent graphs: check, render, route")
    gsub = g.add_subparsers(dest="graph_command", metavar="ACTION")
    g.set_defaults(func=lambda a: (g.print_help(), 2)[1])

    p = gsub.add_parser("check", help="check agent files (names, reachability, traps, REQUIRE rules, poses, mirroring)")
    p.add_argument("agents", nargs="+", metavar="AGENT")
    p.add_argument("--max-jump", type=float, default=DEFAULT_MAX_JUMP_DEG, metavar="DEG",
                   help=f"warn where a transition moves a joint more than DEG degrees (default {DEFAULT_MAX_JUMP_DEG:g}; "
                        "negative: off)")
    p.add_argument("--werror", action="store_true", help="treat warnings as errors")
    p.add_argument("--format", choices=("text", "json"), default="text")
    add_allow_path(p)
    p.set_defaults(func=cmd_check)

    p = gsub.add_parser("render", help="draw an agent: dot, mermaid, svg (Graphviz), html, md; or json (the graph as data)")
    p.add_argument("agent", metavar="AGENT")
    p.add_argument("--format", choices=FORMATS, default=None,
                   help="output format (default: from -o's suffix, else dot)")
    p.add_argument("-o", "--output", metavar="OUT", help="write here instead of standard output")
    p.add_argument("--stats", metavar="FILE", help="transition counts / fall rates (JSON, docs/agents.md)")
    add_allow_path(p)
    p.set_defaults(func=cmd_render)

    p = gsub.add_parser("route", help="the shortest legal skill sequence, printed as A -> B -> C")
    p.add_argument("agent", metavar="AGENT")
    p.add_argument("current", metavar="FROM")
    p.add_argument("wanted", metavar="TO")
    p.add_argument("--format", choices=("text", "json"), default="text")
    add_allow_path(p)
    p.set_defaults(func=cmd_route)

    p = sub.add_parser("decouple", help="decouple a fast twin from a skill (the paper's WalkFront_F)")
    p.add_argument("agent", metavar="AGENT")
    p.add_argument("skill", metavar="SKILL")
    p.add_argument("--fast", required=True, metavar="NAME", help="the new skill's name, e.g. WalkFront_F")
    p.add_argument("-o", "--output", metavar="OUT", help="write the new agent here (default: standard output)")
    p.add_argument("--params", metavar="FILE",
                   help="the new skill's parameter file (default: <name>.toml next to OUT, or to AGENT)")
    p.add_argument("--force", action="store_true", help="overwrite existing files")
    p.add_argument("--format", choices=("text", "json"), default="text", help="diagnostics format")
    add_allow_path(p)
    p.set_defaults(func=cmd_decouple)
