"""The student workspace ``kit.py lab`` opens: released notebooks, built once, refreshed when a
lesson changes, never over a student's work, never the solutions."""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path

import nbformat
import pytest

from lesson_fixture import MINI, MINI_SPEC
from rootlocus_grader.author.workspace import STATE_FILE, build_workspace, main
from rootlocus_grader.keys import LESSON_KEY

pytestmark = pytest.mark.kernel


@pytest.fixture
def lessons(tmp_path: Path) -> Path:
    folder = tmp_path / "lessons"
    folder.mkdir()
    shutil.copy(MINI, folder / "mini.ipynb")
    shutil.copy(MINI_SPEC, folder / "mini.checks.toml")
    (folder / "notes.ipynb").write_text(MINI.read_text())      # no check spec: not a lesson
    return folder


def _change_lesson(lesson: Path, words: str) -> None:
    notebook = nbformat.read(str(lesson), as_version=4)
    notebook.cells[0].source += f"\n\n{words}"
    nbformat.write(notebook, str(lesson))


def test_built_once_refreshed_on_change_and_a_students_work_is_kept(lessons, tmp_path):
    student, cache = tmp_path / "student", tmp_path / "cache"
    first = build_workspace(lessons, student, cache_dir=cache, progress=False)
    assert [(e.lesson, e.action) for e in first] == [("mini", "built")]
    notebook = student / "mini.ipynb"
    text = notebook.read_text()
    assert "BEGIN SOLUTION" not in text and "np.roots(den)" not in text
    assert json.loads(text)["metadata"][LESSON_KEY]["name"] == "mini"
    assert sorted(p.name for p in student.iterdir()) == [STATE_FILE, "mini.ipynb"]
    assert not any("references" in p.name for p in student.rglob("*"))

    again = build_workspace(lessons, student, cache_dir=cache, progress=False)
    assert [e.action for e in again] == ["current"] and notebook.read_text() == text

    _change_lesson(lessons / "mini.ipynb", "A new paragraph.")
    changed = build_workspace(lessons, student, cache_dir=cache, progress=False)
    assert [e.action for e in changed] == ["rebuilt"] and "A new paragraph." in notebook.read_text()

    mine = notebook.read_text().replace("omega_n = ...", "omega_n = 2.7")
    notebook.write_text(mine)
    _change_lesson(lessons / "mini.ipynb", "Another paragraph.")
    kept = build_workspace(lessons, student, cache_dir=cache, progress=False)
    assert [e.action for e in kept] == ["kept"] and notebook.read_text() == mine
    assert "rename your copy" in kept[0].sentence()


def test_a_broken_lesson_stops_the_build_with_its_problems(lessons, tmp_path):
    spec = lessons / "mini.checks.toml"
    spec.write_text(spec.read_text().replace('answers = ["poles"]', 'answers = ["pole"]'))
    err = io.StringIO()
    code = main([str(lessons), str(tmp_path / "student"), "--cache", str(tmp_path / "cache")],
                stdout=io.StringIO(), stderr=err)
    assert code == 1 and "never assigns pole" in err.getvalue()
    assert not (tmp_path / "student" / "mini.ipynb").exists()


def test_the_cache_may_not_live_in_the_workspace(lessons, tmp_path):
    with pytest.raises(ValueError, match="must not be inside"):
        build_workspace(lessons, tmp_path / "student", cache_dir=tmp_path / "student" / "c",
                        progress=False)
