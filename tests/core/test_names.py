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


def test_a_broken_linter_module_is_not_an_unknown_suffix(tmp_path, monkeypatch):
    import pytest

    from skilldsl.commands import lang
    f = tmp_path / "a.skill"
    f.write_text("SKILL A\nKEYFRAME 1\nwait 1\n")
    assert lang.lint_paths([str(f)]) == ([], 1, [])
    monkeypatch.setitem(lang.LINTERS, ".skill", "skilldsl.no_such_module:lint")
    with pytest.raises(ImportError):
        lang.lint_paths([str(f)])
    monkeypatch.setitem(lang.LINTERS, ".skill", "skilldsl.commands.lang:no_such_function")
    with pytest.raises(AttributeError):
        lang.lint_paths([str(f)])
    g = tmp_path / "a.txt"
    g.write_text("x")
    assert lang.lint_paths([str(g)])[2] == [f"{g}: not a file skilldsl can lint (suffixes: .skill, .agent, .skl)"]


def test_one_check_per_front_end():
    import skilldsl.graph as graph
    import skilldsl.lang as lang
    assert hasattr(lang, "check_tree") and not hasattr(lang, "check") and graph.check.__module__ == "skilldsl.graph.checks"
    assert hasattr(graph, "library_skill_files") and not hasattr(graph, "library_skills")
    from skilldsl.interop import skl_reader
    from skilldsl.lang import parser
    assert parser.LineBuilder is not skl_reader.SklBuilder and not hasattr(parser, "_Build")
    assert not hasattr(skl_reader, "_Build")


def test_an_unbound_parameter_is_a_typed_error():
    import pytest

    from skilldsl.expr import EvalError, UnboundParameter, Var
    with pytest.raises(UnboundParameter) as exc:
        Var(None, "q").eval({})
    assert isinstance(exc.value, EvalError) and exc.value.name == "q" and str(exc.value) == "parameter $q has no value"
