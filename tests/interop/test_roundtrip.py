"""Round trips: ours -> .skl -> ours, .skl -> ours -> .skl, ours -> FC Portugal XML -> ours.
Each compares compiled IR (CompiledSkill.to_json numbers) within float formatting."""

import pytest

from skilldsl.interop import fcp
from skilldsl.interop.skl import load_skl, load_skl_text, skl_to_skill, write_skill
from skilldsl.interop.skl_writer import export_skl
from skilldsl.lang import load_file, load_text

OURS = ["every_statement.skill", "linear_wave.skill"]


def _skl_back(mod):
    out = export_skl(mod)
    back, sf = load_skl_text(out.text, "exported.skl", out.values)
    assert back.ok, [d.render() for d in back.errors]
    return out, back, sf


@pytest.mark.parametrize("name", OURS)
def test_ours_to_skl_to_ours(fixtures, name, same_ir):
    mod = load_file(fixtures / name)
    assert mod.ok
    out, back, sf = _skl_back(mod)
    assert not [d for d in out.diagnostics if d.code == "X301"]
    again = load_text(write_skill(sf, back, out.values), "again.skill")
    assert again.ok, [d.render() for d in again.errors]
    for skill, tpl in mod.skills.items():
        a = tpl.compile()
        assert same_ir(a, back.skills[skill].compile()) is None, skill           # the .skl itself
        assert same_ir(a, again.skills[skill].compile()) is None, skill          # and back in our language
    # parameters survive with their names, ranges and units
    assert again.params.names == mod.params.names
    for p, q in zip(mod.params, again.params):
        assert (p.default, p.lo, p.hi, p.sigma, p.unit) == (q.default, q.lo, q.hi, q.sigma, q.unit)


def test_ours_to_skl_away_from_the_defaults(fixtures, same_ir):
    """The .skl keeps $parameters: other values still give the same skill in both forms."""
    mod = load_file(fixtures / "every_statement.skill")
    out, back, _ = _skl_back(mod)
    values = {"hip": 55.0, "step": 0.11, "roll": 9.0}
    for skill, tpl in mod.skills.items():
        assert same_ir(tpl.compile(values), back.skills[skill].compile(values)) is None, skill


def test_skl_text_keeps_what_the_format_says(fixtures):
    mod = load_file(fixtures / "every_statement.skill")
    out = export_skl(mod)
    text = out.text
    assert "REFLECTSKILL Sway_L Sway_R" in text                     # CONVENTION ut -> REFLECTSKILL
    assert "STARTSKILL Sway_B" in text                              # standard convention: written out
    assert [d.code for d in out.diagnostics] == ["X302"]
    assert "settar EFF_LL3 $hip EFF_LL4 (-2 * $hip) EFF_LL5 20 end  # hip, knee, ankle" in text
    assert "inctar EFF_RL3 -2 EFF_RL5 (0.5 * $roll) end" in text
    assert "setscale EFF_LL5 1.5 EFF_RL5 0.75 end" in text
    assert "setfoot LEG_LEFT 0.1 0.05 -0.2 0 0 0 end" in text       # '# @skl' comment -> statement
    assert "# first a step keyframe" in text
    assert out.values == {"hip": 40.0, "step": 0.08, "roll": 6.0}


def test_skl_to_ours_to_skl(fixtures, same_ir):
    params = [fixtures / "kick_ut_params.txt"]
    src = load_skl(fixtures / "kick_ut.skl", params)
    imp = skl_to_skill(fixtures / "kick_ut.skl", params)
    assert imp.ok
    ours = load_text(imp.text, "kick.skill")
    assert ours.ok and not [d for d in ours.diagnostics if d.code == "W151"]
    assert "# lean onto the right leg" in imp.text and "# a statement over two lines" in imp.text
    assert "SKILL KICK_RIGHT_LEG MIRROR KICK_LEFT_LEG CONVENTION ut" in imp.text
    assert "# @skl setfoot LEG_LEFT 0.12 0.055 -0.18 0 -$kick_pitch 0 end" in imp.text
    out = export_skl(ours)
    assert out.values == {"kick_shift": 8.0, "kick_back": -20.0, "kick_wait": 0.12, "kick_pitch": 5.0}
    back, _ = load_skl_text(out.text, "again.skl", out.values)
    assert back.ok
    for skill, tpl in src.skills.items():
        assert same_ir(tpl.compile(), ours.skills[skill].compile()) is None
        assert same_ir(tpl.compile(), back.skills[skill].compile()) is None
    env = dict(out.values)
    ik_a = [s.to_json(env) for s in src.skills["KICK_LEFT_LEG"].extra["ik"]]
    ik_b = [s.to_json(env) for s in back.skills["KICK_LEFT_LEG"].extra["ik"]]
    assert ik_a == ik_b and len(ik_a) == 3


def test_export_reports_what_reads_back_differently():
    # a clamped intermediate increaseTarget inside a mirrored keyframe: ours clamps, the written
    # expression does not -- the exporter's read-back check must say so
    text = ("PARAM $a = 95 RANGE 0 100\nSKILL S\nKEYFRAME 1\nsetTarget llj3 $a\nincreaseTarget llj3 20\n"
            "increaseTarget llj3 -20\nwait 0.1\nKEYFRAME 2 MIRROR 1\n")
    mod = load_text(text, "c.skill")
    assert mod.ok
    out = export_skl(mod)
    (d,) = [d for d in out.diagnostics if d.code == "X301"]
    assert "keyframe 2" in d.message and d.span.line == 2


@pytest.mark.parametrize("name", ["linear_wave.skill"])
def test_ours_to_xml_to_ours(fixtures, tmp_path, name, same_ir):
    mod = load_file(fixtures / name)
    out = fcp.export_fcp(mod)
    assert set(out.files) == {f"{s}.xml" for s in mod.skills}
    for n, t in out.files.items():
        (tmp_path / n).write_text(t)
    imp = fcp.import_behaviors([tmp_path])
    assert imp.ok, [d.render() for d in imp.diagnostics]
    back = load_text(imp.text, "back.skill")
    assert back.ok
    for skill, tpl in mod.skills.items():
        assert same_ir(tpl.compile(), back.skills[skill].compile()) is None, skill


def test_ours_to_xml_drops_scales_with_a_warning(fixtures, tmp_path, same_ir):
    mod = load_file(fixtures / "every_statement.skill")
    out = fcp.export_fcp(mod)
    assert {"X351", "X352"} <= {d.code for d in out.diagnostics}
    for n, t in out.files.items():
        (tmp_path / n).write_text(t)
    back = load_text(fcp.import_behaviors([tmp_path]).text)
    for skill, tpl in mod.skills.items():
        assert same_ir(tpl.compile(), back.skills[skill].compile(), scales=False) is None, skill
    assert back.skills["Sway_L"].compile().keyframes[0].scales == {}


def test_xml_to_ours_to_xml(fixtures, tmp_path, same_ir):
    imp = fcp.import_behaviors([fixtures / "fcp"])
    assert imp.ok
    ours = load_text(imp.text)
    out = fcp.export_fcp(ours)
    for n, t in out.files.items():
        (tmp_path / n).write_text(t)
    again = load_text(fcp.import_behaviors([tmp_path]).text)
    for skill, tpl in ours.skills.items():
        assert same_ir(tpl.compile(), again.skills[skill].compile()) is None, skill


def test_comments_survive_ours_to_skl_to_ours():
    text = ("# header\nSKILL A  # the skill\nLOOP  # again\nPARAM $x = 1 RANGE 0 2  # x param\n\n"
            "# before the keyframe\nKEYFRAME 1 LINEAR  # first\nsetTarget llj3 $x  # hip\nwait 0.1  # short\n")
    mod = load_text(text, "c.skill")
    out = export_skl(mod)
    back, sf = load_skl_text(out.text, "c.skl", out.values)
    again = write_skill(sf, back, out.values)
    for c in ("# header", "# the skill", "# again", "# x param", "# before the keyframe", "# first", "# hip",
              "# short"):
        assert c in out.text and c in again, c
    assert again.splitlines()[2:4] == ["SKILL A  # the skill", "LOOP  # again"]
