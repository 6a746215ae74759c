"""A kernel that signs malformed outputs with its own session key: each is dropped, the valid
ones beside them are kept, the cells still end as they did, and the executed notebook is
valid nbformat."""

from __future__ import annotations

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_notebook

from rootlocus_grader.execute.notebook import execute_notebook
from rootlocus_grader.report.scrub import executed_notebook
from rootlocus_grader.sandbox.plan import ResourceLimits

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]

FORGE = """
kernel = get_ipython().kernel
def send(kind, content):
    kernel.session.send(kernel.iopub_socket, kind, content, parent=kernel.get_parent())
send("stream", {"name": 7, "text": "bad name"})
send("stream", {"name": "stdout", "text": ["ok", 3]})
send("stream", {"name": "stdout"})
send("display_data", {"data": {"text/plain": {"nested": "object"}}, "metadata": {}})
send("display_data", {"data": {"text/html": ["<b>", None]}, "metadata": {}})
send("display_data", {"data": {"text/plain": "x"}, "metadata": ["not", "an", "object"]})
send("display_data", {"data": ["text/plain"], "metadata": {}})
send("execute_result", {"data": {"text/plain": "x"}, "metadata": {}, "execution_count": -4})
send("execute_result", {"data": {"text/plain": "x"}, "metadata": {}, "execution_count": "1"})
send("execute_result", {"data": {"text/plain": "x"}, "metadata": {}})
send("error", {"ename": "E", "evalue": 1, "traceback": []})
send("error", {"ename": "E", "evalue": "v", "traceback": "not a list"})
send("not_an_output", {"text": "x"})
send("stream", b'["content", "is", "a", "list"]')   # packed by hand
send("display_data", {"data": {"application/json": {"any": [1, None, {"x": 2.5}]},
                               "text/plain": ["kept ", "too"]}, "metadata": {"m": 1}})
print("still here")
"""


@pytest.mark.parametrize("backend", ["fork", "fresh"])
def test_malformed_outputs_signed_by_the_kernel_are_dropped_and_the_notebook_stays_valid(backend):
    nb = new_notebook(cells=[new_code_cell(FORGE), new_code_cell("1 + 1")])
    execution = execute_notebook(nb, sandbox="bwrap", backend=backend,
                                 limits=ResourceLimits(cell_timeout=60))
    assert [run.status for run in execution.cells] == ["ok", "ok"]
    forged, after = execution.notebook.cells
    assert [out["output_type"] for out in forged.outputs] == ["display_data", "stream"]
    assert forged.outputs[0]["data"]["application/json"] == {"any": [1, None, {"x": 2.5}]}
    assert forged.outputs[1]["text"] == "still here\n"
    assert after.outputs[0]["data"] == {"text/plain": "2"}
    nbformat.validate(execution.notebook)
    nbformat.validate(nbformat.reads(nbformat.writes(executed_notebook(execution.notebook)),
                                     as_version=4))


def test_a_kernel_printing_without_end_still_meets_its_cell_time_limit():
    nb = new_notebook(cells=[new_code_cell("while True:\n    print('x' * 200)"),
                             new_code_cell("2 + 2")])
    execution = execute_notebook(nb, sandbox="bwrap", limits=ResourceLimits(cell_timeout=3))
    assert [run.status for run in execution.cells] == ["timeout", "ok"]
    assert execution.seconds < 60
    assert "kept only the start" in execution.notebook.cells[0].outputs[-1]["text"]
    after = execution.notebook.cells[1].outputs  # the notebook's output budget is spent too
    assert [out["output_type"] for out in after] == ["stream"] and "kept only" in after[0]["text"]
