"""Optimisation: CMA-ES and the paper's baselines (ask/tell over a ParamSpace's unit box), and
the harness that runs them on tasks with a budget, averaging, seeds, checkpoints and executors.

    from skilldsl.optimize import optimize, evaluate, make_executor
"""

from .algorithms import ALGORITHMS, PAPER_CONFIGS, Algorithm, make_algorithm
from .executors import ExecutorHandle, SerialExecutor, make_executor
from .harness import Interrupted, OptimizationResult, RunError, derive_seed, evaluate, optimize, stats

__all__ = ["ALGORITHMS", "PAPER_CONFIGS", "Algorithm", "make_algorithm", "ExecutorHandle", "SerialExecutor",
           "make_executor", "Interrupted", "OptimizationResult", "RunError", "derive_seed", "evaluate", "optimize",
           "stats"]
