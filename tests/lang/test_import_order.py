"""skilldsl.lang imports nothing eagerly: a module of the front end can be imported on its own
(no import cycles through the package's __init__), and the package's functions load on use."""

import subprocess
import sys


def _modules_after(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", code + "\nimport sys\nprint(' '.join(sorted(sys.modules)))"],
                         capture_output=True, text=True, check=True).stdout.split()
    return {m for m in out if m.startswith("skilldsl.")}


def test_a_front_end_module_imports_alone():
    mods = _modules_after("import skilldsl.lang.ast")
    assert "skilldsl.lang.ast" in mods
    assert not {"skilldsl.lang.parser", "skilldsl.lang.checker", "skilldsl.lang.load"} & mods


def test_the_package_functions_load_on_use():
    from skilldsl.lang import Module, load_text
    mod = load_text("SKILL A\nKEYFRAME 1\nsetTarget llj3 20\nwait 0.1\n")
    assert isinstance(mod, Module) and mod.ok and "A" in mod.skills
