"""The skill language front end: parse, check, and build skill templates.

    from skilldsl.lang import load_file
    mod = load_file("walk.skill", params=["walk.toml"])
    mod.diagnostics          # list of Diagnostic (nothing is raised for mistakes in the text)
    mod.skills["WalkFront_S"].compile()      # CompiledSkill at the defaults (or parameter files)
    mod.params               # ParamSpace of all the file's skills

The package imports nothing until a name is used (the functions live in skilldsl.lang.load), so
importing one of its modules (skilldsl.lang.ast, .parser, .checker) never pulls in the others.
"""

from __future__ import annotations

_NAMES = {"Module": "load", "load_text": "load", "load_file": "load", "load_paths": "load", "expand": "load",
          "check_tree": "checker", "parse_text": "parser"}

__all__ = list(_NAMES)


def __getattr__(name: str):
    if name in _NAMES:
        from importlib import import_module
        return getattr(import_module(f".{_NAMES[name]}", __name__), name)
    raise AttributeError(f"module 'skilldsl.lang' has no attribute {name!r}")
