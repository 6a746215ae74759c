"""A batch's cell slots: kernels start before a slot is free, but at most the slots' count of
them run cells at a time, and the wait for a slot is not charged to the notebook's budget."""

from __future__ import annotations

import threading
import time

import pytest
from nbformat.v4 import new_code_cell, new_notebook

from rootlocus_grader.execute.notebook import execute_notebook
from rootlocus_grader.sandbox.plan import ResourceLimits

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]

SPAN = """
import time
began = time.time()
time.sleep(0.6)
print(f"span {began!r} {time.time()!r}")
"""


def _span(execution) -> tuple[float, float]:
    text = "".join(out.get("text", "") for cell in execution.notebook.cells
                   for out in cell.get("outputs", []) if out.get("name") == "stdout")
    _, began, ended = text.split()
    return float(began), float(ended)


def test_one_slot_lets_two_started_kernels_run_their_cells_only_one_after_the_other():
    slots = threading.BoundedSemaphore(1)
    results: list = [None, None]

    def run(index: int) -> None:
        results[index] = execute_notebook(new_notebook(cells=[new_code_cell(SPAN)]),
                                          sandbox="bwrap", limits=ResourceLimits(),
                                          cell_slots=slots)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert all(run.status == "ok" for result in results for run in result.cells)
    (first_began, first_ended), (second_began, second_ended) = sorted(map(_span, results))
    assert first_ended <= second_began            # never both in their cells at once
    assert slots.acquire(blocking=False)          # and both gave their slot back


def test_the_wait_for_a_slot_is_not_the_notebooks_time():
    slots = threading.BoundedSemaphore(1)
    slots.acquire()                               # the slot is busy for 6 s
    releaser = threading.Timer(6.0, slots.release)
    releaser.start()
    began = time.monotonic()
    execution = execute_notebook(new_notebook(cells=[new_code_cell("x = 1"), new_code_cell(SPAN)]),
                                 sandbox="bwrap",
                                 limits=ResourceLimits(cell_timeout=5.0, notebook_timeout=5.0),
                                 cell_slots=slots)
    releaser.join()
    assert time.monotonic() - began >= 6.0        # it did wait for the slot ...
    assert [run.status for run in execution.cells] == ["ok", "ok"]   # ... on no budget of its own
    assert slots.acquire(blocking=False)
