"""The canonical formatter: one spelling per statement, comments kept, idempotent.

Rules: keywords in their documented spelling (SKILL, KEYFRAME, LOOP, PARAM, ROBOT, reset,
setTarget, increaseTarget, setScale, wait); single spaces; compound values in parentheses;
no trailing `end` except on reset (as the paper writes it); no indentation; one blank line
before each KEYFRAME, two before each SKILL after the first; runs of blank lines collapsed;
comments kept where they were (full-line or trailing); a trailing comment sits two spaces after
its code, or, where the source aligned comments in a column, in that column (the block of
comments aligned with it moves right together when a formatted line is longer).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..expr import BinOp, Expr, Neg, Num
from . import ast
from .parser import parse_text


def _value(e: Expr) -> str:
    s = str(e)
    return f"({s})" if isinstance(e, (BinOp, Neg)) and not (isinstance(e, Neg) and s.lstrip("-").replace(".", "").isdigit()) else s


def _bound(e: Expr, hi: bool) -> str:
    """A RANGE bound as the grammar reads it: a signed number, else in parentheses (and a
    negative upper bound too: RANGE -120 (-60) cannot read as one value -120 - 60)."""
    s = str(e)
    if isinstance(e, Num) and not (hi and s.startswith("-")):
        return s
    return f"({s})"


def format_item(item) -> str:
    kind, node = item
    if kind == "error":
        return node
    if kind == "robot":
        return f"ROBOT {node.name.text}" + (f" TYPE {node.type}" if node.type else "")
    if kind == "param":
        s = f"PARAM ${node.name.text} = {node.default}"
        if node.range:
            s += f" RANGE {_bound(node.range[0], False)} {_bound(node.range[1], True)}"
        if node.sigma is not None:
            s += f" SIGMA {node.sigma}"
        if node.unit is not None:
            s += f" UNIT {node.unit.text}"
        return s
    if kind == "skill":
        s = f"SKILL {node.name.text}"
        if node.mirror is not None:
            s += f" MIRROR {node.mirror.text}"
            if node.convention is not None:
                s += f" CONVENTION {node.convention.text.lower()}"
        return s
    if kind == "loop":
        return "LOOP"
    if kind == "keyframe":
        s = f"KEYFRAME {node.number}"
        if node.mirror is not None:
            s += f" MIRROR {node.mirror[0]}"
        if node.interp == "linear":
            s += " LINEAR"
        return s
    st: ast.Statement = node
    if st.kind == "reset":
        return "reset " + " ".join(g.text.upper() for g in st.groups) + " end"
    if st.kind == "wait":
        return f"wait {st.value}"
    return st.kind + " " + " ".join(f"{j.text} {_value(v)}" for j, v in st.pairs)


def format_text(text: str, file: str = "<text>") -> str:
    """The canonical form of a skill file's text (lines that do not parse are kept as they are)."""
    tree, _ = parse_text(text, file)
    out: list[str] = []
    seen_skill = False

    def blank(n: int):
        while len(out) and out[-1] == "":
            out.pop()
        if out:
            out.extend([""] * n)

    pending_comments: list[str] = []
    raws = text.splitlines()
    trailing: list[_Trailing] = []
    skills_seen = 0
    for line in tree.lines:
        if line.item is None:
            if line.comment is not None:
                pending_comments.append(line.comment)
            else:
                if pending_comments:
                    out.extend(pending_comments)
                    pending_comments = []
                if out and out[-1] != "":
                    out.append("")
            continue
        kind = line.item[0]
        if kind == "skill":
            blank(2 if seen_skill else 1)
            seen_skill = True
        elif kind == "keyframe":
            # keep a comment block right above a KEYFRAME attached to it
            blank(1)
        out.extend(pending_comments)
        pending_comments = []
        s = format_item(line.item)
        if line.comment:
            raw = raws[line.number - 1] if line.number <= len(raws) else ""
            col = raw.find("#")
            trailing.append(_Trailing(len(out), line.number, s, line.comment, col,
                                      col - len(raw[:col].rstrip()), skills_seen + (kind == "skill")))
        if kind == "skill":
            skills_seen += 1
        out.append(s)
    out.extend(pending_comments)
    _place_comments(out, trailing)
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n" if out else ""


@dataclass
class _Trailing:
    index: int        # in the output
    line: int         # in the source
    code: str
    comment: str
    col: int          # the comment's column in the source (0-based)
    gap: int          # spaces between the code and the comment in the source
    skill: int        # which skill (0: before the first)


NEAR = 4              # comments within this many columns of each other count as aligned


def _place_comments(out: list[str], trailing: list[_Trailing]) -> None:
    """Trailing comments: two spaces after the code, or, where the source aligned two or more
    of them in a column (within NEAR columns, in one skill), that column for all of them,
    pushed right as a whole when a formatted line is longer."""
    groups: list[list[_Trailing]] = []
    for t in trailing:
        if t.gap <= 2:
            continue
        g = groups[-1] if groups else None
        if g and g[-1].skill == t.skill and max(abs(t.col - u.col) for u in g) <= NEAR:
            g.append(t)
        else:
            groups.append([t])
    by_line = {t.line: g for g in groups for t in g}
    for t in trailing:   # the longest line of an aligned block has two spaces: it belongs to the block
        if t.gap <= 2:
            for n in (t.line - 1, t.line + 1):
                g = by_line.get(n)
                if g and g[0].skill == t.skill and max(abs(t.col - u.col) for u in g) <= NEAR:
                    g.append(t)
                    by_line[t.line] = g
                    break
    # A lone padded comment goes two spaces after its code. Where that puts it within NEAR of a
    # neighbouring block, the formatted text's next reading finds it in that block: it joins now,
    # so that formatting twice changes nothing.
    for t in trailing:
        g = by_line.get(t.line)
        if g is not None and len(g) == 1:
            col = len(t.code) + 2
            for n in (t.line - 1, t.line + 1):
                h = by_line.get(n)
                if h is not None and len(h) > 1 and h[0].skill == t.skill and max(abs(col - u.col) for u in h) <= NEAR:
                    t.col = col
                    h.append(t)
                    by_line[t.line] = h
                    break
    for t in trailing:
        g = by_line.get(t.line)
        if g is None or len(g) < 2:   # a lone padded comment is aligned with nothing
            out[t.index] = t.code + "  " + t.comment
        else:
            col = max(max(u.col for u in g), max(len(u.code) + 2 for u in g))
            out[t.index] = t.code.ljust(col) + t.comment
