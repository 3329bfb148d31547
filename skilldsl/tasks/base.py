"""What a task is: a picklable object mapping (parameter values, seed) to a fitness.

    task.evaluate(values: dict[name -> value], seed: int) -> Evaluation

Fitness is maximised. `info` carries what the summaries report next to the fitness (for the
walking tasks: fell, falls, pitch_mean_deg, flight_fraction, ...). A task builds anything
expensive (the MuJoCo model) lazily, once per worker process, never in __init__, so that
pickling it to a worker is cheap.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Evaluation:
    fitness: float
    info: dict = field(default_factory=dict)


class Task:
    name = "task"
    unit = ""                  # unit of the fitness, for reports ("m", "deg/s", ...)
    penalty = -1.0             # fitness given to a simulation that raised, returned NaN or blew up
    blowup = 1e6               # |fitness| beyond this counts as a blown-up simulation

    def evaluate(self, values: dict, seed: int) -> Evaluation:  # pragma: no cover - interface
        raise NotImplementedError

    def describe(self) -> dict:
        return {"task": self.name, "unit": self.unit, "penalty": self.penalty}

    def extra_summary(self, mean: float) -> dict:
        """Derived figures for summaries (e.g. walking speed in m/s from metres in 15 s)."""
        return {}
