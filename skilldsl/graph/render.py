"""Drawings of an agent graph from jinja2 templates (skilldsl/graph/templates/):
DOT, Mermaid, SVG (through Graphviz's `dot`), a self-contained HTML page, a Markdown table.

The initial skill is marked (double border, a start dot), skills with their own (optimised)
parameter set have a thick border as in the paper's Figure 4, LOOP skills have rounded corners,
ANYTIME transitions are dashed, and a mirrored pair shares a colour and a dotted "mirror" line.
Fall rules are dashed arrows from one pseudo-node, "on a fall (any skill)", to each get-up,
labelled with the directions. Edges and skills can carry numbers from a results file
(`load_stats`, schema in docs/agents.md).
"""

from __future__ import annotations

import html as _html
import json
import math
import shutil
import subprocess
from functools import lru_cache
from pathlib import Path

from ..diagnostics import Diagnostic, error, warning
from .model import AgentGraph

FORMATS = ("dot", "mermaid", "svg", "html", "md", "json")
PAIR_COLORS = ["#cfe2ff", "#ffe5b4", "#d5f5d5", "#f7d6e6", "#e6dcf7", "#fff3b0"]
INSTALL_DOT = ("Graphviz's `dot` is not installed (needed for --format svg): install it with "
               "`apt-get install graphviz` (Debian/Ubuntu), `brew install graphviz` (macOS) or "
               "`conda install graphviz`; or use --format html, mermaid or dot")


class RenderError(Exception):
    def __init__(self, diagnostic: Diagnostic):
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic

    def __reduce__(self):
        return (type(self), (self.diagnostic,))


@lru_cache(maxsize=1)
def _env():
    import jinja2
    return jinja2.Environment(loader=jinja2.PackageLoader("skilldsl.graph", "templates"),
                              trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True,
                              autoescape=False, undefined=jinja2.StrictUndefined)


# ---------------------------------------------------------------------------------------------
# stats

class Stats(dict):
    """What `load_stats` reads: (from, to) -> entry for the agent's ordinary transitions (a plain
    dict of those, as always), and besides

    - `fall_switches`: (from, get-up) -> entry, the switches a fall made (rows into a get-up named
      by a fall rule that are no ordinary transition, or that say "reason": "fall");
    - `skills`: skill name -> {"time_s", "share", "entered", "falls"} (each optional).
    """

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.fall_switches: dict[tuple[str, str], dict] = {}
        self.skills: dict[str, dict] = {}

    def getup_totals(self) -> dict[str, float]:
        """Get-up -> the fall switches into it (the rows' counts added up)."""
        out: dict[str, float] = {}
        for (_, b), entry in self.fall_switches.items():
            out[b] = out.get(b, 0) + entry.get("count", 0)
        return out


SKILL_FIELDS = ("time_s", "share", "entered", "falls")


def _numbers(row: dict, keys, where: str, p, diags) -> dict:
    entry = {}
    for k in keys:
        v = row.get(k)
        if v is None:
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            diags.append(error("G170", f"stats file {p}: {where}.{k} is not a number: {v!r}"))
            continue
        entry[k] = v
    return entry


def load_stats(path: str | Path, agent: AgentGraph | None = None) -> tuple[Stats, list[Diagnostic]]:
    """{(from, to): {"count", "falls", "fall_rate", "label"}} from a stats JSON file (a `Stats`:
    a dict, with the fall switches and the per-skill numbers as attributes):

        {"agent": "A2",                                   # optional
         "transitions": [{"from": "Stand", "to": "WalkFront_S", "count": 412,
                          "falls": 3, "fall_rate": 0.0073, "label": "...",
                          "reason": "fall"}],              # all but from/to optional
         "skills": [{"name": "WalkFront_S", "time_s": 120.5, "share": 0.41,
                     "entered": 30, "falls": 3}]}          # optional; all but name optional

    A row into a get-up named by a fall rule (`ON FALL FRONT -> GetUp_Front`) that is no ordinary
    transition, or any row with "reason": "fall", is a fall switch (`Stats.fall_switches`).
    """
    p = Path(path)
    try:
        raw = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        return Stats(), [error("G170", f"cannot read stats file {p}: {getattr(exc, 'strerror', None) or exc}")]
    except json.JSONDecodeError as exc:
        from ..span import Span
        return Stats(), [error("G170", f"stats file {p} is not JSON: {exc.msg}", Span(str(p), exc.lineno, exc.colno))]
    except RecursionError:
        return Stats(), [error("G170", f"stats file {p} is nested too deeply", None,
                               "see docs/agents.md, 'Numbers on edges'")]
    rows = raw.get("transitions") if isinstance(raw, dict) else None
    if not isinstance(rows, list):
        return Stats(), [error("G170", f"stats file {p}: expected an object with a \"transitions\" list",
                               None, "see docs/agents.md, 'Numbers on edges'")]
    out, diags = Stats(), []
    if agent is not None and isinstance(raw.get("agent"), str) and raw["agent"] != agent.name:
        diags.append(warning("G171", f"stats file {p} is for agent {raw['agent']}, not {agent.name}"))
    getups = set(agent.getups) if agent is not None else set()
    for i, row in enumerate(rows):
        if not isinstance(row, dict) or not isinstance(row.get("from"), str) or not isinstance(row.get("to"), str):
            diags.append(error("G170", f"stats file {p}: transitions[{i}] needs string \"from\" and \"to\""))
            continue
        key = (row["from"], row["to"])
        reason = row.get("reason")
        if reason is not None and not isinstance(reason, str):
            diags.append(error("G170", f"stats file {p}: transitions[{i}].reason is not a string: {reason!r}"))
            continue
        entry = _numbers(row, ("count", "falls", "fall_rate"), f"transitions[{i}]", p, diags)
        if "fall_rate" not in entry and entry.get("count") and "falls" in entry:
            entry["fall_rate"] = entry["falls"] / entry["count"]
        if isinstance(row.get("label"), str):
            entry["label"] = row["label"]
        is_fall = reason == "fall"
        if agent is None:
            if is_fall:
                out.fall_switches[key] = dict(entry, reason="fall")
            else:
                out[key] = entry
            continue
        if key[1] in getups and (is_fall or key not in agent.edges):
            if key[0] not in agent.nodes:
                diags.append(warning("G171", f"stats file {p}: {key[0]} -> {key[1]}: {key[0]} is not a skill "
                                             f"of {agent.name}"))
                continue
            out.fall_switches[key] = dict(entry, reason="fall")
        elif is_fall:
            diags.append(warning("G171", f"stats file {p}: {key[0]} -> {key[1]} is not a fall switch of "
                                         f"{agent.name} ({key[1]} is not a get-up named by ON FALL)"))
        elif key not in agent.edges:
            diags.append(warning("G171", f"stats file {p}: {key[0]} -> {key[1]} is not a transition of {agent.name}"))
        else:
            out[key] = entry
    skills = raw.get("skills")
    if skills is not None and not isinstance(skills, list):
        diags.append(error("G170", f"stats file {p}: \"skills\" must be a list", None,
                           "see docs/agents.md, 'Numbers on edges'"))
        skills = []
    for i, row in enumerate(skills or ()):
        if not isinstance(row, dict) or not isinstance(row.get("name"), str):
            diags.append(error("G170", f"stats file {p}: skills[{i}] needs a string \"name\""))
            continue
        entry = _numbers(row, SKILL_FIELDS, f"skills[{i}]", p, diags)
        if agent is not None and row["name"] not in agent.nodes:
            diags.append(warning("G171", f"stats file {p}: skills[{i}]: {row['name']} is not a skill of {agent.name}"))
            continue
        out.skills[row["name"]] = entry
    return out, diags


def _skill_label(entry: dict | None) -> str:
    """"41% time, 3 falls" for a node (from the stats file's "skills" list)."""
    if not entry:
        return ""
    parts = []
    if "share" in entry:
        parts.append(f"{100 * entry['share']:.0f}% time")
    elif "time_s" in entry:
        parts.append(f"{entry['time_s']:.1f} s")
    if "falls" in entry:
        parts.append(f"{entry['falls']:g} fall{'' if entry['falls'] == 1 else 's'}")
    return ", ".join(parts)


def _edge_label(entry: dict | None) -> str:
    if not entry:
        return ""
    if "label" in entry:
        return entry["label"]
    parts = []
    if "count" in entry:
        parts.append(f"{entry['count']:g}")
    if "fall_rate" in entry:
        parts.append(f"{100 * entry['fall_rate']:.1f}% falls")
    elif "falls" in entry:
        parts.append(f"{entry['falls']:g} falls")
    return " / ".join(parts)


# ---------------------------------------------------------------------------------------------
# context

def _rule_text(agent: AgentGraph, rule) -> str:
    return " ".join((agent.file.source_line(rule.span) or "").split("#", 1)[0].split())


FALL_NODE = "on a fall (any skill)"


def context(agent: AgentGraph, stats: dict | None = None) -> dict:
    stats = stats if stats is not None else {}     # a Stats with no transitions may still have skills
    skill_stats = getattr(stats, "skills", {}) or {}
    getup_totals = stats.getup_totals() if isinstance(stats, Stats) else {}
    pairs = agent.mirror_pairs()
    partner = agent.mirror_map()
    color = {}
    for i, (a, b) in enumerate(pairs):
        color[a] = color[b] = PAIR_COLORS[i % len(PAIR_COLORS)]
    ids = {n: f"s{i}_{''.join(c if c.isalnum() else '_' for c in n)}" for i, n in enumerate(agent.nodes)}
    nodes = []
    for n, node in agent.nodes.items():
        succ = agent.successors(n)
        pred = agent.predecessors(n)
        label = n if not node.is_alias else f"{n}\n(= {node.template})"
        mlabel = n if not node.is_alias else f"{n}<br/>(= {node.template})"
        tip = []
        if node.own_params:
            tip.append(f"own parameters: {node.params_file.name}")
        sst = skill_stats.get(n)
        run = _skill_label(sst)
        if run:
            label, mlabel = f"{label}\n{run}", f"{mlabel}<br/>{run}"
        if sst and "entered" in sst:
            tip.append(f"entered {sst['entered']:g} times")
        getup = agent.fall_directions(n)
        entered = list(pred)
        if getup:
            tip.append(f"get-up: ON FALL {', '.join(d.upper() for d in getup)}")
            entered.append(f"any skill on a fall ({', '.join(d.upper() for d in getup)})")
        nodes.append({
            "name": n, "label": label, "mlabel": mlabel, "run": run, "getup": bool(getup),
            "loop": node.loop, "own": node.own_params, "initial": n == agent.initial, "known": node.loaded is not None,
            "alias": node.is_alias, "template": node.template, "partner": partner.get(n),
            "params_file": node.params_file.name if node.params_file else None,
            "color": color.get(n, "#ffffff"), "tooltip": "; ".join(tip),
            "succ_md": ", ".join(succ) or "—", "pred_md": ", ".join(entered) or "—",
            "succ_html": _html.escape(", ".join(succ)) or "&mdash;", "pred_html": _html.escape(", ".join(entered)) or "&mdash;",
            "self_loop": (n, n) in agent.edges, "w": 16 + 7.2 * len(n),
        })
    edges = []
    max_count = max((s.get("count", 0) for s in stats.values()), default=0) or 0
    for (a, b), e in agent.edges.items():
        st = stats.get((a, b))
        label = _edge_label(st)
        attrs = []
        if e.anytime:
            attrs.append("style=dashed")
        if label:
            attrs.append(f"label={_q(label)}")
        pen = None
        if st and max_count and "count" in st:
            pen = round(1 + 3 * st["count"] / max_count, 2)
            attrs.append(f"penwidth={pen}")
        col = None
        if st and st.get("fall_rate", 0) >= 0.05:
            col = "#cc0000"
            attrs.append(f'color="{col}"')
        edges.append({"src": a, "dst": b, "anytime": e.anytime, "label": label, "penwidth": pen, "color": col,
                      "fires": agent.fires(a, b), "dot_attrs": ", ".join(attrs), "merged": False})
    # a two-way pair of plain transitions is drawn once, with arrows at both ends (DOT)
    plain = {(e["src"], e["dst"]): e for e in edges if not e["dot_attrs"] and e["src"] != e["dst"]}
    for (a, b), e in plain.items():
        back = plain.get((b, a))
        if back is not None and not back.get("merged") and not e.get("merged"):
            e["dot_attrs"] = "dir=both"
            back["merged"] = True
    # fall rules: dashed arrows from one pseudo-node to each get-up, labelled with the directions
    falls = []
    for getup in agent.getups:
        if getup not in ids:
            continue          # an unknown skill (G190): nothing to point at
        dirs = agent.fall_directions(getup)
        label = ", ".join(dirs)
        total = getup_totals.get(getup)
        if total is not None:
            # with ON FALL FIRST the falls go to its skill; the others count the switches after it
            # (the get-up chosen at rest) and the retries
            first = agent.first_on_fall is None or getup == agent.first_on_fall
            label += (f" ({total:g} fall{'' if total == 1 else 's'})" if first
                      else f" ({total:g} switch{'' if total == 1 else 'es'})")
        falls.append({"dst": getup, "directions": dirs, "label": label, "count": total,
                      "known": getup in ids, "lines": [agent.fall_rules[d].span.line for d in dirs]})
    legend = ("Double border: INITIAL skill. Thick border: the skill has its own (optimised) parameter set. "
              "Rounded: LOOP skill; square: one-shot. Dashed arrow: may fire ANYTIME (else at the end of the "
              "skill's cycle, or when a one-shot skill finishes). Same colour and a dotted line: a mirrored pair.")
    if falls:
        legend += (f" Dashed arrows from \u201c{FALL_NODE}\u201d: on a fall in that direction the agent switches "
                   "at once, from whatever skill, to that get-up (ON FALL).")
        if agent.first_on_fall is not None:
            legend += (f" \u201cfirst\u201d: every fall plays {agent.first_on_fall} first; the direction "
                       "arrows then apply to the way the robot lies once at rest (ON FALL FIRST).")
    notes = []
    if len(stats):
        notes.append("Edge labels: transitions counted / fall rate, from the stats file (red: 5% falls or more).")
    if getup_totals:
        notes.append("Get-up arrows: the falls that switched to each get-up." if agent.first_on_fall is None else
                     f"Get-up arrows: the falls that switched to {agent.first_on_fall}, and the switches from it "
                     "to each get-up (with the retries).")
    if skill_stats:
        notes.append("Skill labels: share of the run's time in the skill, and the falls in it.")
    stats_note = " ".join(notes)
    behaviour = agent.behaviour
    btext = ""
    if behaviour is not None:
        btext = behaviour.name + (f" ({behaviour.path.name})" if behaviour.path is not None else "")
    return {"agent": agent, "nodes": nodes, "edges": edges, "pairs": pairs, "initial": agent.initial,
            "ids": ids, "own": [ids[n["name"]] for n in nodes if n["own"]],
            "unknown": [ids[n["name"]] for n in nodes if not n["known"]],
            "rules": [_rule_text(agent, r) for r in agent.rules], "legend": legend, "stats_note": stats_note,
            "falls": falls, "fall_node": FALL_NODE, "fall_rules": [_rule_text(agent, r) for r in agent.fall_rules.values()],
            "behaviour": btext, "run_stats": bool(skill_stats), "q": _q}


def _q(s: str) -> str:
    """A DOT quoted string."""
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


# ---------------------------------------------------------------------------------------------
# formats

def to_dot(agent: AgentGraph, stats: dict | None = None) -> str:
    return _env().get_template("dot.j2").render(**context(agent, stats))


def to_mermaid(agent: AgentGraph, stats: dict | None = None) -> str:
    return _env().get_template("mermaid.j2").render(**context(agent, stats))


def to_markdown(agent: AgentGraph, stats: dict | None = None) -> str:
    ctx = context(agent, stats)
    return _env().get_template("md.j2").render(mermaid=to_mermaid(agent, stats).rstrip("\n"), **ctx)


def dot_available() -> str | None:
    return shutil.which("dot")


def to_svg(agent: AgentGraph, stats: dict | None = None, *, dot: str | None = None) -> str:
    """SVG through Graphviz's `dot`; raises RenderError (G175) with install advice when missing."""
    exe = dot or dot_available()
    if not exe:
        raise RenderError(error("G175", INSTALL_DOT))
    try:
        res = subprocess.run([exe, "-Tsvg"], input=to_dot(agent, stats), capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise RenderError(error("G176", f"running {exe} failed: {exc}")) from None
    if res.returncode != 0:
        raise RenderError(error("G176", f"{exe} -Tsvg failed: {res.stderr.strip()[:500]}"))
    return res.stdout


def fallback_svg(agent: AgentGraph, stats: dict | None = None) -> str:
    """A plain SVG drawing without Graphviz: skills on a circle, straight arrows."""
    ctx = context(agent, stats)
    n = max(len(ctx["nodes"]), 1)
    wmax = max((x["w"] for x in ctx["nodes"]), default=60)
    radius = max(140.0, n * (wmax + 10) / (2 * math.pi))
    size = int(2 * radius + wmax + 60)
    c = size / 2
    order = [x["name"] for x in ctx["nodes"]]
    if agent.initial in order:
        order.remove(agent.initial)
        order.insert(0, agent.initial)
    pos = {}
    for i, name in enumerate(order):
        t = 2 * math.pi * i / n - math.pi / 2
        pos[name] = (round(c + radius * math.cos(t), 1), round(c + radius * math.sin(t), 1))
    half = {x["name"]: x["w"] / 2 for x in ctx["nodes"]}
    for e in ctx["edges"]:
        (x0, y0), (x1, y1) = pos[e["src"]], pos[e["dst"]]
        dx, dy = x1 - x0, y1 - y0
        d = math.hypot(dx, dy) or 1.0
        ux, uy = dx / d, dy / d
        off = 5 if (e["dst"], e["src"]) in agent.edges else 0    # two-way: side by side
        px, py = -uy * off, ux * off

        def clip(w, h):   # distance from a box centre to its border along (ux, uy)
            return min(w / max(abs(ux), 1e-9), h / max(abs(uy), 1e-9))
        s0, s1 = clip(half[e["src"]], 14), clip(half[e["dst"]], 14) + 2
        ax, ay = x0 + ux * s0 + px, y0 + uy * s0 + py
        bx, by = x1 - ux * s1 + px, y1 - uy * s1 + py
        e["path"] = f"M {ax:.1f} {ay:.1f} L {bx:.1f} {by:.1f}"
        e["lx"], e["ly"] = round((ax + bx) / 2 + px, 1), round((ay + by) / 2 + py, 1)
    fall_pos = (round(c, 1), round(c, 1))
    fall_w = 16 + 6.5 * len(FALL_NODE)
    for f in ctx["falls"]:
        if f["dst"] not in pos:
            continue
        (x0, y0), (x1, y1) = fall_pos, pos[f["dst"]]
        dx, dy = x1 - x0, y1 - y0
        d = math.hypot(dx, dy) or 1.0
        ux, uy = dx / d, dy / d
        s0 = min(fall_w / 2 / max(abs(ux), 1e-9), 12 / max(abs(uy), 1e-9))
        s1 = min(half[f["dst"]] / max(abs(ux), 1e-9), 14 / max(abs(uy), 1e-9)) + 2
        ax, ay, bx, by = x0 + ux * s0, y0 + uy * s0, x1 - ux * s1, y1 - uy * s1
        f["path"] = f"M {ax:.1f} {ay:.1f} L {bx:.1f} {by:.1f}"
        f["lx"], f["ly"] = round((ax + bx) / 2, 1), round((ay + by) / 2 - 3, 1)
    return _env().get_template("fallback_svg.j2").render(size=size, pos=pos, fall_pos=fall_pos, fall_w=fall_w,
                                                         **ctx)


def to_html(agent: AgentGraph, stats: dict | None = None) -> str:
    """A self-contained page: the drawing (Graphviz's SVG if `dot` is installed, else a plain
    built-in layout) inline, the transition table and the rules. No scripts, no links out."""
    try:
        svg = to_svg(agent, stats)
        svg = svg[svg.find("<svg"):] if "<svg" in svg else svg     # drop the XML prolog and DOCTYPE
    except RenderError:
        svg = fallback_svg(agent, stats)
    ctx = context(agent, stats)
    return _env().get_template("html.j2").render(svg=svg, **ctx)


def to_json(agent: AgentGraph, stats: dict | None = None) -> str:
    """The agent as data: skills, transitions (with when they fire and any stats), rules, pairs."""
    data = agent.to_json()
    for t in data["transitions"]:
        st = (stats or {}).get((t["from"], t["to"]))
        if st:
            t["stats"] = st
    if isinstance(stats, Stats):
        if stats.fall_switches:
            data["fall_switches"] = [{"from": a, "to": b, **st} for (a, b), st in stats.fall_switches.items()]
        for sk in data["skills"]:
            st = stats.skills.get(sk["name"])
            if st:
                sk["stats"] = st
    return json.dumps(data, indent=2) + "\n"


def render(agent: AgentGraph, fmt: str, stats: dict | None = None) -> str:
    """The drawing as text in one of FORMATS; RenderError for svg without Graphviz."""
    fn = {"dot": to_dot, "mermaid": to_mermaid, "svg": to_svg, "html": to_html, "md": to_markdown,
          "json": to_json}.get(fmt)
    if fn is None:
        raise RenderError(error("G177", f"unknown format '{fmt}' (formats: {', '.join(FORMATS)})"))
    return fn(agent, stats)
