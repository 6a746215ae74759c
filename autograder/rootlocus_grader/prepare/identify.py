"""Tell whether a submission is a student notebook of the lesson being graded.

Released notebooks carry their lesson's name and title in their metadata (under
:data:`~rootlocus_grader.keys.LESSON_KEY`), and JupyterLab keeps that metadata when the
student saves; every lesson notebook also opens with a locked markdown cell whose first line is
its title heading. :func:`other_lesson` reads the record, or where there is none (a notebook
released before records existed, or with its metadata cleared) compares the first heading with
those of the other lessons beside the one being graded. Another lesson's notebook gets the one
sentence of :func:`wrong_lesson_message` saying which lesson it is, and is not run, instead of
a list of locked cells that differ. :func:`is_solution_notebook` recognises the instructor's
lesson notebook (no lesson record, answer cells still holding their ``### BEGIN SOLUTION``
regions); it is graded as it is, with :data:`SOLUTION_NOTEBOOK_NOTE` as its one note instead of
one note per locked cell the student version has and it has not.

Examples
--------
>>> from nbformat.v4 import new_notebook
>>> released = new_notebook(metadata={"rootlocus_lesson": {"name": "02_evans", "title": "Evans"}})
>>> other = new_notebook(metadata={"rootlocus_lesson": {"name": "03_poly", "title": "Poly"}})
>>> other_lesson(other, "02_evans", {})
'03_poly'
>>> other_lesson(released, "02_evans", {}) is None
True
>>> untagged = {"cells": [{"cell_type": "markdown", "source": ["# Lesson 1 — Modes\\n", "text"]}]}
>>> other_lesson(untagged, "02_evans", {"# Lesson 1 — Modes": "01_modes"})
'01_modes'

"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from nbformat import NotebookNode

from rootlocus_grader.keys import LESSON_KEY
from rootlocus_grader.prepare.sanitize import is_answer

_MARKER = re.compile(r"^[ \t]*###[ \t]*BEGIN[ \t]+SOLUTION[ \t]*$", re.MULTILINE)
_MAX_TEXT = 200


def lesson_record(notebook: Mapping[str, Any]) -> tuple[str, str] | None:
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
    metadata = notebook.get("metadata") if isinstance(notebook, Mapping) else None
    record = metadata.get(LESSON_KEY) if isinstance(metadata, Mapping) else None
    if not isinstance(record, Mapping):
        return None
    name, title = record.get("name"), record.get("title", "")
    if not isinstance(name, str) or not name or not isinstance(title, str):
        return None
    return name[:_MAX_TEXT], title[:_MAX_TEXT]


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


def first_heading(notebook: Any) -> str | None:
    """The first line of a notebook's first markdown cell when it is a heading, else ``None``
    (also for anything that is not shaped like notebook JSON).

    Examples
    --------
    >>> first_heading({"cells": [{"cell_type": "markdown", "source": "# Lesson 2\\ntext"}]})
    '# Lesson 2'
    >>> first_heading({"cells": "not a list"}) is None
    True
    """
    cells = notebook.get("cells") if isinstance(notebook, Mapping) else None
    if not isinstance(cells, list):
        return None
    for cell in cells:
        if not isinstance(cell, Mapping) or cell.get("cell_type") != "markdown":
            continue
        source = cell.get("source", "")
        text = "".join(source) if isinstance(source, list) and all(
            isinstance(part, str) for part in source) else source
        if not isinstance(text, str):
            return None
        for line in text.splitlines():
            if line.strip():
                return line.strip()[:_MAX_TEXT] if line.lstrip().startswith("#") else None
        return None
    return None


def notebook_json(raw: bytes) -> Any:
    """``raw`` parsed as JSON, or ``None`` when it is not JSON (read only to recognise it)."""
    try:
        return json.loads(raw)
    except (ValueError, RecursionError):
        return None


def sibling_headings(lesson_path: Path) -> dict[str, str]:
    """Heading -> lesson name, for the other lessons beside ``lesson_path`` (notebooks with a
    check spec), leaving out any whose heading equals this lesson's."""
    own = first_heading(notebook_json(lesson_path.read_bytes()))
    found: dict[str, str] = {}
    for path in sorted(lesson_path.parent.glob("*.ipynb")):
        name = path.name.removesuffix(".ipynb")
        if path == lesson_path or not path.with_name(f"{name}.checks.toml").is_file():
            continue
        try:
            heading = first_heading(notebook_json(path.read_bytes()))
        except OSError:
            continue
        if heading is not None and heading != own:
            found[heading] = name
    return found


def other_lesson(notebook: Any, lesson: str, headings: Mapping[str, str]) -> str | None:
    """The name of the other lesson whose notebook ``notebook`` is, or ``None``.

    Parameters
    ----------
    notebook
        The notebook handed in, as parsed JSON or a NotebookNode (anything else gives ``None``).
    lesson
        The name of the lesson being graded.
    headings
        :func:`sibling_headings` of that lesson: consulted only for a notebook without a
        lesson record.
    """
    record = lesson_record(notebook) if isinstance(notebook, Mapping) else None
    if record is not None:
        return record[0] if record[0] != lesson else None
    heading = first_heading(notebook)
    return headings.get(heading) if heading is not None else None


def wrong_lesson_message(other: str, lesson: str) -> str:
    """What a student is told whose notebook is another lesson's.

    Examples
    --------
    >>> wrong_lesson_message("01_modes", "02_evans")
    "this is the notebook of lesson '01_modes', not of lesson '02_evans', so it was not graded; hand in your 02_evans.ipynb for this assignment"
    """
    return (f"this is the notebook of lesson {other!r}, not of lesson {lesson!r}, so it was not "
            f"graded; hand in your {lesson}.ipynb for this assignment")


__all__ = ["SOLUTION_NOTEBOOK_NOTE", "first_heading", "is_solution_notebook", "lesson_record",
           "notebook_json", "other_lesson", "sibling_headings", "wrong_lesson_message"]
