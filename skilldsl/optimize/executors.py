"""Where evaluations run: any `concurrent.futures.Executor`.

- serial: in this process, one after another (`SerialExecutor`);
- a process pool (the default: all cores), workers started with "spawn" and ignoring Ctrl-C so
  that only the harness sees it and can checkpoint cleanly;
- Dask distributed (`pip install skilldsl[dask]`): a scheduler address (a cluster started by
  hand, or by dask-jobqueue on HTCondor/SLURM) or a LocalCluster of N worker processes.

Results do not depend on the executor: every evaluation's seed is fixed before it is submitted
and results are put back in submission order.

On Dask, a worker that dies (killed, pre-empted, out of memory) is Dask's business: the
scheduler gives its unfinished evaluations to other workers, and each future still completes
once, so nothing is lost or counted twice. Losing the scheduler is not: the client cancels every
pending future, and `DaskExecutor` turns that into `BrokenExecutor`, so the harness stops with a
checkpoint to resume from (on a new cluster) instead of scoring the cancelled evaluations as
failures.
"""

from __future__ import annotations

import os
import signal
from concurrent.futures import BrokenExecutor, CancelledError, Executor, Future, InvalidStateError


class SerialExecutor(Executor):
    """Runs each call at submit time, in this process."""

    def submit(self, fn, /, *args, **kwargs):
        f: Future = Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except Exception as e:  # noqa: BLE001 - handed to the caller through the future
            f.set_exception(e)
        return f

    def shutdown(self, wait=True, *, cancel_futures=False):
        pass


class DaskExecutor(Executor):
    """A Dask client as a concurrent.futures Executor (its ClientExecutor, impure calls) whose
    futures fail with BrokenExecutor when Dask cancels them without being asked to (the
    connection to the scheduler was lost) or the client cannot take work any more."""

    def __init__(self, client):
        self._client = client
        self._inner = client.get_executor(pure=False)     # pure: equal calls would share one key

    def submit(self, fn, /, *args, **kwargs):
        try:
            inner = self._inner.submit(fn, *args, **kwargs)
        except RuntimeError:          # shut down by its owner: the caller's mistake, as for any Executor
            raise
        except Exception as e:  # noqa: BLE001 - a closed client, a lost scheduler
            raise BrokenExecutor(f"the Dask client cannot submit ({type(e).__name__}: {e})") from e
        outer: Future = Future()

        def relay(f):
            try:
                if f.cancelled() or isinstance(f.exception(), CancelledError):
                    if not outer.cancelled():
                        outer.set_exception(BrokenExecutor(
                            "Dask cancelled an evaluation that was not cancelled here: the client lost "
                            "its connection to the scheduler"))
                elif f.exception() is not None:
                    outer.set_exception(f.exception())
                else:
                    outer.set_result(f.result())
            except InvalidStateError:  # the caller cancelled it meanwhile
                pass

        def cancel_inner(o):
            if o.cancelled():
                inner.cancel()

        outer.add_done_callback(cancel_inner)
        inner.add_done_callback(relay)
        return outer

    def shutdown(self, wait=True, *, cancel_futures=False):
        try:
            self._inner.shutdown(wait=wait and not cancel_futures)
        except Exception:  # noqa: BLE001 - a client that lost its scheduler cannot cancel; closing goes on
            pass


def _ignore_sigint():
    """Workers leave Ctrl-C and SIGTERM to the main process (sent to the whole process group,
    they would otherwise die mid-evaluation and break the pool): it stops the run, keeps what
    finished and shuts the pool down."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover
        return max(1, os.cpu_count() or 1)


class ExecutorHandle:
    """An executor, how many workers it has, a description, and how to close it."""

    def __init__(self, executor: Executor, workers: int, description: str, closers=()):
        self.executor, self.workers, self.description = executor, workers, description
        self._closers = list(closers)

    def close(self, cancel: bool = False):
        try:
            self.executor.shutdown(wait=not cancel, cancel_futures=cancel)
        except TypeError:  # executors without cancel_futures
            self.executor.shutdown(wait=not cancel)
        for c in self._closers:
            try:
                c()
            except Exception:  # noqa: BLE001 - closing must not mask results
                pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close(cancel=exc[0] is not None)


def make_executor(workers: int | None = None, *, dask: str | None = None, dask_local: int | None = None) -> ExecutorHandle:
    """workers=1: serial; workers=None: a process pool over all cores; dask / dask_local: Dask."""
    if dask or dask_local:
        try:
            from distributed import Client, LocalCluster
        except ImportError as e:
            raise RuntimeError("Dask is not installed: pip install 'skilldsl[dask]'") from e
        if dask:
            client = Client(dask)     # connect/reconnect timeout: Dask's distributed.comm.timeouts.connect (30 s)
            n = max(1, sum(client.nthreads().values()))      # every worker (scheduler_info may list only some)
            return ExecutorHandle(DaskExecutor(client), n, f"dask {dask} ({n} worker threads)", [client.close])
        cluster = LocalCluster(n_workers=int(dask_local), threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
        client = Client(cluster)
        return ExecutorHandle(DaskExecutor(client), int(dask_local), f"dask LocalCluster ({dask_local} workers)",
                              [client.close, cluster.close])
    n = default_workers() if workers is None else int(workers)
    if n <= 1:
        return ExecutorHandle(SerialExecutor(), 1, "serial")
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    pool = ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("spawn"), initializer=_ignore_sigint)
    return ExecutorHandle(pool, n, f"process pool ({n} workers)")
