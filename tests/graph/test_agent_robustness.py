"""No input makes the agent front end raise: every mistake is a diagnostic."""

import xml.etree.ElementTree as ET
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from skilldsl.graph import check, find_route, load_agent, load_agent_text
from skilldsl.graph.decouple import decouple_text
from skilldsl.graph.render import fallback_svg, render

FIXTURES = Path(__file__).parent / "fixtures"
WORDS = ["AGENT", "USE", "INITIAL", "SKILL", "WITH", "REQUIRE", "FROM", "ONLY_VIA", "ANYTIME", "->", "<->",
         ",", "=", '"skills.skill"', '"walk_f.toml"', '"nope.toml"', "Stand", "Walk", "Turn_L", "Turn_R", "Kick",
         "Walk_F", "X", "#", "é", "\t", '"', "$hip", "12"]

line = st.lists(st.sampled_from(WORDS), max_size=7).map(" ".join)
text = st.lists(line, max_size=12).map("\n".join)


@settings(max_examples=150, deadline=None)
@given(text)
def test_any_text_gives_diagnostics_not_exceptions(well_formed, src):
    g = load_agent_text(src, "fuzz.agent", base_dir=FIXTURES)
    diags = check(g)
    well_formed(diags, src, "fuzz.agent", "GEPW")
    if not src.strip():
        assert "G104" in {d.code for d in diags}       # nothing written: no INITIAL
    for fmt in ("dot", "mermaid", "md"):
        render(g, fmt)
    names = list(g.nodes)[:3]
    for a in names:
        for b in names:
            find_route(g, a, b)
    if names:
        decouple_text(g, names[0], "Fresh_F")


@settings(max_examples=50, deadline=None)
@given(st.binary(max_size=200))
def test_binary_files(tmp_path_factory, well_formed, data):
    p = tmp_path_factory.mktemp("bin") / "x.agent"
    p.write_bytes(data)
    diags = check(load_agent(p))
    assert any(d.is_error for d in diags)              # no bytes this short make a valid agent
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        assert [d.code for d in diags if d.code == "G002"] == ["G002"]     # reported once, unread
    else:
        well_formed(diags, text, str(p), "GEPW")


def test_svg_outputs_are_well_formed():
    from skilldsl.resources import library_path
    for name in ("A0", "A2", "A4"):
        g = load_agent(library_path("agents", f"{name}.agent"))
        ET.fromstring(fallback_svg(g))
        html = render(g, "html")
        svg = html[html.index("<svg"): html.index("</svg>") + 6]
        ET.fromstring(svg)
