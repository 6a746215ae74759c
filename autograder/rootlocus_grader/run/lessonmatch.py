"""Tell a notebook of another lesson from a tampered one, before running it.

Every lesson notebook opens with a markdown cell whose first line is its title heading, and the
released notebook keeps it locked. A submission whose first heading is that of another lesson
beside this one (``lessons/*.ipynb`` with a check spec) is that lesson's notebook, handed in
under the wrong assignment: it is reported as such (``malformed``, with a message naming both
lessons) instead of being run and marked tampered cell by cell.

Examples
--------
>>> nb = {"cells": [{"cell_type": "markdown", "source": ["# Lesson 1 — Modes\\n", "text"]}]}
>>> first_heading(json.dumps(nb).encode())
'# Lesson 1 — Modes'
>>> first_heading(b"not json") is None
True
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any


def _heading(notebook: Any) -> str | None:
    cells = notebook.get("cells") if isinstance(notebook, dict) else None
    if not isinstance(cells, list):
        return None
    for cell in cells:
        if not isinstance(cell, dict) or cell.get("cell_type") != "markdown":
            continue
        source = cell.get("source", "")
        text = "".join(source) if isinstance(source, list) else source
        if not isinstance(text, str):
            return None
        for line in text.splitlines():
            if line.strip():
                return line.strip() if line.lstrip().startswith("#") else None
        return None
    return None


def first_heading(raw: bytes) -> str | None:
    """The first line of a notebook's first markdown cell when it is a heading, else ``None``
    (also for anything that is not notebook JSON)."""
    try:
        return _heading(json.loads(raw))
    except (ValueError, RecursionError):
        return None


def sibling_headings(lesson_path: Path) -> dict[str, str]:
    """Heading -> lesson name, for the other lessons beside ``lesson_path`` (notebooks with a
    check spec), leaving out any whose heading equals this lesson's."""
    own = first_heading(lesson_path.read_bytes())
    found: dict[str, str] = {}
    for path in sorted(lesson_path.parent.glob("*.ipynb")):
        name = path.name.removesuffix(".ipynb")
        if path == lesson_path or not path.with_name(f"{name}.checks.toml").is_file():
            continue
        try:
            heading = first_heading(path.read_bytes())
        except OSError:
            continue
        if heading is not None and heading != own:
            found[heading] = name
    return found


def other_lesson(raw: bytes, headings: dict[str, str]) -> str | None:
    """The name of the other lesson whose notebook ``raw`` is, or ``None``."""
    heading = first_heading(raw)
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
