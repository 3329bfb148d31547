"""DaskExecutor without a cluster: a stand-in client whose futures we settle by hand. (The real
scheduler and workers are in test_dask_cluster.py, `pytest -m slow`.)"""

from concurrent.futures import BrokenExecutor, CancelledError, Future

import pytest

from skilldsl.optimize import ExecutorHandle, RunError, optimize
from skilldsl.optimize.executors import DaskExecutor
from skilldsl.tasks.quadratic import NoisyQuadratic


class FakeClientExecutor:
    """What Client.get_executor returns: submit -> a concurrent.futures.Future, settled later
    (or at once: run=True), or cancelled as Dask does when the scheduler connection is lost."""

    def __init__(self, run=True, cancel_after=None, submit_error=None):
        self.run, self.cancel_after, self.submit_error = run, cancel_after, submit_error
        self.futures, self.shut = [], None

    def submit(self, fn, *args, **kwargs):
        if self.submit_error:
            raise self.submit_error
        f = Future()
        self.futures.append(f)
        if self.cancel_after is not None and len(self.futures) > self.cancel_after:
            f.cancel()
            f.set_running_or_notify_cancel()
        elif self.run:
            f.set_result(fn(*args, **kwargs))
        return f

    def shutdown(self, wait=True):
        self.shut = wait
        raise OSError("the client is closed")        # a lost scheduler: closing must still work


class FakeClient:
    def __init__(self, inner):
        self.inner, self.kwargs = inner, None

    def get_executor(self, **kwargs):
        self.kwargs = kwargs
        return self.inner


def test_results_and_errors_are_relayed_and_calls_are_impure():
    client = FakeClient(FakeClientExecutor(run=False))
    ex = DaskExecutor(client)
    assert client.kwargs == {"pure": False}
    a, b = ex.submit(abs, -2), ex.submit(abs, -3)
    inner_a, inner_b = client.inner.futures
    inner_a.set_result(2)
    inner_b.set_exception(ValueError("a failed evaluation call"))
    assert a.result(timeout=1) == 2
    with pytest.raises(ValueError):
        b.result(timeout=1)
    ex.shutdown(wait=False, cancel_futures=True)      # swallows the client's error
    assert client.inner.shut is False


def test_a_future_dask_cancelled_breaks_the_executor_one_we_cancelled_does_not():
    client = FakeClient(FakeClientExecutor(run=False))
    ex = DaskExecutor(client)
    lost, raised, ours = ex.submit(abs, 1), ex.submit(abs, 2), ex.submit(abs, 3)
    inner_lost, inner_raised, inner_ours = client.inner.futures
    inner_lost.cancel()                                # Dask: "scheduler-connection-lost"
    inner_raised.set_exception(CancelledError("cancelled for reason: scheduler-connection-lost"))
    with pytest.raises(BrokenExecutor, match="lost its connection to the scheduler"):
        lost.result(timeout=1)
    with pytest.raises(BrokenExecutor):
        raised.result(timeout=1)
    assert ours.cancel() and inner_ours.cancelled()   # the caller's cancel reaches Dask
    with pytest.raises(CancelledError):
        ours.result(timeout=1)


def test_a_client_that_cannot_submit_breaks_the_executor():
    with pytest.raises(BrokenExecutor, match="cannot submit"):
        DaskExecutor(FakeClient(FakeClientExecutor(submit_error=OSError("closed")))).submit(abs, 1)
    with pytest.raises(RuntimeError):                 # shut down by its owner: not "broken"
        DaskExecutor(FakeClient(FakeClientExecutor(submit_error=RuntimeError("shut down")))).submit(abs, 1)


def test_the_harness_stops_for_resume_instead_of_scoring_cancelled_evaluations(tmp_path):
    """Before DaskExecutor, a lost scheduler's cancelled futures were scored as failed evaluations
    (penalties) and the run went on with them."""
    task = NoisyQuadratic(n=3)
    inner = FakeClientExecutor(cancel_after=14)       # the seed's 10 runs, then part of generation 1
    with pytest.raises(RunError, match="lost its connection to the scheduler"):
        optimize(task, task.space(), budget=48, popsize=4, avg=2, seed=1,
                 executor=ExecutorHandle(DaskExecutor(FakeClient(inner)), 2, "fake dask"), out=tmp_path / "r")
    log = (tmp_path / "r" / "evaluations.jsonl").read_text()
    assert log.count("\n") == 10 and '"error"' not in log
    resumed = optimize(task, task.space(), budget=48, popsize=4, avg=2, seed=1, workers=1, out=tmp_path / "r",
                       resume=True)
    ref = optimize(task, task.space(), budget=48, popsize=4, avg=2, seed=1, workers=1)
    assert resumed.params == ref.params and resumed.summary["final"] == ref.summary["final"]
    assert resumed.summary["failed_evaluations"] == 0
