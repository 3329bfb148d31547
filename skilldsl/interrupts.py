"""A stop asked for by a signal (Ctrl-C, SIGTERM), remembered until a safe point sees it.

The command line's handlers raise KeyboardInterrupt at once, as Python's own Ctrl-C handler
does. But Python cannot deliver an exception raised while it runs a finaliser or a weakref
callback (matplotlib frees its transforms that way while a curve is drawn, and a garbage
collection can run one at any moment): it prints "Exception ignored in ..." and goes on, and the
stop is lost. So the handlers also set a flag here, and the loops that run long work (the
optimiser's dispatch and each generation, a score run's trials) call `check()`, which raises
KeyboardInterrupt again while the flag is set. Code that never installs the handlers (the Python
API) never sets the flag, and `check()` costs one global read.
"""

from __future__ import annotations

_requested = False


def request() -> None:
    """A stop was asked for (called by the signal handlers)."""
    global _requested
    _requested = True


def requested() -> bool:
    return _requested


def clear() -> None:
    global _requested
    _requested = False


def check() -> None:
    """Raise KeyboardInterrupt if a stop was asked for and not yet seen through to the end."""
    if _requested:
        raise KeyboardInterrupt
