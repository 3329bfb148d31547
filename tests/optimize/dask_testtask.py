"""A test task for tests/optimize/test_dask_cluster.py, importable by separate `dask worker`
processes (that test puts this folder on their PYTHONPATH).

`sleepy_quadratic` is NoisyQuadratic whose evaluations take SKILLDSL_TEST_SLEEP seconds (0 when
unset) and, when SKILLDSL_TEST_MARKS names a folder, leave `<pid>-<seed>.start` there before and
`<pid>-<seed>.done` after each evaluation, so a test can kill a worker while it evaluates. Neither
changes the result: fitness depends only on (values, seed), as in NoisyQuadratic.

register() adds the task to the CLI's task table; the test's CLI processes call it first:
    python -c "import dask_testtask as t, sys; t.register(); from skilldsl.cli import main; sys.exit(main(sys.argv[1:]))" optimize ...
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from skilldsl.tasks.quadratic import NoisyQuadratic

NAME = "sleepy_quadratic"


class SleepyQuadratic(NoisyQuadratic):
    name = NAME

    @classmethod
    def load(cls, skill_file, skill, *, params=None, **kw):
        """The CLI's task loader's signature: (task, diagnostics). The skill file is not read."""
        return cls(n=3), []

    def evaluate(self, values, seed):
        marks = os.environ.get("SKILLDSL_TEST_MARKS")
        stem = f"{os.getpid()}-{seed}"
        if marks:
            Path(marks, stem + ".start").touch()
        time.sleep(float(os.environ.get("SKILLDSL_TEST_SLEEP", "0")))
        ev = super().evaluate(values, seed)
        if marks:
            Path(marks, stem + ".done").touch()
        return ev


def register():
    from skilldsl.tasks import skills
    skills.TASKS[NAME] = SleepyQuadratic


CLI = ("import sys, dask_testtask as t; t.register(); from skilldsl.cli import main; "
       "sys.exit(main(sys.argv[1:]))")
