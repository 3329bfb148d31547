"""A rich progress bar for optimisation runs: generation, evaluations used of the budget, best,
mean, evaluations per second and time left; one line per generation when not on a terminal."""

from __future__ import annotations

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
        self.gen = gen
        self.console.print(f"[bold]{self.label}[/bold]  {generations} generations, budget {budget} simulations, "
                           f"on {executor}" + (f" (resuming at generation {gen + 1})" if gen else ""))
        # one bar per phase, each labelled: the seed's re-evaluation, the search, the answer's
        self.progress = Progress(TextColumn("{task.description:<7}"), TextColumn("{task.fields[what]}"), BarColumn(),
                                 MofNCompleteColumn(), TextColumn("{task.fields[unit]}"),
                                 TextColumn("{task.fields[extra]}"),
                                 TextColumn("{task.fields[rate]}"), TimeRemainingColumn(),
                                 console=self.console, transient=False, refresh_per_second=4)
        self.progress.start()
        self.task = None

    def phase(self, name, total, label=""):
        if self.progress is None:
            return
        self.phase_name = name
        self.t0, self.e0 = time.perf_counter(), 0
        search = name == "search"
        gen = self.gen + 1 if self.gen < self.generations else self.gen
        self.task = self.progress.add_task(
            name, total=total, what=f"gen {gen}/{self.generations}" if search else label,
            unit="evals" if search else "runs", extra="best -  mean -" if search else "", rate="")
        if not self.console.is_terminal:
            self.console.print(f"{name}: {label}", markup=False, highlight=False, soft_wrap=True)

    def advance(self, results):
        if self.progress is None or self.task is None:
            return
        self.progress.advance(self.task, len(results))
        if self.phase_name == "search" and self.e0 == 0 and results and results[0] is None:
            self.e0 = len(results)            # evaluations a resumed run had done already
            return
        t = self.progress.tasks[-1]
        dt = time.perf_counter() - self.t0
        if dt > 0 and t.completed > self.e0:
            self.progress.update(self.task, rate=f"{(t.completed - self.e0) / dt:.1f} ev/s")

    def generation(self, row):
        if self.progress is None or self.task is None:
            return
        g = row["generation"]
        self.gen = g
        self.progress.update(self.task, completed=row["evaluations"] + row.get("reference_evaluations", 0), what=f"gen {min(g + 1, self.generations)}/{self.generations}",
                             extra=f"best {row['best']:.3f}  mean {row['mean']:.3f}"
                                   + (f"  (- seed {row['mean_minus_seed']:+.3f})" if row.get("mean_minus_seed") is not None else ""))
        if not self.console.is_terminal and (g % self.every == 0 or g == self.generations):
            extra = ""
            if row.get("mean_minus_seed") is not None:
                extra = f"  mean - seed {row['mean_minus_seed']:+.3f} ± {row['mean_minus_seed_stderr']:.3f}"
            if row.get("fall_rate") is not None:
                extra += f"  falls {100 * row['fall_rate']:.0f}%"
            self.console.print(f"gen {g}/{self.generations}  evals {row['evaluations']}/{self.budget}  "
                               f"best {row['best']:.3f}  mean {row['mean']:.3f} ± {row['mean_stderr']:.3f}{extra}",
                               soft_wrap=True)     # one line a generation, however wide (a log file)

    def message(self, text):
        self.console.print(text, markup=False, highlight=False, soft_wrap=True)

    def close(self):
        if self.progress is not None:
            self.progress.stop()
            self.progress = None


def default_progress(label: str, quiet: bool = False):
    if quiet:
        from .harness import _Quiet
        return _Quiet()
    return RichProgress(label, every=1)
