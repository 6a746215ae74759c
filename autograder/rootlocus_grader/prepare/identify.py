"""Tell whether a submission is a student notebook of the lesson being graded.

Released notebooks carry their lesson's name and title in their metadata (under
:data:`~rootlocus_grader.keys.LESSON_KEY`), and JupyterLab keeps that metadata when the
student saves. :func:`wrong_notebook` compares it with the released notebook of the lesson
being graded: another lesson's notebook gets one sentence saying which lesson it is, instead of
a list of locked cells that differ. :func:`is_solution_notebook` recognises the instructor's
lesson notebook (no lesson record, answer cells still holding their ``### BEGIN SOLUTION``
regions); it is graded as it is, with :data:`SOLUTION_NOTEBOOK_NOTE` as its one note instead of
one note per locked cell the student version has and it has not. A notebook without a record
(released before records existed, or with its metadata cleared) is left to :func:`.sanitize`.

Examples
--------
>>> from nbformat.v4 import new_notebook
>>> released = new_notebook(metadata={"rootlocus_lesson": {"name": "02_evans", "title": "Evans"}})
>>> other = new_notebook(metadata={"rootlocus_lesson": {"name": "03_poly", "title": "Poly"}})
>>> print(wrong_notebook(other, released))
this is the notebook of lesson 03_poly (Poly), not of lesson 02_evans (Evans), which is being graded, so it was not graded; hand in your notebook of lesson 02_evans
>>> wrong_notebook(released, released) is None
True
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from nbformat import NotebookNode

from rootlocus_grader.keys import LESSON_KEY
from rootlocus_grader.prepare.sanitize import is_answer

_MARKER = re.compile(r"^[ \t]*###[ \t]*BEGIN[ \t]+SOLUTION[ \t]*$", re.MULTILINE)
_MAX_TEXT = 200


def lesson_record(notebook: NotebookNode) -> tuple[str, str] | None:
    """The ``(name, title)`` a released notebook's metadata names, or ``None`` without a
    well-formed record (both strings, the name non-empty; long texts are cut).

    Examples
    --------
    >>> from nbformat.v4 import new_notebook
    >>> lesson_record(new_notebook(metadata={"rootlocus_lesson": {"name": "01_x", "title": "X"}}))
    ('01_x', 'X')
    >>> lesson_record(new_notebook(metadata={"rootlocus_lesson": {"name": 3}})) is None
    True
    """
    record = notebook.get("metadata", {}).get(LESSON_KEY)
    if not isinstance(record, Mapping):
        return None
    name, title = record.get("name"), record.get("title", "")
    if not isinstance(name, str) or not name or not isinstance(title, str):
        return None
    return name[:_MAX_TEXT], title[:_MAX_TEXT]


def _named(record: tuple[str, str]) -> str:
    name, title = record
    return f"lesson {name} ({title})" if title and title != name else f"lesson {name}"


def is_solution_notebook(notebook: NotebookNode) -> bool:
    """True for an instructor's lesson notebook: no lesson record, and an answer cell that
    still holds a ``### BEGIN SOLUTION`` region (released notebooks have stubs there).

    Examples
    --------
    >>> from nbformat.v4 import new_notebook, new_code_cell
    >>> answer = new_code_cell("### BEGIN SOLUTION\\nx = 2\\n### END SOLUTION",
    ...                        metadata={"nbgrader": {"solution": True, "grade_id": "q1"}})
    >>> is_solution_notebook(new_notebook(cells=[answer]))
    True
    """
    return lesson_record(notebook) is None and any(
        is_answer(cell) and _MARKER.search(cell.source) for cell in notebook.cells)


SOLUTION_NOTEBOOK_NOTE = (
    "This is the instructor's solution notebook of the lesson, not a student version: its "
    "answer cells hold the '### BEGIN SOLUTION' regions that the student version replaces by "
    "stubs. It was graded as it is. Students work in and hand in the released notebook "
    "(python3 kit.py lab opens those).")
"""The one note on a graded instructor notebook (see :func:`is_solution_notebook`)."""


def wrong_notebook(submission: NotebookNode, released: NotebookNode) -> str | None:
    """Why ``submission`` is not a student notebook of ``released``'s lesson, or ``None``.

    Parameters
    ----------
    submission
        The notebook handed in (as read, before sanitizing).
    released
        The released student notebook of the lesson being graded.

    Returns
    -------
    str or None
        One sentence for the student when it is another lesson's notebook, saying what to hand
        in instead.
    """
    wanted = lesson_record(released)
    if wanted is None:
        return None
    found = lesson_record(submission)
    if found is None or found[0] == wanted[0]:
        return None
    return (f"this is the notebook of {_named(found)}, not of {_named(wanted)}, which is being "
            f"graded, so it was not graded; hand in your notebook of lesson {wanted[0]}")


__all__ = ["SOLUTION_NOTEBOOK_NOTE", "is_solution_notebook", "lesson_record", "wrong_notebook"]
