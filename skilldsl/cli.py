"""The `skilldsl` command line. Subcommands live in skilldsl/commands/<name>.py, each with
`register(subparsers)`; this module only dispatches and maps outcomes to exit codes:
0 clean, 1 errors found, 2 usage or I/O error."""

from __future__ import annotations

import argparse
import importlib
import signal
import sys

from . import interrupts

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
    interrupts.clear()
    previous = _stop_on_signals()
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        interrupts.clear()


def _stop(signum, frame):
    interrupts.request()        # remembered: a KeyboardInterrupt raised inside a finaliser is lost
    raise KeyboardInterrupt


def _stop_on_signals() -> dict:
    """SIGTERM (`kill`, a batch scheduler's preemption, a container's stop) stops a command as
    Ctrl-C does: what finished is kept and the resume command printed, instead of dying with the
    signal. Both also set skilldsl.interrupts' flag, which the long loops check. Returns the
    previous handlers (none where they cannot be installed: not the main thread)."""
    previous = {}
    for signum in (signal.SIGINT, signal.SIGTERM):
        if signum == signal.SIGINT and signal.getsignal(signum) is not signal.default_int_handler:
            continue            # Ctrl-C ignored (a background job) or handled by an embedding program
        try:
            previous[signum] = signal.signal(signum, _stop)
        except ValueError:
            pass
    return previous


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
