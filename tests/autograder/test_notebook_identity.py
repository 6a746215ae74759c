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
    wrong_notebook,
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
    message = wrong_notebook(other, graded)
    assert message == ("this is the notebook of lesson 03_poly (Polynomials), not of lesson "
                       "02_evans (Evans' rules), which is being graded, so it was not graded; "
                       "hand in your notebook of lesson 02_evans")
    assert wrong_notebook(graded, graded) is None


def test_the_instructors_notebook_is_recognised():
    assert is_solution_notebook(mini_notebook())
    assert wrong_notebook(mini_notebook(), _released("mini", "Mini")) is None   # graded as it is


def test_a_notebook_without_a_record_is_left_to_sanitize():
    released = _released("mini", "Mini")
    old = _released("mini", "Mini")
    del old.metadata[LESSON_KEY]                     # released before records existed
    assert wrong_notebook(old, released) is None
    forged = _released("mini", "Mini")
    forged.metadata[LESSON_KEY] = {"name": ["not", "a", "string"]}
    assert wrong_notebook(forged, released) is None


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
        "this is the notebook of lesson 05_feedback_control (Feedback control), not of lesson mini")
    assert other["questions"] == {}
    instructor = json.loads((tmp_path / "out" / "results" / "instructor.json").read_text())
    assert instructor["status"] == "graded"
    assert instructor["total"] == instructor["max"] > 0
    assert instructor["notes"] == [SOLUTION_NOTEBOOK_NOTE]
    assert "locked cell" not in json.dumps(instructor)
    with (tmp_path / "out" / "grades.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 2
