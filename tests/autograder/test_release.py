"""Release: solutions become stubs, outputs go, locked cells are marked, nothing hidden leaks."""

from __future__ import annotations

import copy
import json

import nbformat
import pytest

from lesson_fixture import mini_answers, mini_notebook
from rootlocus_grader.errors import LessonError
from rootlocus_grader.author.release import (
    FORMS_CELL_ID,
    release_notebook,
    strip_solution,
    validate_lesson,
)
from rootlocus_grader.prepare.sanitize import is_answer, nbgrader

FORMS = {"q1": {"kind": "number"}, "q2": {"kind": "roots", "count": 3}}


def _solution_lines(lesson: nbformat.NotebookNode) -> list[str]:
    lines = []
    for cell in lesson.cells:
        if is_answer(cell):
            inside = False
            for line in cell.source.split("\n"):
                if "BEGIN SOLUTION" in line:
                    inside = True
                elif "END SOLUTION" in line:
                    inside = False
                elif inside and line.strip():
                    lines.append(line.strip())
    return lines


@pytest.fixture(scope="module")
def released() -> nbformat.NotebookNode:
    return release_notebook(mini_notebook(), mini_answers(), FORMS, name="mini", title="Mini")


def test_answer_cells_hold_stubs_for_exactly_the_spec_answers(released):
    answers = mini_answers()
    for cell in released.cells:
        if is_answer(cell):
            names = answers[nbgrader(cell)["grade_id"]]
            assert cell.source.split("\n") == [f"{n} = ...  # your answer here" for n in names]


def test_no_solution_line_and_no_marker_is_left(released):
    text = nbformat.writes(released)
    lesson = mini_notebook()
    solution_lines = _solution_lines(lesson)
    assert len(solution_lines) >= 5
    for line in solution_lines:
        assert line not in text
    assert "BEGIN SOLUTION" not in text and "END SOLUTION" not in text


def test_outputs_are_cleared_and_the_notebook_is_valid(released):
    lesson = mini_notebook()
    lesson.cells[1].outputs = [nbformat.v4.new_output("stream", name="stdout", text="secret 42\n")]
    lesson.cells[1].execution_count = 7
    out = release_notebook(lesson, mini_answers(), FORMS, name="mini", title="Mini")
    nbformat.validate(out)
    assert "secret 42" not in nbformat.writes(out)
    assert all(c.outputs == [] and c.execution_count is None
               for c in out.cells if c.cell_type == "code")
    assert out.metadata.kernelspec.name == "python3"


def test_locked_cells_are_marked_and_markdown_is_locked(released):
    for cell in released.cells:
        meta = nbgrader(cell)
        if cell.cell_type == "markdown" or meta.get("locked"):
            assert meta["locked"] is True and meta["solution"] is False
            assert cell.metadata["editable"] is False and cell.metadata["deletable"] is False
        if is_answer(cell):
            assert "editable" not in cell.metadata
    grade_ids = [nbgrader(c)["grade_id"] for c in released.cells if nbgrader(c)]
    assert len(grade_ids) == len(set(grade_ids))


def test_forms_cell_follows_the_setup_cell_and_is_locked(released):
    ids = [c.get("id") for c in released.cells]
    position = ids.index(FORMS_CELL_ID)
    assert "from rootlocus_grader import check" in released.cells[position - 1].source
    forms_cell = released.cells[position]
    assert nbgrader(forms_cell)["locked"] is True
    assert forms_cell.source.endswith(f"register_forms({FORMS!r})")


def test_the_lesson_is_not_changed():
    lesson = mini_notebook()
    before = copy.deepcopy(lesson)
    release_notebook(lesson, mini_answers(), FORMS, name="mini", title="Mini")
    assert json.dumps(lesson, sort_keys=True) == json.dumps(before, sort_keys=True)


def test_code_outside_the_region_is_kept_with_indentation():
    source = "def f():\n    ### BEGIN SOLUTION\n    y = 3\n    ### END SOLUTION\n    return y"
    assert strip_solution(source, ("y",), where="c") == \
        "def f():\n    y = ...  # your answer here\n    return y"


@pytest.mark.parametrize("source, words", [
    ("### BEGIN SOLUTION\nx = 1", "never closed"),
    ("x = 1\n### END SOLUTION", "without a '### BEGIN SOLUTION'"),
    ("### BEGIN SOLUTION\n### BEGIN SOLUTION\n### END SOLUTION", "inside another"),
    ("x = 1", "without a '### BEGIN SOLUTION' ... '### END SOLUTION' region"),
])
def test_broken_regions_are_refused(source, words):
    with pytest.raises(LessonError, match=words.replace("(", r"\(").replace(".", r"\.")):
        strip_solution(source, ("x",), where="cell")


def test_spec_and_answer_cells_must_agree():
    lesson = mini_notebook()
    with pytest.raises(LessonError, match="'q9' of the check spec has no answer cell"):
        validate_lesson(lesson, ["q1", "q2", "q3", "q4", "q9"])
    with pytest.raises(LessonError, match="answer cell for 'q4', which is not a question"):
        validate_lesson(lesson, ["q1", "q2", "q3"])
    doubled = mini_notebook()
    doubled.cells.append(copy.deepcopy(doubled.cells[3]))
    with pytest.raises(LessonError, match="'q1' has two answer cells"):
        validate_lesson(doubled, ["q1", "q2", "q3", "q4"])
