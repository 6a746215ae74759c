"""Time is not the student's fault: a locked (instructor's) cell that runs out of time is run
once more with a longer limit, and a second timeout is the host's fault, never charged."""

from __future__ import annotations

from nbformat.v4 import new_code_cell, new_notebook
import pytest

from rootlocus_grader.execute.notebook import (
    LOCKED_RETRY_FACTOR,
    CellRun,
    Execution,
    derived_cell_limit,
    execute_notebook,
)
from rootlocus_grader.judge.registry import build
from rootlocus_grader.prepare.sanitize import Probe
from rootlocus_grader.execute.extract import Snapshot
from rootlocus_grader.run.pipeline import judge_question, measured_cell_limits
from rootlocus_grader.sandbox.plan import ResourceLimits
from types import SimpleNamespace

LOCKED = {"nbgrader": {"locked": True, "solution": False, "grade": False, "grade_id": "setup"}}


def test_limits_derive_from_the_solutions_own_cell_times():
    assert derived_cell_limit(0.0) == 30.0 and derived_cell_limit(12.0) == 120.0
    nb = new_notebook(cells=[new_code_cell("import time", metadata=LOCKED), new_code_cell("x = 1")])
    runs = (CellRun(0, "ok", seconds=4.0), CellRun(1, "ok", seconds=100.0))
    assert measured_cell_limits(Execution(nb, runs, 105.0)) == {"setup": 40.0}


def _question():
    return SimpleNamespace(id="q1", points=2.0, answers=("x",), kind="number", hint="",
                           reveal=False, system=None)


def test_a_host_fault_in_a_locked_cell_is_an_error_never_a_failed_answer():
    probe = Probe("q1", ("x",), "rlg-probe-1", 2, (1,))
    cells = (CellRun(0, "timeout", "the instructor's cell 'setup' ran longer than 90 s (it was "
                               "run twice)", "host"),
             CellRun(1, "error", "NameError: name 'np' is not defined"), CellRun(2, "ok"))
    result = judge_question(_question(), build("number", {}), probe,
                            Snapshot("q1", values={"x": {"$missing": True}}), cells, {"x": 1.0},
                            None)
    assert (result.status, result.points) == ("error", 0.0)
    assert result.message.startswith("not graded: the instructor's cell")


@pytest.mark.kernel
def test_a_slow_locked_cell_is_retried_with_a_longer_limit_and_the_notebook_goes_on():
    nb = new_notebook(cells=[new_code_cell("import time; time.sleep(1.5); ready = True",
                                           metadata=LOCKED),
                             new_code_cell("answer = ready")])
    run = execute_notebook(nb, sandbox="none", backend="fresh",
                           limits=ResourceLimits(cell_timeout=30), locked_limits={"setup": 1.0})
    assert 1.0 * LOCKED_RETRY_FACTOR > 1.5
    assert [c.status for c in run.cells] == ["ok", "ok"], run.cells
    assert run.cells[0].seconds >= 1.5


@pytest.mark.kernel
def test_a_locked_cell_that_times_out_twice_is_the_hosts_fault():
    nb = new_notebook(cells=[new_code_cell("import time; time.sleep(60)", metadata=LOCKED),
                             new_code_cell("answer = 1")])
    run = execute_notebook(nb, sandbox="none", backend="fresh",
                           limits=ResourceLimits(cell_timeout=30), locked_limits={"setup": 1.0})
    assert (run.cells[0].status, run.cells[0].cause) == ("timeout", "host")
    assert run.cells[1].status == "ok"
