"""The `skilldsl` command line. Subcommands live in skilldsl/commands/<name>.py, each with
`register(subparsers)`; this module only dispatches and maps outcomes to exit codes:
0 clean, 1 errors found, 2 usage or I/O error."""

from __future__ import annotations

import argparse
import importlib
import signal
import sys

# Each entry: a module under skilldsl.commands exposing register(subparsers).
COMMAND_MODULES = [
    "lang",       # lint, params, compile, fmt
    "sim",        # sim, render, view
    "graph",      # graph check/render/route, decouple
    "optimize",   # optimize, evaluate, compare-algorithms
    "interop",    # import, export (UT Austin Villa .skl, FC Portugal XML)
    "seeds",      # seedcheck
    "score",      # score (time to score, the paper's Table 3)
    "progression",  # progression (the paper's A0 -> A5 sequence)
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="skilldsl",
        description="Write humanoid robot skills as text, check them, and optimise them in simulation.",
        epilog="Exit codes: 0 clean, 1 errors found, 2 usage or I/O error. Docs: docs/cli.md")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"skilldsl.commands.{name}").register(sub)
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return f"skilldsl {version('skilldsl')}"
    except PackageNotFoundError:
        return "skilldsl (not installed)"


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:        # a usage error (already printed, exit 2), --help or --version (0)
        return e.code if isinstance(e.code, int) else 2
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    previous = _stop_on_sigterm()
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _sigterm(signum, frame):
    raise KeyboardInterrupt


def _stop_on_sigterm():
    """SIGTERM (`kill`, a batch scheduler's preemption, a container's stop) stops a command as
    Ctrl-C does: what finished is kept and the resume command printed, instead of dying with the
    signal. Returns the previous handler (None where one cannot be installed: not the main
    thread)."""
    try:
        return signal.signal(signal.SIGTERM, _sigterm)
    except ValueError:
        return None


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
