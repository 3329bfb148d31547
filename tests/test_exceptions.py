"""Every exception class of skilldsl survives pickling with its fields.

Worker processes (the optimiser's pool, a Dask worker, a user's multiprocessing.Pool around
`score_trial`) hand exceptions back pickled. One whose unpickling fails does not reach the
caller: a multiprocessing.Pool then hangs for ever, and concurrent.futures reports a broken
pool instead of the located error. Found with a Pool around an agent that refused to load."""

from __future__ import annotations

import importlib
import inspect
import pickle
import pkgutil

import pytest

import skilldsl
from skilldsl.diagnostics import error
from skilldsl.span import Span

SPAN = Span("a.skill", 3, 7)
DIAG = error("E120", "unknown joint 'llj9' for nao type 0", SPAN, "did you mean 'llj6'?")


def _examples():
    """(class, instance, fields that must survive) for each exception class skilldsl defines."""
    from skilldsl.expr import EvalError, UnboundParameter
    from skilldsl.graph.render import RenderError as GraphRenderError
    from skilldsl.graph.routing import NoRoute
    from skilldsl.optimize.harness import Interrupted, _Partial
    from skilldsl.tasks.score import ScoreSetupError
    return [
        (EvalError, EvalError("division by zero", SPAN), ("span",)),
        (UnboundParameter, UnboundParameter("lhip1", SPAN), ("name", "span")),
        (GraphRenderError, GraphRenderError(DIAG), ("diagnostic",)),
        (NoRoute, NoRoute(DIAG), ("diagnostic",)),
        (ScoreSetupError, ScoreSetupError([DIAG]), ("diagnostics",)),
        (Interrupted, Interrupted({"evaluations": 30}), ("result",)),
        (_Partial, _Partial({0: {"fitness": 1.0}}, "the executor broke"), ("done", "reason")),
    ]


def _defined_exception_classes():
    found = set()
    for mod in pkgutil.walk_packages(skilldsl.__path__, "skilldsl."):
        if mod.name.endswith("__main__"):
            continue
        m = importlib.import_module(mod.name)
        for _, obj in inspect.getmembers(m, inspect.isclass):
            if issubclass(obj, BaseException) and obj.__module__ == m.__name__:
                found.add(obj)
    return found


@pytest.mark.parametrize("cls, exc, fields", _examples(), ids=lambda v: getattr(v, "__name__", ""))
def test_round_trip_keeps_message_and_fields(cls, exc, fields):
    back = pickle.loads(pickle.dumps(exc))
    assert type(back) is cls
    assert str(back) == str(exc)
    for f in fields:
        assert getattr(back, f) == getattr(exc, f), f


def test_every_exception_with_its_own_constructor_is_covered():
    """A new exception class whose __init__ takes other arguments than a message needs a
    __reduce__ and a row above; plain message-only ones pickle as they are (checked here)."""
    covered = {cls for cls, _, _ in _examples()}
    for cls in _defined_exception_classes():
        if cls in covered:
            continue
        own_init = any("__init__" in vars(k) for k in cls.__mro__ if k.__module__.startswith("skilldsl"))
        assert not own_init, f"{cls.__module__}.{cls.__name__} has its own __init__: add it to _examples()"
        e = cls("a message")
        assert str(pickle.loads(pickle.dumps(e))) == "a message"
