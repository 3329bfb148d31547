"""The canonical formatter: one spelling per statement, comments kept, idempotent.

Rules: keywords in their documented spelling (SKILL, KEYFRAME, LOOP, PARAM, ROBOT, reset,
setTarget, increaseTarget, setScale, wait); single spaces; compound values in parentheses;
no trailing `end` except on reset (as the paper writes it); no indentation; one blank line
before each KEYFRAME, two before each SKILL after the first; runs of blank lines collapsed;
comments kept where they were (full-line or trailing).
"""

from __future__ import annotations

from . import ast
from .expr import BinOp, Expr, Neg
from .parser import parse_text


def _value(e: Expr) -> str:
    s = str(e)
    return f"({s})" if isinstance(e, (BinOp, Neg)) and not (isinstance(e, Neg) and s.lstrip("-").replace(".", "").isdigit()) else s


def format_item(item) -> str:
    kind, node = item
    if kind == "error":
        return node
    if kind == "robot":
        return f"ROBOT {node.name.text}" + (f" TYPE {node.type}" if node.type else "")
    if kind == "param":
        s = f"PARAM ${node.name.text} = {node.default}"
        if node.range:
            hi = str(node.range[1])   # RANGE -120 (-60): not read as one value -120 - 60
            s += f" RANGE {node.range[0]} {f'({hi})' if hi.startswith('-') or isinstance(node.range[1], BinOp) else hi}"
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
            s += "  " + line.comment
        out.append(s)
    out.extend(pending_comments)
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n" if out else ""
