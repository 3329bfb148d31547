"""A run folder: best parameters (TOML and UT tab form), evaluations.jsonl (written as the run
goes), curve.csv and curve.png, summary.json and command.txt."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

CURVE_FIELDS = ["generation", "evaluations", "best", "best_stderr", "mean", "mean_stderr", "best_so_far",
                "fall_rate", "pitch_mean_deg", "flight_fraction", "failed", "wall_seconds"]
# a common-seeds run with the seed on each generation's trials (harness.against_reference) adds these
REFERENCE_FIELDS = ["seed_ref", "mean_minus_seed", "mean_minus_seed_stderr", "best_minus_seed",
                    "best_minus_seed_stderr"]
COMMON_FIELDS = ["trial_share"]        # any common-seeds run (harness.trial_share)


def _referenced(curve) -> bool:
    return any(r.get("mean_minus_seed") is not None for r in curve)


def _atomic_text(path: Path, text: str):
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _clean(o):
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def write_outputs(outdir: Path, result, space, write_params=None):
    from ..lang.paramfile import write_params_toml, write_params_ut
    s = result.summary
    header = (f"{s['algo']} on {s['task']}: {s['evaluations']} of {s['budget']} evaluations, seed {s['seed']}"
              + (f"; re-evaluated {s['final']['mean']:.4g} +- {s['final']['stderr']:.2g} over {s['final']['runs']} runs"
                 if s.get("final") else "; INTERRUPTED (resume with --resume)"))
    if s.get("better_than_seed") is False:
        header = ("NOT BETTER THAN THE SEED: re-evaluated, these values score no higher than the skill's own "
                  f"defaults ({s['final']['mean']:.4g} vs {s['seed_fitness']['mean']:.4g}); keep the seed\n" + header)
    if s.get("verdict", "").startswith("NOT A RESULT"):
        header = f"{s['verdict']}\n" + header
    write_params_toml(outdir / "best_params.toml", result.params, header)
    write_params_ut(outdir / "best_params.txt", result.params, header)
    _atomic_text(outdir / "summary.json", json.dumps(_clean(s), indent=2) + "\n")
    write_curve_csv(outdir, result.curve)
    if result.curve:
        plot_curve(result.curve, outdir / "curve.png", title=f"{s['algo']} on {s['task']} (seed {s['seed']})",
                   unit=s.get("unit", ""), final=s.get("final"), seed_fitness=s.get("seed_fitness"))


def write_curve_csv(outdir: Path, curve):
    tmp = outdir / "curve.csv.tmp"
    fields = (CURVE_FIELDS + (COMMON_FIELDS if any("trial_share" in r for r in curve) else [])
              + (REFERENCE_FIELDS if _referenced(curve) else []))
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fields, extrasaction="ignore")
        w.writeheader()
        for row in curve:
            w.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in fields})
    os.replace(tmp, outdir / "curve.csv")


def plot_curve(curve, path, *, title="", unit="", final=None, seed_fitness=None):
    import matplotlib.pyplot as plt
    fig = curve_figure(curve, title=title, unit=unit, final=final, seed_fitness=seed_fitness)
    tmp = Path(str(path) + ".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)


def curve_figure(curve, *, title="", unit="", final=None, seed_fitness=None):
    """The learning curve (fitness above; with the seed on each generation's trials, the paired
    differences to it; falls, flight and torso pitch below), unsaved."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ev = [r["evaluations"] for r in curve]
    falls = any(r.get("fall_rate") is not None for r in curve)
    ratios = [3] + ([2] if _referenced(curve) else []) + ([1] if falls else [])
    fig, axes = plt.subplots(len(ratios), 1, figsize=(7, 6 + 2 * (len(ratios) == 3)), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": ratios} if len(ratios) > 1 else None)
    ax = axes[0][0]
    for key, label, color in (("best", "best of generation", "tab:blue"), ("mean", "population mean", "tab:orange")):
        y = [r[key] for r in curve]
        e = [r[f"{key}_stderr"] for r in curve]
        ax.errorbar(ev, y, yerr=e, label=label, color=color, capsize=2, lw=1.2, marker=".", ms=4)
    if final:
        ax.errorbar([ev[-1]], [final["mean"]], yerr=[final["stderr"]], fmt="s", color="tab:green", capsize=4,
                    label=f"answer re-evaluated ({final['runs']} runs)"
                          + (f", {final['falls']} fell" if "falls" in final else ""))
    if seed_fitness:
        ax.axhline(seed_fitness["mean"], color="gray", ls="--", lw=1, label="seed (re-evaluated)")
    ax.set_ylabel(f"fitness ({unit})" if unit else "fitness")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    if _referenced(curve):
        # each generation's own trials: the same for its candidates and the seed, so the difference
        # does not move with how hard the trials were, as the means above do
        axr = axes[1][0]
        rows = [r for r in curve if r.get("mean_minus_seed") is not None]
        x = [r["evaluations"] for r in rows]
        for key, label, color in (("best_minus_seed", "best of generation", "tab:blue"),
                                  ("mean_minus_seed", "population mean", "tab:orange")):
            axr.errorbar(x, [r[key] for r in rows], yerr=[r.get(f"{key}_stderr") or 0.0 for r in rows],
                         label=label, color=color, capsize=2, lw=1.2, marker=".", ms=4)
        axr.axhline(0.0, color="gray", ls="--", lw=1, label="the seed")
        axr.set_ylabel(f"minus the seed ({unit})" if unit else "minus the seed", fontsize=8)
        axr.set_title("against the seed on each generation's own trials (paired)", fontsize=8)
        axr.grid(alpha=0.3)
        axr.legend(fontsize=7, loc="best")
    if falls:
        # one axis per unit: percentages on the left, the torso pitch (degrees) on a labelled twin
        ax2 = axes[-1][0]
        lines = ax2.plot(ev, [100 * (r.get("fall_rate") or 0) for r in curve], color="tab:red",
                         label="falls (% of runs)")
        if any(r.get("flight_fraction") is not None for r in curve):
            lines += ax2.plot(ev, [100 * (r.get("flight_fraction") or 0) for r in curve], color="tab:purple",
                              label="flight (% of time)")
        ax2.set_ylabel("% of runs / of time", fontsize=8)
        if any(r.get("pitch_mean_deg") is not None for r in curve):
            ax3 = ax2.twinx()
            lines += ax3.plot(ev, [r.get("pitch_mean_deg") or 0 for r in curve], color="tab:brown", ls="--",
                              label="torso pitch (deg, right axis)")
            ax3.set_ylabel("torso pitch (deg)", fontsize=8, color="tab:brown")
            ax3.tick_params(axis="y", colors="tab:brown")
        ax2.grid(alpha=0.3)
        ax2.legend(lines, [ln.get_label() for ln in lines], fontsize=7, loc="best")
    axes[-1][0].set_xlabel("simulations")
    fig.tight_layout()
    return fig
