"""Where the shipped grammars and the standard library live, through the installed package."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def grammar_text(name: str) -> str:
    """The text of grammar/<name>.lark as installed with the package."""
    return resources.files("skilldsl.grammar").joinpath(f"{name}.lark").read_text(encoding="utf-8")


def library_path(*parts: str) -> Path:
    """A path inside the installed standard library (library/ in the source tree)."""
    root = resources.files("skilldsl.library")
    return Path(str(root.joinpath(*parts)))
