"""compare-algorithms: the five algorithms at one equal budget over R repetitions (the paper's
Figure 3(a) and 3(c)), and CMA-ES over population x averaging configurations (Figure 3(b)).

Every run is an ordinary run folder under OUT/<algo>/rep<r> (OUT/configs/<P>x<A>/rep<r>); a
finished run found there is reused and an interrupted one resumed, so re-running the same
command after Ctrl-C loses nothing.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .algorithms import PAPER_CONFIGS
from .harness import CHECKPOINT, LEGACY_CHECKPOINT, Interrupted, RunError, optimize

DEFAULT_CONFIGS = ((30, 1), (30, 2), (30, 5), (30, 10), (15, 5), (15, 10))


def scaled_config(algo: str, budget: int, popsize=None, avg=None, min_generations: int = 5) -> tuple[int, int]:
    """The paper's (popsize, avg) for `algo`, shrunk until the budget allows `min_generations`."""
    p, a = PAPER_CONFIGS.get(algo, (30, 10))
    if algo == "rwg":
        p = 20        # guesses are independent: batching 20 per generation changes nothing but speed
    p, a = popsize or p, avg or a
    while p * a * min_generations > budget and p > 4 and popsize is None:
        p = max(4, p // 2)
    while p * a * min_generations > budget and a > 1 and avg is None:
        a = max(1, a // 2)
    return p, a


def parse_configs(text: str, budget: int, skipped: list | None = None) -> list[tuple[int, int]]:
    """POPSIZExAVG pairs (or the paper's six for "default") that fit the budget; the ones that
    do not are appended to `skipped` as (popsize, avg) so the caller can say so."""
    if text in (None, "default"):
        pairs = list(DEFAULT_CONFIGS)
    else:
        pairs = []
        for part in text.split(","):
            try:
                p, a = (int(v) for v in part.lower().split("x"))
            except ValueError:
                raise ValueError(f"--configs: '{part}' is not POPSIZExAVG (e.g. 30x10)") from None
            if p < 2 or a < 1:
                raise ValueError(f"--configs: '{part}': CMA-ES needs a population of at least 2 and at least "
                                 f"1 averaging run")
            pairs.append((p, a))
    ok = [(p, a) for p, a in pairs if budget // (p * a) >= 1]
    if skipped is not None:
        skipped.extend(pa for pa in pairs if pa not in ok)
    if not ok:
        smallest = min(p * a for p, a in pairs)
        raise ValueError(f"--configs: no configuration fits the budget {budget} "
                         f"(the smallest needs {smallest} simulations for one generation)")
    return ok


def _run(task, space, out: Path, **kw):
    s = out / "summary.json"
    if s.exists() and (out / CHECKPOINT).exists():
        try:
            summ = json.loads(s.read_text())
        except (OSError, ValueError) as e:
            raise RunError(f"{s}: cannot read it ({e}); move the folder away to run it again") from None
        if not summ.get("interrupted") and summ.get("final"):
            _same_run(out, summ, task, kw)
            return summ, _read_curve(out / "curve.csv")
    # a run's checkpoint is the first file it writes: a folder without one is not ours to touch
    # (the harness refuses it and names what is there); an old pickle checkpoint is refused unread
    resume = (out / CHECKPOINT).exists() or (out / LEGACY_CHECKPOINT).exists()
    res = optimize(task, space, out=out, resume=resume, **kw)
    return res.summary, res.curve


def _same_run(out: Path, summ: dict, task, kw: dict) -> None:
    """A finished run is reused only if it is the run asked for: the same task (as its
    summary's task_config records it) and the same algorithm, budget, population, averaging
    and seed; else RunError naming what differs, as a resume would refuse it."""
    want = {"task_config": json.loads(json.dumps(task.describe())),
            **{k: kw[k] for k in ("algo", "budget", "popsize", "avg", "seed") if k in kw}}
    differs = [k for k, v in want.items() if k in summ and summ[k] != v]
    if "task_config" in differs:
        got = summ["task_config"] if isinstance(summ["task_config"], dict) else {}
        keys = sorted(k for k in set(got) | set(want["task_config"]) if got.get(k) != want["task_config"].get(k))
        differs = [f"task_config ({', '.join(keys)})" if k == "task_config" else k for k in differs]
    if differs:
        raise RunError(f"{out}: a finished run of a different task or settings ({', '.join(differs)} differ); "
                       "move the folder away to run it again")


def _read_curve(path: Path) -> list[dict]:
    with open(path) as fh:
        return [{k: (float(v) if v not in ("", None) else None) for k, v in row.items()} for row in csv.DictReader(fh)]


def _agg(finals: list[dict]) -> dict:
    m = np.array([f["mean"] for f in finals])
    se = float(np.std(m, ddof=1) / math.sqrt(len(m))) if len(m) > 1 else float(finals[0]["stderr"])
    return {"mean": float(m.mean()), "stderr": se, "reps": len(m), "per_rep": m.tolist(),
            "falls": sum(f.get("falls", 0) or 0 for f in finals),
            "runs": sum(f["runs"] for f in finals)}


def _previous(out: Path, result: dict) -> dict | None:
    """results.json of an earlier comparison in OUT at the same settings (its rows are kept), None
    if there is none; RunError if OUT holds one at other settings."""
    path = out / "results.json"
    if not path.exists():
        return None
    try:
        prev = json.loads(path.read_text())
        if not isinstance(prev, dict):
            raise ValueError("not an object")
    except (OSError, ValueError) as e:
        raise RunError(f"{path}: cannot read the earlier comparison ({e}); move it away to start afresh") from None
    for k in ("task", "budget", "seed"):      # not reps: more repetitions add to the earlier ones
        if k in prev and prev[k] != result[k]:
            raise RunError(f"{out} holds a comparison with {k} {prev[k]} (this one: {result[k]}); "
                           f"use the same settings to add to it, or choose another --out")
    return prev


def compare_algorithms(task, space, *, algos=("cma", "hc", "cem", "ga", "rwg"), budget=600, reps=2, seed=0,
                       out="runs/compare", executor=None, popsize=None, avg=None, configs=None, quiet=False):
    """Figure 3: `algos` at one budget over `reps` repetitions, and CMA-ES over `configs`. Running
    again into the same OUT adds to what is there: rows of algorithms and configurations not run
    this time are kept (from results.json and their run folders), so `--algos cma --configs`
    after a five-algorithm comparison adds Figure 3(b) and leaves 3(a) and 3(c) whole. A larger
    `reps` adds repetitions (rep r always has seed `seed + r`, so the earlier ones are reused);
    every row records its own number of repetitions."""
    from .progress import default_progress
    out = Path(out)
    if isinstance(reps, bool) or not isinstance(reps, int) or reps < 1:
        raise RunError(f"repetitions must be a whole number >= 1, not {reps!r}")
    for a in algos:
        if a not in PAPER_CONFIGS:
            raise RunError(f"unknown algorithm '{a}' (choose from {', '.join(PAPER_CONFIGS)})")
    if not algos and not configs:
        raise RunError("nothing to run: give --algos and/or --configs")
    result = {"task": task.name, "budget": budget, "reps": reps, "seed": seed, "algorithms": [], "configs": [],
              "figures": []}
    prev = _previous(out, result) if out.exists() else None
    out.mkdir(parents=True, exist_ok=True)
    curves = {}
    seed_fit = (prev or {}).get("seed_fitness")
    rows = {r["algo"]: r for r in (prev or {}).get("algorithms", []) if isinstance(r, dict) and "algo" in r}
    for a in algos:
        p, av = scaled_config(a, budget, popsize, avg)
        finals, cs = [], []
        for r in range(reps):
            summ, curve = _run(task, space, out / a / f"rep{r}", algo=a, budget=budget, popsize=p, avg=av,
                               seed=seed + r, executor=executor,
                               progress=default_progress(f"{a} rep {r + 1}/{reps}", quiet))
            finals.append(summ["final"])
            cs.append(curve)
            seed_fit = seed_fit or summ.get("seed_fitness")
        rows[a] = {"algo": a, "popsize": p, "avg": av, **_agg(finals)}
        curves[a] = cs
    for a in rows:                     # kept from before: their curves from their run folders
        if a not in curves:
            n = int(rows[a].get("reps", reps)) if isinstance(rows[a].get("reps", reps), int) else reps
            cs = [_read_curve(out / a / f"rep{r}" / "curve.csv") for r in range(n)
                  if (out / a / f"rep{r}" / "curve.csv").exists()]
            if cs:
                curves[a] = cs
    result["algorithms"] = [rows[a] for a in PAPER_CONFIGS if a in rows]
    crow = {(r["popsize"], r["avg"]): r for r in (prev or {}).get("configs", [])
            if isinstance(r, dict) and "popsize" in r and "avg" in r}
    for p, av in configs or ():
        finals = []
        for r in range(reps):
            summ, _ = _run(task, space, out / "configs" / f"{p}x{av}" / f"rep{r}", algo="cma", budget=budget,
                           popsize=p, avg=av, seed=seed + r, executor=executor,
                           progress=default_progress(f"cma {p}x{av} rep {r + 1}/{reps}", quiet))
            finals.append(summ["final"])
            seed_fit = seed_fit or summ.get("seed_fitness")
        g = budget // (p * av)
        crow[(p, av)] = {"label": f"{g}x{p}x{av}", "generations": g, "popsize": p, "avg": av, **_agg(finals)}
    result["configs"] = sorted(crow.values(), key=lambda r: (-r["popsize"], r["avg"]))
    result["seed_fitness"] = seed_fit
    result["figures"] = draw_figures(result, curves, out, task.unit)
    from .outputs import _atomic_text, _clean
    _atomic_text(out / "results.json", json.dumps(_clean(result), indent=2) + "\n")
    return result


def fig3a(result, unit: str):
    """Figure 3(a): each algorithm's re-evaluated fitness (mean over repetitions ± s.e.), falls
    annotated above each bar, inside the axes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = result["algorithms"]
    fig, ax = plt.subplots(figsize=(6, 4))
    x = np.arange(len(rows))
    ax.bar(x, [r["mean"] for r in rows], yerr=[r["stderr"] for r in rows], capsize=5, color="tab:blue", alpha=0.8)
    mixed = len({r.get("reps") for r in rows}) > 1
    ax.set_xticks(x, [f"{r['algo'].upper()}\n{r['popsize']}x{r['avg']}" + (f"\n{r.get('reps')} reps" if mixed else "")
                      for r in rows])
    for i, r in enumerate(rows):    # above the error bar's top (or the zero line of a negative bar)
        ax.annotate(f"falls {r['falls']}/{r['runs']}", (i, max(r["mean"] + r["stderr"], 0.0)), ha="center",
                    va="bottom", fontsize=7, xytext=(0, 4), textcoords="offset points")
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.15 * (hi - lo))         # headroom: the labels stay inside the axes
    if result.get("seed_fitness"):
        ax.axhline(result["seed_fitness"]["mean"], color="gray", ls="--", lw=1, label="seed")
        ax.legend(fontsize=8)
    ax.set_ylabel(f"re-evaluated fitness ({unit})")
    ns = sorted({r.get("reps", result["reps"]) for r in rows}) or [result["reps"]]
    reps = f"{ns[0]}" if len(ns) == 1 else f"{ns[0]}-{ns[-1]}"
    ax.set_title(f"{result['task']}: {result['budget']} simulations, {reps} repetition(s)")
    fig.tight_layout()
    return fig


def draw_figures(result, curves, out: Path, unit: str) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figs = []
    rows = result["algorithms"]
    if rows:
        fig = fig3a(result, unit)
        figs.append(_save(plt, fig, out / "fig3a.png"))
        fig, ax = plt.subplots(figsize=(7, 4))
        for a, cs in curves.items():
            n = min(len(c) for c in cs)
            if n == 0:
                continue
            ev = [cs[0][i]["evaluations"] for i in range(n)]
            m = np.array([[c[i]["mean"] for i in range(n)] for c in cs])
            mu = m.mean(axis=0)
            se = m.std(axis=0, ddof=1) / math.sqrt(len(cs)) if len(cs) > 1 else \
                np.array([cs[0][i]["mean_stderr"] for i in range(n)])
            ax.plot(ev, mu, label=a.upper())
            ax.fill_between(ev, mu - se, mu + se, alpha=0.2)
        ax.set_xlabel("simulations")
        ax.set_ylabel(f"population mean fitness ({unit})")
        ax.set_title("learning curves (mean over repetitions ± s.e.)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        figs.append(_save(plt, fig, out / "fig3c.png"))
    if result.get("configs"):
        rows = result["configs"]
        fig, ax = plt.subplots(figsize=(7, 4))
        x = np.arange(len(rows))
        ax.bar(x, [r["mean"] for r in rows], yerr=[r["stderr"] for r in rows], capsize=5, color="tab:green", alpha=0.8)
        ax.set_xticks(x, [r["label"] for r in rows], rotation=30, fontsize=8)
        ax.set_xlabel("generations x population x averaging")
        ax.set_ylabel(f"re-evaluated fitness ({unit})")
        ax.set_title(f"CMA-ES configurations at {result['budget']} simulations")
        figs.append(_save(plt, fig, out / "fig3b.png"))
    return figs


def _save(plt, fig, path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


__all__ = ["compare_algorithms", "parse_configs", "scaled_config", "Interrupted"]
