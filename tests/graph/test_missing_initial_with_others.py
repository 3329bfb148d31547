"""An agent with no INITIAL line and other errors: every error reported, sorted, no traceback (the
G104 diagnostic's file was a Path where the others' are strings, and sorting them raised)."""

from skilldsl.cli import main


def test_no_initial_and_a_confined_behaviour_file(tmp_path, capsys):
    agent = tmp_path / "a.agent"
    agent.write_text('AGENT a\nUSE Stand\nBEHAVIOUR DriveBallToGoal WITH "../elsewhere.toml"\nStand -> Stand\n')
    rc = main(["graph", "check", str(agent)])
    out = capsys.readouterr()
    text = out.out + out.err
    assert "Traceback" not in text
    assert "G104" in text and "G005" in text
    assert rc == 1
