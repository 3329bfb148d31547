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
from .harness import Interrupted, RunError, optimize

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


def parse_configs(text: str, budget: int) -> list[tuple[int, int]]:
    if text in (None, "default"):
        pairs = list(DEFAULT_CONFIGS)
    else:
        pairs = []
        for part in text.split(","):
            try:
                p, a = (int(v) for v in part.lower().split("x"))
            except ValueError:
                raise ValueError(f"--configs: '{part}' is not POPSIZExAVG (e.g. 30x10)") from None
            pairs.append((p, a))
    ok = [(p, a) for p, a in pairs if budget // (p * a) >= 1]
    if not ok:
        raise ValueError(f"--configs: no configuration fits the budget {budget}")
    return ok


def _run(task, space, out: Path, **kw):
    s = out / "summary.json"
    if s.exists():
        summ = json.loads(s.read_text())
        if not summ.get("interrupted") and summ.get("final"):
            return summ, _read_curve(out / "curve.csv")
    resume = (out / "checkpoint.pkl").exists()
    if not resume and out.exists():
        for f in out.iterdir():   # a folder left by a run killed before its first checkpoint
            if f.is_file():
                f.unlink()
    res = optimize(task, space, out=out, resume=resume, **kw)
    return res.summary, res.curve


def _read_curve(path: Path) -> list[dict]:
    with open(path) as fh:
        return [{k: (float(v) if v not in ("", None) else None) for k, v in row.items()} for row in csv.DictReader(fh)]


def _agg(finals: list[dict]) -> dict:
    m = np.array([f["mean"] for f in finals])
    se = float(np.std(m, ddof=1) / math.sqrt(len(m))) if len(m) > 1 else float(finals[0]["stderr"])
    return {"mean": float(m.mean()), "stderr": se, "reps": len(m), "per_rep": m.tolist(),
            "falls": sum(f.get("falls", 0) or 0 for f in finals),
            "runs": sum(f["runs"] for f in finals)}


def compare_algorithms(task, space, *, algos=("cma", "hc", "cem", "ga", "rwg"), budget=600, reps=2, seed=0,
                       out="runs/compare", executor=None, popsize=None, avg=None, configs=None, quiet=False):
    from .progress import default_progress
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for a in algos:
        if a not in PAPER_CONFIGS:
            raise RunError(f"unknown algorithm '{a}' (choose from {', '.join(PAPER_CONFIGS)})")
    result = {"task": task.name, "budget": budget, "reps": reps, "algorithms": [], "configs": [], "figures": []}
    curves = {}
    seed_fit = None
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
        result["algorithms"].append({"algo": a, "popsize": p, "avg": av, **_agg(finals)})
        curves[a] = cs
    for p, av in configs or ():
        finals = []
        for r in range(reps):
            summ, _ = _run(task, space, out / "configs" / f"{p}x{av}" / f"rep{r}", algo="cma", budget=budget,
                           popsize=p, avg=av, seed=seed + r, executor=executor,
                           progress=default_progress(f"cma {p}x{av} rep {r + 1}/{reps}", quiet))
            finals.append(summ["final"])
        g = budget // (p * av)
        result["configs"].append({"label": f"{g}x{p}x{av}", "generations": g, "popsize": p, "avg": av, **_agg(finals)})
    result["seed_fitness"] = seed_fit
    result["figures"] = draw_figures(result, curves, out, task.unit)
    (out / "results.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def draw_figures(result, curves, out: Path, unit: str) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figs = []
    rows = result["algorithms"]
    if rows:
        fig, ax = plt.subplots(figsize=(6, 4))
        x = np.arange(len(rows))
        ax.bar(x, [r["mean"] for r in rows], yerr=[r["stderr"] for r in rows], capsize=5, color="tab:blue", alpha=0.8)
        ax.set_xticks(x, [f"{r['algo'].upper()}\n{r['popsize']}x{r['avg']}" for r in rows])
        for i, r in enumerate(rows):
            ax.annotate(f"falls {r['falls']}/{r['runs']}", (i, r["mean"]), ha="center", va="bottom", fontsize=7,
                        xytext=(0, 8), textcoords="offset points")
        if result.get("seed_fitness"):
            ax.axhline(result["seed_fitness"]["mean"], color="gray", ls="--", lw=1, label="seed")
            ax.legend(fontsize=8)
        ax.set_ylabel(f"re-evaluated fitness ({unit})")
        ax.set_title(f"{result['task']}: {result['budget']} simulations, {result['reps']} repetition(s)")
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
