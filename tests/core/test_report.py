"""The commands' one place for their own messages and colour."""

import io

from skilldsl.commands.report import fail, use_color


def test_fail_prints_one_line_and_returns_the_code(capsys):
    assert fail("no such file") == 2 and fail("x", 1) == 1
    assert capsys.readouterr().err == "skilldsl: no such file\nskilldsl: x\n"


def test_color_only_on_a_terminal():
    class Tty(io.StringIO):
        def isatty(self):
            return True
    assert use_color(Tty()) and not use_color(io.StringIO()) and not use_color(object())
