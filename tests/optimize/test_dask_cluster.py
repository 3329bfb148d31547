"""Distributed evaluation on a real Dask cluster (slow; `pytest -m slow tests/optimize/test_dask_cluster.py`).

A scheduler and two workers are started as separate processes with the `dask scheduler` /
`dask worker` commands on 127.0.0.1 (free ports through a scheduler file, --nthreads 1, a temp
folder), and `skilldsl optimize ... --dask tcp://127.0.0.1:PORT` runs against them in its own
process. Its run folder must equal a serial run's (`--workers 1`) with the same seed, also when
one worker is SIGKILLed in the middle of a generation, with every evaluation logged and counted
exactly once; a SIGKILLed scheduler must stop the run for --resume (on a new cluster, to the
same end) without scoring anything as failed. Every process is torn down, every wait is bounded.
The test task (dask_testtask.py, on the workers' PYTHONPATH) sleeps and leaves marker files so
that the kills land inside an evaluation.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow
pytest.importorskip("distributed")

from skilldsl.optimize import derive_seed  # noqa: E402
from skilldsl.resources import library_path  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import dask_testtask  # noqa: E402

sys.path.remove(str(HERE))

KICK = str(library_path("skills", "kick.skill"))
START_S, RUN_S = 90, 240          # bounds: cluster start-up, one optimisation
REEVAL_RUNS = 10                  # the harness re-evaluates the seed and the answer 10 times each


def _dask_cmd() -> list[str]:
    exe = Path(sys.executable).parent / "dask"
    if exe.exists():
        return [str(exe)]
    found = shutil.which("dask")
    if not found:
        pytest.skip("the `dask` command is not installed")
    return [found]


def _env(**extra) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(HERE)] + [p for p in [env.get("PYTHONPATH")] if p])
    for k in ("SKILLDSL_TEST_SLEEP", "SKILLDSL_TEST_MARKS"):
        env.pop(k, None)
    env.update({k: str(v) for k, v in extra.items()})
    return env


def _stop(proc: subprocess.Popen) -> None:
    """SIGTERM the process group this test started, SIGKILL it if it lingers."""
    for sig, wait_s in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
        if proc.poll() is not None:
            break
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            continue
    for fh in getattr(proc, "_logs", ()):
        fh.close()


def _spawn(args, folder: Path, name: str, env: dict) -> subprocess.Popen:
    out = open(folder / f"{name}.log", "wb")
    proc = subprocess.Popen(args, cwd=folder, env=env, stdout=out, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True)
    proc._logs = [out]
    return proc


def _logs(folder: Path) -> str:
    return "\n".join(f"--- {p.name}\n{p.read_text(errors='replace')[-3000:]}" for p in sorted(folder.glob("*.log")))


class Cluster:
    def __init__(self, address: str, scheduler: subprocess.Popen, workers: dict[int, subprocess.Popen], folder: Path):
        self.address, self.scheduler, self.workers, self.folder = address, scheduler, workers, folder


@contextmanager
def dask_cluster(folder: Path, n_workers: int = 2, **worker_env):
    """A scheduler and `n_workers` single-threaded workers (no nanny: a killed worker stays dead)."""
    from distributed import Client
    folder.mkdir(parents=True, exist_ok=True)
    dask = _dask_cmd()
    procs = []
    try:
        sched_file = folder / "scheduler.json"
        procs.append(_spawn(dask + ["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                    "--scheduler-file", str(sched_file), "--idle-timeout", "900s"],
                            folder, "scheduler", _env()))
        deadline = time.monotonic() + START_S
        address = None
        while address is None:
            if procs[0].poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"the Dask scheduler did not start\n{_logs(folder)}")
            try:
                address = json.loads(sched_file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        assert address.startswith("tcp://127.0.0.1:")
        workers = []
        for i in range(n_workers):
            workers.append(_spawn(dask + ["worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                          "--host", "127.0.0.1", "--name", f"w{i}", "--memory-limit", "0",
                                          "--death-timeout", "60", "--local-directory", str(folder / f"w{i}")],
                                  folder, f"worker{i}", _env(**worker_env)))
            procs.append(workers[-1])
        with Client(address, timeout=30) as client:
            try:
                client.wait_for_workers(n_workers, timeout=START_S)
            except Exception:  # noqa: BLE001 - reported with the processes' logs
                pytest.fail(f"the Dask workers did not connect\n{_logs(folder)}")
            pids = set(client.run(os.getpid).values())
        assert pids == {w.pid for w in workers}, "a `dask worker --no-nanny` process is the worker itself"
        yield Cluster(address, procs[0], {w.pid: w for w in workers}, folder)
    finally:
        for p in reversed(procs):
            _stop(p)


def _optimize_argv(out: Path, *extra, task=dask_testtask.NAME, skill="Any", budget=24, popsize=4, avg=2,
                   seed=3, algo="cma", skillfile=KICK):
    """`skilldsl optimize` (the CLI's main, with the test task registered) in its own process;
    the test task does not read the skill file, but the CLI wants one that exists."""
    return [sys.executable, "-c", dask_testtask.CLI, "optimize", skillfile, "--skill", skill, "--task", task,
            "--algo", algo, "--budget", str(budget), "--popsize", str(popsize), "--avg", str(avg),
            "--seed", str(seed), "--quiet", "--out", str(out), *extra]


def _run(argv, cwd: Path, timeout=RUN_S, **env):
    p = subprocess.run(argv, cwd=cwd, env=_env(**env), capture_output=True, text=True, timeout=timeout)
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p


def _folder(out: Path) -> dict:
    """A run folder's results, without what may differ between executors (wall times, the executor)."""
    s = json.loads((out / "summary.json").read_text())
    for k in ("wall_seconds", "executor"):
        s.pop(k)
    log = [json.loads(line) for line in (out / "evaluations.jsonl").read_text().splitlines()]
    for r in log:
        r.pop("wall")
    with open(out / "curve.csv", newline="") as fh:
        curve = [{k: v for k, v in row.items() if k != "wall_seconds"} for row in csv.DictReader(fh)]
    return {"summary": s, "log": log, "curve": curve, "best_params": (out / "best_params.toml").read_text()}


def _assert_counted_once(res: dict, budget: int, popsize: int, avg: int) -> None:
    """Every planned evaluation appears in the log exactly once, and the budget accounting agrees."""
    log, s = res["log"], res["summary"]
    gens = budget // (popsize * avg)
    search = [(r["gen"], r["cand"], r["run"]) for r in log if r["phase"] == "search"]
    assert sorted(search) == [(g, c, r) for g in range(gens) for c in range(popsize) for r in range(avg)]
    for phase in ("seed", "final"):
        assert sorted(r["run"] for r in log if r["phase"] == phase) == list(range(REEVAL_RUNS))
    assert len(log) == gens * popsize * avg + 2 * REEVAL_RUNS
    # every evaluation its own seed, except that the seed's re-evaluation shares the final one's
    # (a paired comparison)
    own = [r for r in log if r["phase"] != "seed"]
    assert len({r["seed"] for r in own}) == len(own)
    assert ({r["run"]: r["seed"] for r in log if r["phase"] == "seed"}
            == {r["run"]: r["seed"] for r in log if r["phase"] == "final"})
    assert s["evaluations"] == gens * popsize * avg and s["generations"] == s["planned_generations"] == gens
    errors = [r["error"] for r in log if "error" in r]
    assert s["failed_evaluations"] == 0 and not errors, errors[:3]
    assert s["final"]["runs"] == s["seed_fitness"]["runs"] == REEVAL_RUNS
    assert [int(row["evaluations"]) for row in res["curve"]] == [popsize * avg * (g + 1) for g in range(gens)]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    with dask_cluster(tmp_path_factory.mktemp("dask")) as c:
        yield c


def test_cli_on_a_dask_cluster_equals_a_serial_run(cluster, tmp_path):
    _run(_optimize_argv(tmp_path / "serial", "--workers", "1"), tmp_path)
    _run(_optimize_argv(tmp_path / "dask", "--dask", cluster.address), tmp_path)
    dasked, serial = _folder(tmp_path / "dask"), _folder(tmp_path / "serial")
    assert dasked == serial
    _assert_counted_once(dasked, 24, 4, 2)
    assert json.loads((tmp_path / "dask" / "summary.json").read_text())["executor"] == \
        f"dask {cluster.address} (2 worker threads)"


def test_a_simulated_kick_on_a_dask_cluster_equals_a_serial_run(cluster, tmp_path):
    """One tiny real-simulator run: the kick task (its simulations are short: about 3 s for all 22
    here, against about 20 s for walk_front), 2 kicks in the search + 2 x 10 re-evaluations."""
    kw = dict(task="kick", skill="Kick_L", budget=2, popsize=2, avg=1, seed=0)
    _run(_optimize_argv(tmp_path / "serial", "--workers", "1", skillfile=KICK, **kw), tmp_path)
    _run(_optimize_argv(tmp_path / "dask", "--dask", cluster.address, skillfile=KICK, **kw), tmp_path)
    dasked, serial = _folder(tmp_path / "dask"), _folder(tmp_path / "serial")
    assert dasked == serial
    _assert_counted_once(dasked, 2, 2, 1)
    assert "falls" in dasked["summary"]["final"]


def test_a_worker_killed_mid_generation_loses_and_repeats_nothing(tmp_path):
    """SIGKILL one of two workers while it evaluates a candidate of generation 2 of 3: the run
    finishes on the other, the killed evaluations are redone there, each is logged once, and
    the run folder equals a serial run's."""
    budget, popsize, avg, seed = 24, 4, 2, 3
    marks = tmp_path / "marks"
    marks.mkdir()
    _run(_optimize_argv(tmp_path / "serial", "--workers", "1", seed=seed), tmp_path)
    gen1 = {derive_seed(seed, 0, 1, c, r) for c in range(popsize) for r in range(avg)}
    with dask_cluster(tmp_path / "dask-cluster", SKILLDSL_TEST_SLEEP=0.3, SKILLDSL_TEST_MARKS=marks) as cl:
        argv = _optimize_argv(tmp_path / "dask", "--dask", cl.address, seed=seed)
        with open(tmp_path / "cli.log", "wb") as log:
            cli = subprocess.Popen(argv, cwd=tmp_path, env=_env(), stdout=log, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
            try:
                victim = killed_seed = None
                deadline = time.monotonic() + RUN_S
                while victim is None:        # wait for a worker to be inside a generation-2 evaluation
                    assert cli.poll() is None, f"the run ended before the kill\n{(tmp_path / 'cli.log').read_text()}"
                    assert time.monotonic() < deadline, "no generation-2 evaluation started"
                    for m in marks.glob("*.start"):
                        pid, s = (int(x) for x in m.stem.split("-"))
                        if s in gen1 and not (marks / f"{m.stem}.done").exists():
                            victim, killed_seed = pid, s
                            break
                    else:
                        time.sleep(0.01)
                assert victim in cl.workers
                os.kill(victim, signal.SIGKILL)
                assert cl.workers[victim].wait(timeout=10) == -signal.SIGKILL
                assert cli.wait(timeout=RUN_S) == 0, (tmp_path / "cli.log").read_text()
            finally:
                _stop(cli)
        survivor = next(pid for pid in cl.workers if pid != victim)
    # the kill landed mid-evaluation, and the other worker did that evaluation again
    assert not (marks / f"{victim}-{killed_seed}.done").exists()
    assert (marks / f"{survivor}-{killed_seed}.done").exists()
    done_by = {int(m.stem.split("-")[0]) for m in marks.glob("*.done")}
    assert done_by == {victim, survivor}              # both worked before the kill, one after it
    dasked = _folder(tmp_path / "dask")
    _assert_counted_once(dasked, budget, popsize, avg)
    assert [r for r in dasked["log"] if r["seed"] == killed_seed][0]["gen"] == 1
    assert dasked == _folder(tmp_path / "serial")


def test_a_lost_scheduler_stops_the_run_for_resume_and_scores_nothing(tmp_path):
    """SIGKILL the scheduler mid-generation: the client cancels every pending evaluation, which
    must stop the run (exit 2, a checkpoint, the resume command) rather than score them as failed;
    resuming on a new cluster ends exactly where the serial run does."""
    budget, popsize, avg, seed = 24, 4, 2, 3
    marks = tmp_path / "marks"
    marks.mkdir()
    _run(_optimize_argv(tmp_path / "serial", "--workers", "1", seed=seed), tmp_path)
    gen1 = {derive_seed(seed, 0, 1, c, r) for c in range(popsize) for r in range(avg)}
    out = tmp_path / "dask"
    with dask_cluster(tmp_path / "cluster1", SKILLDSL_TEST_SLEEP=0.3, SKILLDSL_TEST_MARKS=marks) as cl:
        cli = subprocess.Popen(_optimize_argv(out, "--dask", cl.address, seed=seed), cwd=tmp_path, env=_env(),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            deadline = time.monotonic() + RUN_S
            while not any(int(m.stem.split("-")[1]) in gen1 for m in marks.glob("*.done")):
                assert cli.poll() is None and time.monotonic() < deadline, "no generation-2 evaluation finished"
                time.sleep(0.01)
            os.kill(cl.scheduler.pid, signal.SIGKILL)
            stdout, stderr = cli.communicate(timeout=RUN_S)
        finally:
            _stop(cli)
    assert cli.returncode == 2, stderr
    assert "lost its connection to the scheduler" in stderr and "--resume" in stderr
    log = [json.loads(line) for line in (out / "evaluations.jsonl").read_text().splitlines()]
    assert not any("error" in r for r in log)                       # nothing scored as a failure
    assert sorted({r["gen"] for r in log if r["phase"] == "search"}) == [0]
    with dask_cluster(tmp_path / "cluster2") as cl:
        _run(_optimize_argv(out, "--dask", cl.address, "--resume", seed=seed), tmp_path)
    dasked = _folder(out)
    _assert_counted_once(dasked, budget, popsize, avg)
    assert dasked == _folder(tmp_path / "serial")
