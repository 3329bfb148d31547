"""Names that used to collide: each now names one thing."""

import concurrent.futures


def test_the_optimiser_result_has_a_name_of_its_own():
    import skilldsl.optimize as opt
    from skilldsl.runtime.result import RunResult
    assert opt.OptimizationResult.__name__ == "OptimizationResult" and not hasattr(opt, "RunResult")
    assert opt.OptimizationResult is not RunResult


def test_the_per_cycle_runner_is_not_an_executor():
    import skilldsl.runtime as rt
    from skilldsl.runtime.executor import CycleRunner
    assert rt.CycleRunner is CycleRunner and not issubclass(CycleRunner, concurrent.futures.Executor)
    assert "Executor" not in rt.__all__
