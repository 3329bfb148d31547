"""A rich progress bar for optimisation runs: generation, evaluations used of the budget, best,
mean, evaluations per second and time left; one line per generation when not on a terminal."""

from __future__ import annotations

import sys
import time


class RichProgress:
    def __init__(self, label: str = "", console=None, every: int = 1):
        from rich.console import Console
        self.console = console or Console(stderr=True)
        self.label = label
        self.every = max(1, every)
        self.progress = None

    def start(self, *, generations, budget, gen, evals, executor):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
        self.generations, self.budget = generations, budget
        self.t0, self.e0 = time.perf_counter(), evals
        self.best = self.mean = float("nan")
        self.gen = gen
        self.console.print(f"[bold]{self.label}[/bold]  {generations} generations, budget {budget} simulations, "
                           f"on {executor}" + (f" (resuming at generation {gen + 1})" if gen else ""))
        self.progress = Progress(TextColumn("gen {task.fields[gen]}/{task.fields[gens]}"), BarColumn(),
                                 MofNCompleteColumn(), TextColumn("evals"),
                                 TextColumn("best {task.fields[best]}  mean {task.fields[mean]}"),
                                 TextColumn("{task.fields[rate]} ev/s"), TimeRemainingColumn(),
                                 console=self.console, transient=False, refresh_per_second=4)
        self.progress.start()
        self.task = self.progress.add_task("search", total=budget, completed=evals, gen=gen + 1 if gen < generations else gen,
                                           gens=generations, best="-", mean="-", rate="-")

    def advance(self, results):
        if self.progress is None:
            return
        self.progress.advance(self.task, len(results))
        done = self.progress.tasks[0].completed
        dt = time.perf_counter() - self.t0
        if dt > 0 and done > self.e0:
            self.progress.update(self.task, rate=f"{(done - self.e0) / dt:.1f}")

    def generation(self, row):
        if self.progress is None:
            return
        g = row["generation"]
        self.progress.update(self.task, completed=row["evaluations"], gen=min(g + 1, self.generations),
                             best=f"{row['best']:.3f}", mean=f"{row['mean']:.3f}")
        if not self.console.is_terminal and (g % self.every == 0 or g == self.generations):
            extra = ""
            if row.get("fall_rate") is not None:
                extra = f"  falls {100 * row['fall_rate']:.0f}%"
            self.console.print(f"gen {g}/{self.generations}  evals {row['evaluations']}/{self.budget}  "
                               f"best {row['best']:.3f}  mean {row['mean']:.3f} ± {row['mean_stderr']:.3f}{extra}")

    def message(self, text):
        self.console.print(text, markup=False, highlight=False)

    def close(self):
        if self.progress is not None:
            self.progress.stop()
            self.progress = None


def default_progress(label: str, quiet: bool = False):
    if quiet:
        from .harness import _Quiet
        return _Quiet()
    return RichProgress(label, every=1 if sys.stderr.isatty() else 1)
