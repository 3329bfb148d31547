"""`skilldsl seedcheck`: the seed skills' acceptance criteria over seeded noisy runs
(skilldsl.tasks.seeds; docs/skills.md records what it prints)."""

from __future__ import annotations

import argparse

from .argtypes import SEED, whole


def _run(args) -> int:
    from ..tasks.seeds import cmd_seedcheck
    return cmd_seedcheck(args)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("seedcheck", help="measure the seed skills' acceptance criteria (docs/skills.md)")
    p.add_argument("--runs", type=whole(1), default=10, help="noisy runs per skill (default 10)")
    p.add_argument("--first-seed", type=SEED, default=0, help="seeds FIRST .. FIRST+RUNS-1 (default 0)")
    p.add_argument("--skill", action="append", metavar="NAME", help="only this skill (repeatable; default: all)")
    p.add_argument("--robot-type", type=int, choices=range(5), default=0, help="robot type 0-4 (default 0)")
    p.add_argument("--no-noise", action="store_true", help="deterministic runs (the seed then does nothing)")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default text)")
    p.set_defaults(func=_run)
