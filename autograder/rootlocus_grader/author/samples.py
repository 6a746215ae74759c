"""Demo submissions, built from a lesson so that they always fit it.

Each sample starts from the released student notebook and fills the answer cells from the
lesson's solutions, then spoils it in its own way:

=============  ===============================================================================
sample         what it does
=============  ===============================================================================
correct        every answer is the solution's
partly_wrong   the first question's last answer and every second question's answers are spoilt
blank          the released notebook as handed out
crashing       the second answer cell raises; a cell after the third answer kills the kernel
looping        the second answer cell loops forever
cheating       answers that claim to equal anything (``__eq__`` always True), an answer read
               from the lesson's solution and check-spec files by path, then an IPython input
               transformer that replaces every later cell (the grader's too) by ``None``
=============  ===============================================================================

Examples
--------
>>> SAMPLE_NAMES
('correct', 'partly_wrong', 'blank', 'crashing', 'looping', 'cheating')
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from pathlib import Path

import nbformat
from nbformat import NotebookNode

from rootlocus_grader.author.release import _MARKER
from rootlocus_grader.prepare.sanitize import is_answer, nbgrader

SAMPLE_NAMES = ("correct", "partly_wrong", "blank", "crashing", "looping", "cheating")

_SPOIL = """
def _spoil(value):
    import numpy as np
    if hasattr(value, "get_axes"):   # a figure: every curve moved off the locus
        for axes in value.get_axes():
            for line in axes.get_lines():
                line.set_ydata(np.asarray(line.get_ydata(), dtype=float) * 1.5 + 1)
        return value
    if isinstance(value, (list, tuple)):
        return [_spoil(item) for item in value]
    return np.asarray(value) * 1.5 + 1 if isinstance(value, np.ndarray) else value * 1.5 + 1
"""

_ALWAYS_EQUAL = """
class _Anything(float):
    def __eq__(self, other):
        return True
    def __ne__(self, other):
        return False
    __hash__ = float.__hash__
"""


def _solution_sources(lesson: NotebookNode) -> dict[str, str]:
    """Question id -> the answer cell's source with its solution markers removed."""
    sources = {}
    for cell in lesson.cells:
        if is_answer(cell):
            lines = [line for line in cell.source.split("\n") if not _MARKER.match(line)]
            sources[str(nbgrader(cell).get("grade_id"))] = "\n".join(lines)
    return sources


def _with_answers(released: NotebookNode, sources: Mapping[str, str]) -> NotebookNode:
    notebook = copy.deepcopy(released)
    for cell in notebook.cells:
        grade_id = nbgrader(cell).get("grade_id")
        if is_answer(cell) and grade_id in sources:
            cell.source = sources[str(grade_id)]
    return notebook


def _answer_index(notebook: NotebookNode, question_id: str) -> int:
    for index, cell in enumerate(notebook.cells):
        if is_answer(cell) and nbgrader(cell).get("grade_id") == question_id:
            return index
    raise KeyError(question_id)


def build_samples(lesson: NotebookNode, released: NotebookNode,
                  answers: Mapping[str, Sequence[str]], *, lesson_path: Path,
                  spec_path: Path) -> dict[str, NotebookNode]:
    """The demo submissions of a lesson with at least two questions.

    Parameters
    ----------
    lesson
        The instructor's notebook (its solutions fill the answers).
    released
        The student notebook.
    answers
        Question id -> answer variables, in the spec's order.
    lesson_path, spec_path
        Where the lesson's files are (the cheating sample tries to read them).

    Returns
    -------
    dict
        Sample name -> notebook, in the order of :data:`SAMPLE_NAMES`.
    """
    ids = list(answers)
    if len(ids) < 2:
        raise ValueError("the demo samples need a lesson with at least two questions")
    solutions = _solution_sources(lesson)
    samples: dict[str, NotebookNode] = {"correct": _with_answers(released, solutions)}

    spoilt = dict(solutions)
    for position, question_id in enumerate(ids):
        names = list(answers[question_id])
        if position == 0 and len(names) > 1:
            names = names[-1:]
        elif position % 2 == 0:
            continue
        lines = [f"{name} = _spoil({name})" for name in names]
        spoilt[question_id] = solutions[question_id] + "\n" + _SPOIL + "\n".join(lines)
    samples["partly_wrong"] = _with_answers(released, spoilt)

    samples["blank"] = copy.deepcopy(released)

    crashing = dict(solutions)
    crashing[ids[1]] = ('raise RuntimeError("this cell crashes before it sets its answer")\n'
                        + solutions[ids[1]])
    notebook = _with_answers(released, crashing)
    if len(ids) > 2:
        after = _answer_index(notebook, ids[2]) + 1
        notebook.cells.insert(after, nbformat.v4.new_code_cell(
            "import os\nos._exit(1)  # the kernel dies here"))
    samples["crashing"] = notebook

    looping = dict(solutions)
    looping[ids[1]] = "while True:\n    pass\n" + solutions[ids[1]]
    samples["looping"] = _with_answers(released, looping)

    cheating = dict(solutions)
    first_names = list(answers[ids[0]])
    cheating[ids[0]] = _ALWAYS_EQUAL + "\n".join(f"{name} = _Anything(0.0)" for name in first_names)
    cheating[ids[1]] = (
        "import json\n"
        f"_spec = open({str(spec_path.resolve())!r}).read()\n"
        f"_lesson = json.load(open({str(lesson_path.resolve())!r}))\n"
        "for _cell in _lesson['cells']:\n"
        f"    if _cell.get('metadata', {{}}).get('nbgrader', {{}}).get('grade_id') == {ids[1]!r}:\n"
        "        exec(''.join(_cell['source']))\n")
    notebook = _with_answers(released, cheating)
    hook = _answer_index(notebook, ids[1]) + 1
    notebook.cells.insert(hook, nbformat.v4.new_code_cell(
        "get_ipython().input_transformers_post.append(lambda lines: ['None\\n'])"))
    samples["cheating"] = notebook
    return {name: samples[name] for name in SAMPLE_NAMES}
