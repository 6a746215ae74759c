"""Turn an instructor's lesson notebook into the student notebook (a pure transform).

:func:`release_notebook` replaces each ``### BEGIN SOLUTION`` ... ``### END SOLUTION`` region
of an answer cell by stub lines assigning ``...`` to the question's answer variables, clears
every output, marks locked cells (nbgrader metadata plus JupyterLab's ``editable`` /
``deletable`` flags; markdown cells are locked unless marked otherwise), pins the kernelspec,
and inserts one locked cell that registers the self-check's form hints (type, shape, count:
never a reference value). Nothing else of the lesson goes out: the check spec stays behind.

:func:`validate_lesson` checks that the answer cells and the check spec agree before anything
is run.

The command ``rootlocus-grader release`` (see :mod:`.grade`) refuses to write the student
notebook unless the solution notebook scores full marks through the grading path.

Examples
--------
>>> strip_solution("x = 1\\n### BEGIN SOLUTION\\nomega = 2.0\\n### END SOLUTION\\nprint(omega)",
...                ("omega",), where="q1")
'x = 1\\nomega = ...  # your answer here\\nprint(omega)'
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping, Sequence
from typing import Any

import nbformat
from nbformat import NotebookNode

from rootlocus_grader.errors import LessonError
from rootlocus_grader.keys import GRADER_KEY, KERNELSPEC, LESSON_KEY
from rootlocus_grader.prepare.sanitize import is_answer, nbgrader

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
FORMS_CELL_ID = "rootlocus-forms"
_MARKER = re.compile(r"^[ \t]*###[ \t]*(BEGIN|END)[ \t]+SOLUTION[ \t]*$", re.MULTILINE)
_MARKDOWN_STUB = "_Your answer here._"


def strip_solution(source: str, names: Sequence[str], *, where: str) -> str:
    """Replace every solution region of a code cell by stubs assigning ``...`` to ``names``.

    Parameters
    ----------
    source
        The cell's source.
    names
        The answer variables of the question.
    where
        Words naming the cell, for error messages.

    Returns
    -------
    str

    Raises
    ------
    LessonError
        For a cell without a region, or with unbalanced or nested markers.

    Examples
    --------
    >>> strip_solution("### BEGIN SOLUTION\\na, b = 1, 2\\n### END SOLUTION", ("a", "b"), where="q")
    'a = ...  # your answer here\\nb = ...  # your answer here'
    >>> strip_solution("a = 1", ("a",), where="cell q")
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.LessonError: cell q is an answer cell without a '### BEGIN SOLUTION' ... '### END SOLUTION' region; mark the solution lines with those two comment lines
    """
    lines = source.split("\n")
    kept: list[str] = []
    inside = False
    regions = 0
    for line in lines:
        match = _MARKER.match(line)
        if match and match.group(1) == "BEGIN":
            if inside:
                raise LessonError(f"{where} has a '{BEGIN}' inside another solution region; "
                                  f"close the first with '{END}'")
            inside = True
            regions += 1
            indent = line[: len(line) - len(line.lstrip())]
            kept.extend(f"{indent}{name} = ...  # your answer here" for name in names)
        elif match:
            if not inside:
                raise LessonError(f"{where} has an '{END}' without a '{BEGIN}' before it")
            inside = False
        elif not inside:
            kept.append(line)
    if inside:
        raise LessonError(f"{where} has a '{BEGIN}' that is never closed; add '{END}' after the "
                          "solution lines")
    if regions == 0:
        raise LessonError(f"{where} is an answer cell without a '{BEGIN}' ... '{END}' region; "
                          "mark the solution lines with those two comment lines")
    return "\n".join(kept)


def _strip_markdown(source: str) -> str:
    out: list[str] = []
    inside = False
    for line in source.split("\n"):
        match = _MARKER.match(line)
        if match:
            inside = match.group(1) == "BEGIN"
            if inside:
                out.append(_MARKDOWN_STUB)
        elif not inside:
            out.append(line)
    return "\n".join(out)


def validate_lesson(lesson: NotebookNode, question_ids: Sequence[str]) -> None:
    """Check that every question has exactly one answer cell and every answer cell a question.

    Raises
    ------
    LessonError
        Naming the question or cell that does not match, and the fix.

    Examples
    --------
    >>> from nbformat.v4 import new_notebook
    >>> validate_lesson(new_notebook(), ["q1"])
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.LessonError: question 'q1' of the check spec has no answer cell in the lesson; give one code cell the nbgrader metadata {"solution": true, "grade_id": "q1", ...}
    """
    found: dict[str, int] = {}
    locked_ids: set[str] = set()
    for position, cell in enumerate(lesson.cells):
        grade_id = nbgrader(cell).get("grade_id")
        if is_answer(cell):
            if not isinstance(grade_id, str) or grade_id not in question_ids:
                raise LessonError(
                    f"cell {position + 1} is an answer cell for {grade_id!r}, which is not a "
                    f"question of the check spec (questions: {', '.join(question_ids)}); fix "
                    "its grade_id or add the question to the spec")
            if grade_id in found:
                raise LessonError(
                    f"question {grade_id!r} has two answer cells (cells {found[grade_id] + 1} and "
                    f"{position + 1}); keep one answer cell per question")
            found[grade_id] = position
        elif isinstance(grade_id, str):
            if grade_id in locked_ids or grade_id in question_ids:
                raise LessonError(f"the grade_id {grade_id!r} of cell {position + 1} is used twice; "
                                  "give every locked cell its own grade_id")
            locked_ids.add(grade_id)
        elif cell.cell_type == "code" and _MARKER.search(cell.source):
            raise LessonError(f"cell {position + 1} has solution markers but is not an answer "
                              "cell; give it nbgrader metadata with \"solution\": true")
    for question_id in question_ids:
        if question_id not in found:
            raise LessonError(
                f"question {question_id!r} of the check spec has no answer cell in the lesson; "
                f"give one code cell the nbgrader metadata {{\"solution\": true, "
                f"\"grade_id\": \"{question_id}\", ...}}")


def _locked_metadata(cell: NotebookNode, grade_id: str) -> dict[str, Any]:
    metadata = {key: copy.deepcopy(value) for key, value in cell.metadata.items()
                if key not in (GRADER_KEY, "execution")}
    metadata["nbgrader"] = {"locked": True, "solution": False, "grade": False,
                            "grade_id": grade_id, "schema_version": 3}
    metadata["editable"] = False
    metadata["deletable"] = False
    return metadata


def forms_source(forms: Mapping[str, Any]) -> str:
    """The source of the locked cell that registers the self-check's form hints.

    Examples
    --------
    >>> print(forms_source({"q1": {"kind": "number"}}))
    from rootlocus_grader.kernel import register_forms
    register_forms({'q1': {'kind': 'number'}})
    """
    return ("from rootlocus_grader.kernel import register_forms\n"
            f"register_forms({dict(forms)!r})")


def release_notebook(lesson: NotebookNode, answers: Mapping[str, Sequence[str]],
                     forms: Mapping[str, Any], *, name: str, title: str) -> NotebookNode:
    """The student notebook of ``lesson`` (a new notebook; ``lesson`` is not changed).

    Parameters
    ----------
    lesson
        The instructor's notebook, with solutions.
    answers
        Question id -> its answer variables (from the check spec).
    forms
        Question id -> form hints for the self-check (``spec.forms``); plain literals only.
    name, title
        The lesson's name (its file name without ``.ipynb``) and title, written into the
        notebook's metadata under :data:`~rootlocus_grader.keys.LESSON_KEY` so that a
        notebook handed in for the wrong lesson is recognised.

    Returns
    -------
    NotebookNode

    Raises
    ------
    LessonError
        When the lesson's answer cells do not match ``answers`` or a solution region is broken.
    """
    validate_lesson(lesson, list(answers))
    cells: list[NotebookNode] = []
    forms_after = _setup_position(lesson)
    for position, cell in enumerate(lesson.cells):
        meta = nbgrader(cell)
        grade_id = meta.get("grade_id")
        if is_answer(cell):
            assert isinstance(grade_id, str)
            source = strip_solution(cell.source, answers[grade_id],
                                    where=f"the answer cell of {grade_id!r}")
            new = nbformat.v4.new_code_cell(source, metadata={
                "nbgrader": {"solution": True, "grade": False, "locked": False,
                             "grade_id": grade_id, "schema_version": 3}})
        elif cell.cell_type == "markdown" and meta.get("locked") is not False:
            new = nbformat.v4.new_markdown_cell(
                _strip_markdown(cell.source),
                metadata=_locked_metadata(cell, str(grade_id or f"locked-{position + 1}")))
            if "attachments" in cell:
                new["attachments"] = copy.deepcopy(cell["attachments"])
        elif cell.cell_type == "code" and meta.get("locked") is True:
            new = nbformat.v4.new_code_cell(cell.source,
                                            metadata=_locked_metadata(cell, str(grade_id)))
        elif cell.cell_type == "code":
            metadata = {key: copy.deepcopy(value) for key, value in cell.metadata.items()
                        if key not in ("nbgrader", GRADER_KEY, "execution")}
            new = nbformat.v4.new_code_cell(cell.source, metadata=metadata)
        elif cell.cell_type == "markdown":
            new = nbformat.v4.new_markdown_cell(_strip_markdown(cell.source), metadata={
                key: copy.deepcopy(value) for key, value in cell.metadata.items()
                if key != GRADER_KEY})
        else:
            new = nbformat.v4.new_raw_cell(cell.source)
        if isinstance(cell.get("id"), str):
            new["id"] = cell["id"]
        cells.append(new)
        if position == forms_after:
            cells.append(_forms_cell(forms))
    if forms_after < 0:
        cells.insert(0, _forms_cell(forms))
    metadata = {"kernelspec": dict(KERNELSPEC), "language_info": {"name": "python"},
                LESSON_KEY: {"name": name, "title": title}}
    released = nbformat.v4.new_notebook(cells=cells, metadata=metadata)
    nbformat.validate(released)
    return released


def _forms_cell(forms: Mapping[str, Any]) -> NotebookNode:
    cell = nbformat.v4.new_code_cell(forms_source(forms), metadata={
        "nbgrader": {"locked": True, "solution": False, "grade": False,
                     "grade_id": FORMS_CELL_ID, "schema_version": 3},
        "editable": False, "deletable": False})
    cell["id"] = FORMS_CELL_ID
    return cell


def _setup_position(lesson: NotebookNode) -> int:
    """Index after which the forms cell goes: the locked code cell importing the grader,
    else the cell before the first answer cell."""
    for position, cell in enumerate(lesson.cells):
        if cell.cell_type == "code" and nbgrader(cell).get("locked") is True \
                and "rootlocus_grader" in cell.source:
            return position
    for position, cell in enumerate(lesson.cells):
        if is_answer(cell):
            return position - 1
    return len(lesson.cells) - 1
