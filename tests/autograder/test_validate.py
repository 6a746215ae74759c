"""``rootlocus-grader validate``: each kind of authoring mistake, found before anything runs."""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path

import nbformat
import pytest

from lesson_fixture import MINI, MINI_SPEC
from rootlocus_grader.author.validate import validate
from rootlocus_grader.cli import main
from rootlocus_grader.errors import LessonError

LESSONS = sorted((Path(__file__).resolve().parents[2] / "lessons").glob("[0-9][0-9]_*.ipynb"))


def _copy(tmp_path: Path) -> tuple[Path, Path]:
    lesson, spec = tmp_path / "mini.ipynb", tmp_path / "mini.checks.toml"
    shutil.copy(MINI, lesson)
    shutil.copy(MINI_SPEC, spec)
    return lesson, spec


def _edit(lesson: Path, change) -> None:
    notebook = nbformat.read(str(lesson), as_version=4)
    change(notebook.cells)
    lesson.write_text(json.dumps(notebook))     # as saved, without nbformat's repairs


def _messages(lesson: Path) -> list[str]:
    return [str(problem) for problem in validate(lesson)]


@pytest.mark.parametrize("lesson", [MINI, *LESSONS], ids=lambda p: p.name)
def test_every_lesson_of_the_kit_is_valid(lesson):
    assert validate(lesson) == []


def test_an_answer_cell_without_metadata_is_named_with_the_fix(tmp_path):
    lesson, _ = _copy(tmp_path)
    _edit(lesson, lambda cells: cells[8].metadata.pop("nbgrader"))
    messages = _messages(lesson)
    assert len(messages) == 2, messages
    assert "cell 9: has solution markers but no answer-cell metadata" in messages[0]
    assert "question 'q2': has no answer cell" in messages[1]
    assert '"grade_id": "q2"' in messages[1]


def test_unbalanced_and_misspelt_markers(tmp_path):
    lesson, _ = _copy(tmp_path)

    def change(cells):
        cells[3].source = cells[3].source.replace("### END SOLUTION", "")
        cells[8].source = cells[8].source.replace("### BEGIN SOLUTION", "## BEGIN SOLUTION")
    _edit(lesson, change)
    messages = _messages(lesson)
    assert any("cell 4 ('q1'): has a '### BEGIN SOLUTION' that is never closed" in m
               for m in messages), messages
    assert any("cell 9 ('q2')" in m and "'## BEGIN SOLUTION' is not a marker" in m
               for m in messages), messages


def test_answer_names_the_solution_never_assigns(tmp_path):
    lesson, spec = _copy(tmp_path)
    spec.write_text(spec.read_text().replace('answers = ["poles"]', 'answers = ["pole"]'))
    messages = _messages(lesson)
    assert len(messages) == 1, messages
    assert "'q2', whose answers are pole, but its solution region never assigns pole" \
        in messages[0]


def test_unknown_question_and_duplicate_ids(tmp_path):
    lesson, _ = _copy(tmp_path)

    def change(cells):
        cells[11].metadata["nbgrader"]["grade_id"] = "q9"
        cells[6].metadata["nbgrader"]["grade_id"] = "setup"
    _edit(lesson, change)
    messages = _messages(lesson)
    assert any("cell 12 ('q9'): is an answer cell for 'q9', which is not a question" in m
               for m in messages), messages
    assert any("cell 7 ('setup'): uses the grade_id 'setup' of cell 2" in m
               for m in messages), messages
    assert any("question 'q3': has no answer cell" in m for m in messages), messages


def test_every_wrong_question_of_the_spec_at_once(tmp_path):
    lesson, spec = _copy(tmp_path)
    text = spec.read_text().replace("rtol = 1e-3", "rtl = 1e-3").replace(
        "tolerance = 0.02", "tolerance = -1").replace('check = "roots"', 'check = "rootz"')
    spec.write_text(text)
    messages = _messages(lesson)
    assert [m.split(": question ")[1].split(":")[0] for m in messages[:3]] == \
        ["'q1'", "'q2'", "'q4'"], messages
    assert "no parameter 'rtl'" in messages[0] and "unknown check kind 'rootz'" in messages[1]


def test_significant_figures_in_the_text_and_a_tolerance_that_refuses_them(tmp_path):
    lesson, spec = _copy(tmp_path)
    _edit(lesson, lambda cells: setattr(
        cells[2], "source", cells[2].source + "\n\nGive both to four significant figures."))
    assert validate(lesson) == []                           # rtol 1e-3 admits 4 figures
    spec.write_text(spec.read_text().replace("rtol = 1e-3", "rtol = 1e-4", 1))
    messages = _messages(lesson)
    assert len(messages) == 1, messages
    assert "question 'q1': its text asks for 4 significant figures" in messages[0]
    assert "set rtol to at least 0.0005" in messages[0]


def test_the_command_exits_1_and_release_refuses_before_running(tmp_path):
    lesson, _ = _copy(tmp_path)
    _edit(lesson, lambda cells: cells[8].metadata.pop("nbgrader"))
    out, err = io.StringIO(), io.StringIO()
    assert main(["validate", str(lesson)], stdout=out, stderr=err) == 1
    assert "2 problems found" in err.getvalue()
    err = io.StringIO()
    assert main(["release", str(lesson), "--out", str(tmp_path / "r"), "--sandbox", "none"],
                stdout=io.StringIO(), stderr=err) == 1
    assert "nothing was run" in err.getvalue() and "cell 9" in err.getvalue()
    assert not (tmp_path / "r").exists()


def test_require_valid_lists_every_problem():
    from rootlocus_grader.author.validate import require_valid

    with pytest.raises(LessonError, match="no such lesson notebook"):
        require_valid(Path("nowhere.ipynb"))
