"""A submission that is not a student notebook of the lesson: another lesson's (not graded), or
the instructor's solution notebook (graded as it is). Each gets one readable sentence, not a list
of locked cells."""

from __future__ import annotations

import csv
import io
import json
import shutil

import nbformat
import pytest

from lesson_fixture import MINI, MINI_SPEC, mini_answers, mini_notebook
from rootlocus_grader.author.release import release_notebook
from rootlocus_grader.cli import main
from rootlocus_grader.keys import LESSON_KEY
from rootlocus_grader.prepare.identify import (
    SOLUTION_NOTEBOOK_NOTE,
    is_solution_notebook,
    lesson_record,
    other_lesson,
    sibling_headings,
)


def _released(name: str, title: str) -> nbformat.NotebookNode:
    return release_notebook(mini_notebook(), mini_answers(), {}, name=name, title=title)


def test_the_released_notebook_names_its_lesson():
    released = _released("mini", "A small root-locus exercise")
    assert released.metadata[LESSON_KEY] == {"name": "mini", "title": "A small root-locus exercise"}
    assert lesson_record(released) == ("mini", "A small root-locus exercise")
    assert not is_solution_notebook(released)


def test_a_notebook_of_another_lesson_says_which_one():
    graded, other = _released("02_evans", "Evans' rules"), _released("03_poly", "Polynomials")
    assert other_lesson(other, "02_evans", {}) == "03_poly"
    assert other_lesson(graded, "02_evans", {}) is None


def test_the_instructors_notebook_is_recognised():
    assert is_solution_notebook(mini_notebook())
    assert other_lesson(mini_notebook(), "mini", sibling_headings(MINI)) is None   # graded as it is


def test_a_notebook_without_a_record_is_recognised_by_its_heading_only():
    old = _released("mini", "Mini")
    del old.metadata[LESSON_KEY]                     # released before records existed
    assert other_lesson(old, "mini", {}) is None
    old.cells[0].source = "# Lesson 5 — Feedback control\ntext"
    assert other_lesson(old, "mini", {"# Lesson 5 — Feedback control": "05_x"}) == "05_x"
    forged = _released("mini", "Mini")
    forged.metadata[LESSON_KEY] = {"name": ["not", "a", "string"]}
    assert other_lesson(forged, "mini", {}) is None


@pytest.mark.kernel
def test_grading_them_gives_one_clear_line_each(tmp_path):
    lesson = tmp_path / "mini.ipynb"
    shutil.copy(MINI, lesson)
    shutil.copy(MINI_SPEC, tmp_path / "mini.checks.toml")
    subs = tmp_path / "subs"
    subs.mkdir()
    shutil.copy(MINI, subs / "instructor.ipynb")
    other = _released("05_feedback_control", "Feedback control")
    nbformat.write(other, str(subs / "other.ipynb"))
    out, err = io.StringIO(), io.StringIO()
    code = main(["grade", str(lesson), str(subs), "--out", str(tmp_path / "out"),
                 "--sandbox", "none", "--backend", "fresh"], stdout=out, stderr=err)
    assert code == 0, err.getvalue()
    other = json.loads((tmp_path / "out" / "results" / "other.json").read_text())
    assert other["status"] == "malformed" and other["message"].startswith(
        "this is the notebook of lesson '05_feedback_control', not of lesson 'mini'")
    assert other["questions"] == {}
    instructor = json.loads((tmp_path / "out" / "results" / "instructor.json").read_text())
    assert instructor["status"] == "graded"
    assert instructor["total"] == instructor["max"] > 0
    assert instructor["notes"] == [SOLUTION_NOTEBOOK_NOTE]
    assert "locked cell" not in json.dumps(instructor)
    with (tmp_path / "out" / "grades.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 2
