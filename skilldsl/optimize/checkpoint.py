"""A run's checkpoint: data only (JSON), never code.

A run folder can come from anywhere (a colleague, a cluster, the internet), so its checkpoint
must not be able to run code when loaded. `checkpoint.json` holds only numbers, strings, lists
and dicts, and is checked field by field before use; a file that does not have the shape of a
skilldsl checkpoint is refused with a message naming the field.

The algorithm's state (pycma's CMAEvolutionStrategy and the baselines) is not stored at all: it
is rebuilt deterministically. Every algorithm is a function of its seed and of the fitnesses it
was told, so the checkpoint keeps the fitness vector told after each generation (`told`) and a
digest of the candidates each generation asked (`asked`). On resume the harness makes a fresh
algorithm and replays ask/tell generation by generation, checking every digest. Where the
replay asks other candidates (another machine's LAPACK signs its eigenvectors otherwise, so pycma
samples other points of the same distribution), the harness tells the algorithm the candidates
the run evaluated, from its evaluation log, and records that under `replays`
(harness.RecordedCandidates); without them the checkpoint is refused.

Checkpoints of older versions (`checkpoint.pkl`, a pickle) are never unpickled: they are refused
with a message saying why.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np

CHECKPOINT = "checkpoint.json"
LEGACY_CHECKPOINT = "checkpoint.pkl"
FORMAT = 2
MAX_BYTES = 256 * 2**20          # a checkpoint of the paper's 15,000-simulation run is well under 1 MB


class CheckpointError(Exception):
    """The file is not a checkpoint this version can continue (the message says which field)."""


def digest(xs) -> str:
    """A short digest of one generation's candidates (unit-box vectors)."""
    a = np.ascontiguousarray(np.asarray([np.asarray(x, dtype=float) for x in xs], dtype=np.float64))
    return hashlib.sha256(a.tobytes()).hexdigest()[:32]


def legacy_message(path: Path) -> str:
    return (f"{path}: this is a checkpoint of an older skilldsl, saved with Python's pickle; a pickle can "
            f"run code when loaded, so skilldsl no longer reads it (it was not opened). Start the run again "
            f"with another --out; the folder's other files are left as they are")


def _clean(o):
    """JSON-safe: non-finite floats become null, numpy scalars plain numbers, tuples lists."""
    if isinstance(o, (np.floating, np.integer)):
        o = o.item()
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {str(k): _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple, np.ndarray)):
        return [_clean(v) for v in o]
    if o is None or isinstance(o, (bool, int, str)):
        return o
    return str(o)


def save(path: Path, state: dict) -> None:
    """Write `state` atomically (temp file, fsync, os.replace)."""
    for g, fs in enumerate(state["told"]):
        if not all(isinstance(f, float) and math.isfinite(f) for f in fs):
            raise ValueError(f"generation {g + 1}: fitnesses told to the algorithm must be finite")
    text = json.dumps(_clean(state), allow_nan=False, separators=(",", ":"))
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


# --- loading: every field checked ------------------------------------------------------------

def _num(v, allow_none=False):
    if v is None and allow_none:
        return True
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _int(v, lo=0, hi=None):
    return isinstance(v, int) and not isinstance(v, bool) and v >= lo and (hi is None or v <= hi)


def _result(r) -> bool:
    return (isinstance(r, dict) and _num(r.get("fitness"), allow_none=True) and _num(r.get("wall", 0.0))
            and isinstance(r.get("info", {}), dict) and (r.get("error") is None or isinstance(r.get("error"), str)))


def _stats(s) -> bool:
    """A re-evaluation's figures: numbers (or null) only, and per-run rows of numbers and flags."""
    if not (isinstance(s, dict) and _num(s.get("mean"), allow_none=True) and _int(s.get("runs"))):
        return False
    for k, v in s.items():
        if k == "per_run_gait":
            if not (isinstance(v, list) and all(isinstance(r, dict) and all(
                    x is None or isinstance(x, bool) or _num(x) for x in r.values()) for r in v)):
                return False
        elif k == "run_fitness":          # each run's fitness, for a paired comparison (null: none)
            if not (isinstance(v, list) and len(v) == s["runs"] and all(_num(x, allow_none=True) for x in v)):
                return False
        elif not (v is None or _num(v)):
            return False
    return True


def load(path: Path) -> dict:
    """The checked state in `path`; CheckpointError with the reason when it is not one."""
    def bad(why):
        return CheckpointError(f"{path}: not a usable skilldsl checkpoint: {why}")
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise bad(f"{size} bytes is far more than a checkpoint holds")
        state = json.loads(path.read_text(encoding="utf-8"))
    except CheckpointError:
        raise
    except OSError as e:
        raise CheckpointError(f"{path}: cannot read the checkpoint ({e.strerror or e})") from None
    except (ValueError, UnicodeDecodeError, RecursionError) as e:
        raise bad(f"not valid JSON ({type(e).__name__}: {str(e)[:120]})") from None
    if not isinstance(state, dict):
        raise bad("the top level is not an object")
    if state.get("format") != FORMAT:
        raise bad(f"format {state.get('format')!r}, expected {FORMAT}")
    need = {"config": dict, "gen": int, "evals": int, "curve": list, "partial": dict, "wall": (int, float),
            "failed": int, "log_bytes": int, "log_sha256": str, "phase": str, "told": list, "asked": list}
    for k, t in need.items():
        if k not in state:
            raise bad(f"field '{k}' is missing")
        if not isinstance(state[k], t) or isinstance(state[k], bool):
            raise bad(f"field '{k}' has the wrong type ({type(state[k]).__name__})")
    cfg = state["config"]
    gens = cfg.get("generations")
    if not _int(gens, 1):
        raise bad("config.generations must be a whole number >= 1")
    if not (_int(state["gen"], 0, gens) and _int(state["evals"]) and _int(state["failed"]) and _int(state["log_bytes"])):
        raise bad("gen, evals, failed and log_bytes must be whole numbers >= 0 (gen at most the planned generations)")
    if state["phase"] not in ("seed", "search", "select", "final", "done"):
        raise bad(f"phase {state['phase']!r} is not one of seed, search, select, final, done")
    if not (len(state["told"]) == len(state["asked"]) == state["gen"] == len(state["curve"])):
        raise bad("told, asked and curve must hold one entry per finished generation")
    pop = cfg.get("popsize")
    for g, fs in enumerate(state["told"]):
        if not (isinstance(fs, list) and len(fs) == pop and all(_num(f) for f in fs)):
            raise bad(f"told[{g}] must be {pop} finite numbers")
        state["told"][g] = [float(f) for f in fs]
    if not all(isinstance(a, str) and len(a) == 32 for a in state["asked"]):
        raise bad("asked must hold one 32-character digest per generation")
    need_row = ("generation", "evaluations", "best", "best_stderr", "mean", "mean_stderr", "best_so_far")
    for g, r in enumerate(state["curve"]):
        if not (isinstance(r, dict) and all(_num(r.get(k)) for k in need_row)
                and all(v is None or _num(v) for v in r.values())):
            raise bad(f"curve[{g}] must be an object of numbers ({', '.join(need_row)} finite)")
    for k in ("seed_eval", "final"):
        if state.get(k) is not None and not _stats(state[k]):
            raise bad(f"'{k}' must be null or an object with mean and runs")
    _check_selection(state, bad)
    replays = state.get("replays", [])
    if not (isinstance(replays, list) and len(replays) <= 1000
            and all(isinstance(r, dict) and r and all(_num(v) for v in r.values()) for r in replays)):
        raise bad("replays must be a list of objects of numbers (one per resume that replayed recorded candidates)")
    partial = {}
    for phase, done in state["partial"].items():
        if phase not in ("seed", "search", "select", "final") or not isinstance(done, dict):
            raise bad(f"partial.{phase} is not a phase's finished evaluations")
        fixed = {}
        for i, r in done.items():
            if not (isinstance(i, str) and i.isdigit() and _result(r)):
                raise bad(f"partial.{phase}[{i!r}] is not an evaluation result")
            fixed[int(i)] = r
        partial[phase] = fixed
    state["partial"] = partial
    if not _num(state["wall"]):
        raise bad("wall must be a finite number")
    if not _int(state.get("timed_out", 0)):
        raise bad("timed_out must be a whole number >= 0")
    if not isinstance(state.get("seed_reference", False), bool):
        raise bad("seed_reference must be true or false")
    if not _int(state.get("reference_evals", 0)):
        raise bad("reference_evals must be a whole number >= 0")
    return state


def _check_selection(state: dict, bad) -> None:
    """The finalists' selection (optional): a pool of labelled parameter sets of the run's own
    parameters, their re-evaluations (one per finished finalist) and the chosen index."""
    if "selection_pool" not in state:
        for k in ("selection", "chosen"):
            if state.get(k) is not None:
                raise bad(f"'{k}' without a selection_pool")
        return
    names = [p.get("name") for p in state["config"].get("params") or [] if isinstance(p, dict)]
    pool = state["selection_pool"]
    if not (isinstance(pool, list) and 1 <= len(pool) <= 1000):
        raise bad("selection_pool must be a list of 1 to 1000 finalists")
    for i, f in enumerate(pool):
        if not (isinstance(f, dict) and isinstance(f.get("label"), str) and len(f["label"]) <= 200
                and isinstance(f.get("values"), dict) and sorted(f["values"]) == sorted(names)
                and all(_num(v) for v in f["values"].values()) and isinstance(f.get("seed", False), bool)
                and set(f) <= {"label", "values", "seed"}):
            raise bad(f"selection_pool[{i}] must be a label and a value for each of the run's parameters")
    sel = state.get("selection")
    if not (isinstance(sel, list) and len(sel) <= len(pool)):
        raise bad("selection must list at most one re-evaluation per finalist")
    for i, r in enumerate(sel):
        rest = {k: v for k, v in r.items() if k not in ("label", "ok", "seed")} if isinstance(r, dict) else None
        if not (rest is not None and isinstance(r.get("label"), str) and isinstance(r.get("ok"), bool)
                and isinstance(r.get("seed"), bool) and _stats(rest)):
            raise bad(f"selection[{i}] must be a finalist's re-evaluation (label, ok, seed and figures)")
    chosen = state.get("chosen")
    if chosen is not None and not (_int(chosen, 0, len(pool) - 1) and len(sel) == len(pool)):
        raise bad("chosen must be the index of a finalist, after every finalist was re-evaluated")
