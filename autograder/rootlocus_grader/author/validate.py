"""Find a lesson's metadata, marker and spec mistakes before anything runs.

:func:`validate` reads a lesson notebook and its check spec (nothing is executed, so it takes
about a second) and lists every problem it finds, each naming the cell or question and saying
what to do:

- the check spec itself (syntax, keys, ids, points, comparator kinds and parameters), every
  question at once (:func:`~rootlocus_grader.author.spec.spec_problems`);
- answer cells: one per question, each naming a question of the spec, with balanced
  ``### BEGIN SOLUTION`` / ``### END SOLUTION`` markers whose region assigns every answer
  variable of its question; solution markers in a cell without answer-cell metadata;
- a ``grade_id`` used twice; a locus question's ``system`` variables never
  assigned anywhere in the notebook;
- a question whose text asks for N significant figures while its tolerance does not admit an
  answer rounded to N figures (:func:`~rootlocus_grader.author.spec.tolerance_admits_figures`).

``rootlocus-grader validate LESSON`` prints the problems and exits 1 when there are any;
``rootlocus-grader release`` runs it first.

Examples
--------
>>> figures_asked("Give both to at least four significant figures.")
4
>>> figures_asked("The data were rounded to four significant figures.") is None
True
"""

from __future__ import annotations

import ast
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nbformat import NotebookNode

from rootlocus_grader.author.spec import tolerance_admits_figures
from rootlocus_grader.errors import LessonError
from rootlocus_grader.prepare.sanitize import is_answer, nbgrader

_MARKER = re.compile(r"^[ \t]*###[ \t]*(BEGIN|END)[ \t]+SOLUTION[ \t]*$", re.MULTILINE)
_NEAR_MARKER = re.compile(r"^[ \t]*#+[ \t]*(BEGIN|END)[ \t_]*SOLUTION", re.MULTILINE | re.IGNORECASE)
_NUMBER_WORDS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7,
                 "eight": 8, "nine": 9, "ten": 10}
_FIGURES = re.compile(r"(rounded\s+)?\bto\s+(?:at\s+least\s+)?(\d+|[a-z]+)\s+significant\s+"
                      r"(?:figures|digits)", re.IGNORECASE)
_EXERCISE = re.compile(r"^#+\s.*\b{id}\b", re.MULTILINE)


@dataclass(frozen=True)
class Problem:
    """One mistake in a lesson: where it is (a cell, a question or the spec file) and what
    is wrong, with what to do."""

    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


def figures_asked(text: str) -> int | None:
    """The number of significant figures a question's text asks for, or ``None``.

    Phrases such as "to four significant figures" or "to at least 5 significant digits"
    count; "rounded to four significant figures" describes data and does not.
    """
    for match in _FIGURES.finditer(text):
        if match.group(1):
            continue
        word = match.group(2).lower()
        figures = int(word) if word.isdigit() else _NUMBER_WORDS.get(word)
        if figures:
            return figures
    return None


def _assigned(source: str) -> set[str] | None:
    """Names a piece of code assigns (``None`` when it is not plain Python, e.g. has magics)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return None
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Import | ast.ImportFrom):
            names.update((alias.asname or alias.name).split(".")[0] for alias in node.names)
    return names


def _region(source: str) -> tuple[str, str | None]:
    """The lines inside the solution regions of a cell, and what is wrong with its markers."""
    wrong = _marker_problem(source)
    if wrong is not None:
        near = [line.strip() for line in source.split("\n")
                if _NEAR_MARKER.match(line) and not _MARKER.match(line)]
        if near:
            wrong += (f" (the line {near[0]!r} is not a marker: write exactly "
                      "'### BEGIN SOLUTION' and '### END SOLUTION')")
        return "", wrong
    import textwrap

    kept, inside = [], False
    for line in source.split("\n"):
        match = _MARKER.match(line)
        if match:
            inside = match.group(1) == "BEGIN"
        elif inside:
            kept.append(line)
    return textwrap.dedent("\n".join(kept)), None


def _marker_problem(source: str) -> str | None:
    inside, regions = False, 0
    for line in source.split("\n"):
        match = _MARKER.match(line)
        if match and match.group(1) == "BEGIN":
            if inside:
                return ("has a '### BEGIN SOLUTION' inside another solution region; close the "
                        "first with '### END SOLUTION'")
            inside, regions = True, regions + 1
        elif match:
            if not inside:
                return "has an '### END SOLUTION' without a '### BEGIN SOLUTION' before it"
            inside = False
    if inside:
        return ("has a '### BEGIN SOLUTION' that is never closed; add '### END SOLUTION' after "
                "the solution lines")
    if regions == 0:
        return ("is an answer cell without a '### BEGIN SOLUTION' ... '### END SOLUTION' region; "
                "mark the solution lines with those two comment lines")
    return None


def _cell(position: int, cell: NotebookNode) -> str:
    grade_id = nbgrader(cell).get("grade_id")
    named = f" ({grade_id!r})" if isinstance(grade_id, str) else ""
    return f"cell {position + 1}{named}"


def _question_text(cells: Sequence[NotebookNode], question_id: str, answer_at: int) -> str:
    """The markdown a question's answer cell follows: from the heading naming the question (or
    the previous answer cell) to the answer cell."""
    heading = re.compile(_EXERCISE.pattern.format(id=re.escape(question_id)), re.MULTILINE)
    start = 0
    for position in range(answer_at - 1, -1, -1):
        cell = cells[position]
        if is_answer(cell):
            start = position + 1
            break
        if cell.cell_type == "markdown" and heading.search(cell.source):
            start = position
            break
    return "\n".join(cell.source for cell in cells[start:answer_at] if cell.cell_type == "markdown")


def notebook_problems(notebook: NotebookNode, questions: Sequence[Any]) -> list[Problem]:
    """Every mismatch between a lesson notebook and its check spec's ``questions``.

    Parameters
    ----------
    notebook
        The instructor's lesson notebook.
    questions
        The spec's questions (objects with ``id``, ``answers``, ``kind``, ``check``,
        ``system``), as :func:`~rootlocus_grader.author.spec.load_spec` gives them.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from nbformat.v4 import new_notebook, new_code_cell
    >>> q1 = SimpleNamespace(id="q1", answers=("x",), kind="number", check=None, system=None)
    >>> cell = new_code_cell("### BEGIN SOLUTION\\ny = 2\\n### END SOLUTION")
    >>> for problem in notebook_problems(new_notebook(cells=[cell]), [q1]):
    ...     print(problem)
    cell 1: has solution markers but no answer-cell metadata; give it the nbgrader metadata {"solution": true, "grade_id": "<question id>", "locked": false, "grade": false, "schema_version": 3}
    question 'q1': has no answer cell in the notebook; give the code cell holding its solution the nbgrader metadata {"solution": true, "grade_id": "q1", "locked": false, "grade": false, "schema_version": 3}
    """
    by_id = {q.id: q for q in questions}
    problems: list[Problem] = []
    answer_at: dict[str, int] = {}
    grade_ids: dict[str, int] = {}
    everywhere: set[str] = set()
    for position, cell in enumerate(notebook.cells):
        where = _cell(position, cell)
        if cell.cell_type == "code":
            everywhere |= _assigned(cell.source) or set()
        meta = nbgrader(cell)
        grade_id = meta.get("grade_id")
        if "nbgrader" in cell.get("metadata", {}) and not isinstance(cell.metadata["nbgrader"], dict):
            problems.append(Problem(where, "has nbgrader metadata that is not a JSON object; "
                                           "give it {\"grade_id\": ..., ...}"))
        if isinstance(grade_id, str):
            if grade_id in grade_ids:
                problems.append(Problem(where, f"uses the grade_id {grade_id!r} of cell "
                                               f"{grade_ids[grade_id] + 1}; every grade_id "
                                               "must be used once"))
            grade_ids.setdefault(grade_id, position)
        if is_answer(cell):
            if not isinstance(grade_id, str) or grade_id not in by_id:
                problems.append(Problem(where, f"is an answer cell for {grade_id!r}, which is not "
                                               "a question of the check spec (questions: "
                                               f"{', '.join(by_id) or 'none'}); fix its grade_id "
                                               "or add the question to the spec"))
                continue
            if grade_id in answer_at:
                continue  # reported above as a grade_id used twice
            answer_at[grade_id] = position
            region, wrong = _region(cell.source)
            if wrong:
                problems.append(Problem(where, wrong))
                continue
            question = by_id[grade_id]
            if question.kind == "locus" and len(question.answers) == 1:
                continue  # a figure answer is drawn, not necessarily assigned by name
            assigned = _assigned(region)
            if assigned is None:
                continue
            missing = [name for name in question.answers if name not in assigned]
            if missing:
                problems.append(Problem(
                    where, f"is the answer cell of {grade_id!r}, whose answers are "
                           f"{', '.join(question.answers)}, but its solution region never assigns "
                           f"{', '.join(missing)}; assign them there or fix the spec's answers"))
        elif cell.cell_type == "markdown" and meta.get("solution") is True:
            problems.append(Problem(where, "is a markdown cell marked as an answer cell; answers "
                                           "are read from code cells: make it a code cell or "
                                           "drop \"solution\": true"))
        elif _MARKER.search(cell.source) and cell.cell_type == "code":
            problems.append(Problem(where, "has solution markers but no answer-cell metadata; "
                                           "give it the nbgrader metadata {\"solution\": true, "
                                           "\"grade_id\": \"<question id>\", \"locked\": false, "
                                           "\"grade\": false, \"schema_version\": 3}"))
        elif cell.cell_type == "markdown" and _MARKER.search(cell.source):
            _, wrong = _region(cell.source)
            if wrong:
                problems.append(Problem(where, wrong))
    for question in questions:
        where = f"question {question.id!r}"
        if question.id not in answer_at:
            problems.append(Problem(
                where, "has no answer cell in the notebook; give the code cell holding its "
                       f"solution the nbgrader metadata {{\"solution\": true, \"grade_id\": "
                       f"\"{question.id}\", \"locked\": false, \"grade\": false, "
                       "\"schema_version\": 3}"))
            continue
        if question.system is not None:
            unset = [name for name in question.system if name not in everywhere]
            if unset:
                problems.append(Problem(where, f"names system = {list(question.system)}, but the "
                                               f"notebook never assigns {', '.join(unset)}; set "
                                               "them to the open loop's numerator and "
                                               "denominator coefficients"))
        figures = figures_asked(_question_text(notebook.cells, question.id,
                                               answer_at[question.id]))
        if figures is not None and question.check is not None \
                and not tolerance_admits_figures(question.check, figures):
            problems.append(Problem(
                where, f"its text asks for {figures} significant figures, but its tolerance "
                       f"({question.check!r}) fails some answers rounded to {figures} figures; "
                       f"set rtol to at least {5.0 * 10.0 ** -figures:g} or ask for more figures"))
    return problems


def _raw_questions(spec_path: Path) -> list[Any]:
    """Questions as far as a spec that does not load can be read (ids and answers only)."""
    import tomllib
    from types import SimpleNamespace

    try:
        data = tomllib.loads(spec_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return []
    out = []
    for table in data.get("questions", []) if isinstance(data.get("questions"), list) else []:
        if isinstance(table, dict) and isinstance(table.get("id"), str):
            answers = table.get("answers") if isinstance(table.get("answers"), list) else []
            system = table.get("system")
            out.append(SimpleNamespace(
                id=table["id"], answers=tuple(a for a in answers if isinstance(a, str)),
                kind=table.get("check"), check=None,
                system=tuple(system) if isinstance(system, list) and len(system) == 2
                and all(isinstance(n, str) for n in system) else None))
    return out


def validate(lesson_path: str | Path) -> list[Problem]:
    """Every problem of a lesson (notebook and check spec) found without running anything.

    Parameters
    ----------
    lesson_path
        The instructor's ``NAME.ipynb``; its spec is ``NAME.checks.toml`` beside it.

    Returns
    -------
    list of Problem
        Empty for a lesson that is ready to release.
    """
    from rootlocus_grader.author.spec import spec_problems
    from rootlocus_grader.prepare.sanitize import read_submission

    path = Path(lesson_path)
    if path.suffix != ".ipynb" or not path.is_file():
        return [Problem(str(path), "no such lesson notebook; give the path of the instructor's "
                                   "NAME.ipynb")]
    spec_path = path.with_name(path.name.removesuffix(".ipynb") + ".checks.toml")
    if not spec_path.is_file():
        return [Problem(str(spec_path), "the lesson has no check spec; write NAME.checks.toml "
                                        "beside NAME.ipynb (see docs/authoring.md)")]
    try:
        notebook = read_submission(path.read_bytes())
    except ValueError as error:
        return [Problem(str(path), f"the notebook is unreadable: {error}")]
    spec, spec_errors = spec_problems(spec_path)
    problems = [Problem(str(spec_path), text.removeprefix(f"{spec_path}: "))
                for text in spec_errors]
    questions = list(spec.questions) if spec is not None else _raw_questions(spec_path)
    problems += [Problem(f"{path.name}: {p.where}", p.message)
                 for p in notebook_problems(notebook, questions)]
    return problems


def require_valid(lesson_path: str | Path) -> None:
    """Raise :class:`~rootlocus_grader.errors.LessonError` listing every problem, if any."""
    problems = validate(lesson_path)
    if problems:
        listed = "\n".join(f"  {problem}" for problem in problems)
        raise LessonError(f"the lesson {str(lesson_path)!r} has {len(problems)} problem"
                          f"{'s' if len(problems) != 1 else ''}; nothing was run:\n{listed}")


__all__ = ["Problem", "figures_asked", "notebook_problems", "require_valid",
           "validate"]
