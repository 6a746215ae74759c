"""The executed notebook as it is kept and handed back: no active content, a note on figures.

What a student's code displayed is the student's, and a notebook handed back (or opened by a TA)
must not run it: outputs keep only inert mime types (plain text and raster images), widget
state and any metadata but the kernelspec, the language and the grader's own record is
dropped, and cell metadata keeps only the grading marks (nbgrader, editable, deletable, tags).

Examples
--------
>>> from nbformat.v4 import new_code_cell, new_notebook, new_output
>>> out = new_output("display_data", data={"text/html": "<script>alert(1)</script>",
...                                        "text/plain": "<IPython.core.display.HTML object>"})
>>> nb = new_notebook(cells=[new_code_cell("x", outputs=[out])],
...                   metadata={"widgets": {"state": {}}, "trusted": True})
>>> clean = scrub_notebook(nb)
>>> sorted(clean.cells[0].outputs[0].data), sorted(clean.metadata)
(['text/plain'], [])
>>> sorted(nb.cells[0].outputs[0].data)        # the input is not changed
['text/html', 'text/plain']
"""

from __future__ import annotations

import copy

import nbformat

from rootlocus_grader.keys import FIGURES_DRAWN, GRADER_KEY

INERT_MIME = frozenset({"text/plain", "image/png", "image/jpeg", "image/gif"})
NOTEBOOK_METADATA = frozenset({"kernelspec", "language_info", GRADER_KEY})
CELL_METADATA = frozenset({"nbgrader", "editable", "deletable", "tags"})
REMOVED = "[active output removed by the grader: only text and images are kept]"

FIGURES_NOTE = ("**Graded run: figures are not drawn.** Nothing is graded from a picture (a "
                "locus figure is graded from the data it plots), so the grader's kernel drew no "
                "image, and each figure shows below as its text, such as `<Figure size 640x480 "
                "with 1 Axes>`. Run the notebook in JupyterLab to see them.")
"""The note heading an executed notebook whose figures were not drawn."""


def _scrub_output(output: nbformat.NotebookNode) -> nbformat.NotebookNode:
    if output.get("output_type") not in ("display_data", "execute_result"):
        return output
    data = {mime: value for mime, value in output.get("data", {}).items() if mime in INERT_MIME}
    if not data:
        data = {"text/plain": REMOVED}
    output["data"] = data
    output["metadata"] = {mime: value for mime, value in output.get("metadata", {}).items()
                          if mime in data and mime.startswith("image/")}
    return output


def scrub_notebook(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """A copy of ``notebook`` without active content (see the module's description)."""
    clean = copy.deepcopy(notebook)
    clean["metadata"] = nbformat.NotebookNode(
        {key: value for key, value in clean.metadata.items() if key in NOTEBOOK_METADATA})
    for cell in clean.cells:
        cell["metadata"] = nbformat.NotebookNode(
            {key: value for key, value in cell.get("metadata", {}).items()
             if key in CELL_METADATA})
        if cell.get("cell_type") == "code":
            cell["outputs"] = [_scrub_output(output) for output in cell.get("outputs", [])]
        if "attachments" in cell:
            cell["attachments"] = {
                name: {mime: value for mime, value in bundle.items() if mime in INERT_MIME}
                for name, bundle in cell["attachments"].items()}
    return clean


def executed_notebook(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """The executed notebook as written to ``executed/``: scrubbed (:func:`scrub_notebook`),
    and headed by :data:`FIGURES_NOTE` when the grader's kernel did not draw its figures.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> run = new_notebook(cells=[new_code_cell("1")],
    ...                    metadata={"rootlocus_grader": {"figures_drawn": False}})
    >>> [cell.cell_type for cell in executed_notebook(run).cells], len(run.cells)
    (['markdown', 'code'], 1)
    >>> run.metadata["rootlocus_grader"]["figures_drawn"] = True
    >>> len(executed_notebook(run).cells)
    1
    """
    clean = scrub_notebook(notebook)
    section = clean.metadata.get(GRADER_KEY)
    if isinstance(section, dict) and section.get(FIGURES_DRAWN) is False:
        clean["cells"] = [nbformat.v4.new_markdown_cell(FIGURES_NOTE), *clean.cells]
    return clean
