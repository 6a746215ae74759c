"""The course secret, the variant cell of a lesson, a class's draws, and what the commands refuse."""

from __future__ import annotations

import os
from pathlib import Path

import nbformat
import pytest
import sympy
from nbformat.v4 import new_code_cell, new_notebook

from rootlocus.variants import VariantFamily, ParameterRange, variant_for
from rootlocus.aircraft import V_N
from rootlocus_grader.author.secret import make_secret, read_secret
from rootlocus_grader.author.variants import (VARIANT_CELL_ID, class_variants, variant_key,
                                              variant_source, with_variant)
from rootlocus_grader.cli import main
from rootlocus_grader.errors import LessonError, SecretError
from rootlocus_grader.prepare.sanitize import sanitize

ROOT = Path(__file__).resolve().parents[2]
SECRET = "the instructor's secret for these tests"
LOCKED = {"nbgrader": {"locked": True, "solution": False, "grade": False,
                       "grade_id": VARIANT_CELL_ID, "schema_version": 3}}


def test_a_new_secret_is_private_and_never_overwritten(tmp_path):
    path = make_secret(tmp_path / "course.secret")
    assert path.stat().st_mode & 0o777 == 0o600
    first = read_secret(path)
    assert len(first) == 64 and int(first, 16) >= 0
    with pytest.raises(SecretError, match="exists already"):
        make_secret(path)
    assert read_secret(path) == first


def test_a_new_secret_is_private_whatever_the_umask(tmp_path):
    old = os.umask(0)
    try:
        path = make_secret(tmp_path / "course.secret")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o600


@pytest.mark.parametrize("content, mode, message", [
    (None, 0o600, "does not exist"),
    ("", 0o600, "is empty"),
    ("  \n", 0o600, "is empty"),
    ("short", 0o600, "fewer than 16"),
    ("0123456789abcdef0123", 0o644, "readable or writable by every user"),
    ("0123456789abcdef0123", 0o602, "readable or writable by every user"),
])
def test_unusable_secret_files_are_refused_with_the_fix(tmp_path, content, mode, message):
    path = tmp_path / "course.secret"
    if content is not None:
        path.write_text(content)
        path.chmod(mode)
    with pytest.raises(SecretError, match=message) as caught:
        read_secret(path)
    assert "course.secret" in str(caught.value)


def test_the_secret_command_writes_a_file_and_refuses_to_overwrite(tmp_path, capsys):
    target = tmp_path / "course.secret"
    assert main(["secret", "--out", str(target)]) == 0
    assert target.stat().st_mode & 0o777 == 0o600
    before = target.read_text()
    assert main(["secret", "--out", str(target)]) == 1
    assert "exists already" in capsys.readouterr().err
    assert target.read_text() == before


def _lesson_like(*cells):
    return new_notebook(cells=[new_code_cell("import rootlocus as rl", metadata={
        "nbgrader": {"locked": True, "grade_id": "setup"}}), *cells])


def test_with_variant_replaces_the_flight_condition_cell_and_keeps_it_locked():
    given = new_code_cell("condition = rl.example_flight_condition()", metadata=LOCKED)
    notebook = _lesson_like(given, new_code_cell("x = condition"))
    variant = variant_for("ann", SECRET)
    done = with_variant(notebook, variant)
    assert len(done.cells) == 3
    assert done.cells[1].source == variant_source(variant)
    assert done.cells[1].metadata == given.metadata
    assert notebook.cells[1].source == "condition = rl.example_flight_condition()"   # unchanged
    namespace: dict = {}
    exec(done.cells[1].source, namespace)                 # noqa: S102 - our own source
    assert dict(namespace["condition"]) == dict(variant.condition())


@pytest.mark.parametrize("cells, message", [
    ([new_code_cell("x = 1")], "no cell with the nbgrader grade_id 'flight-condition'"),
    ([new_code_cell("a", metadata=LOCKED), new_code_cell("b", metadata=LOCKED)],
     "2 cells with the nbgrader grade_id"),
    ([new_code_cell("condition = 1", metadata={"nbgrader": {"grade_id": VARIANT_CELL_ID}})],
     "must be a locked code cell"),
])
def test_a_lesson_without_one_locked_flight_condition_cell_is_refused(cells, message):
    with pytest.raises(LessonError, match=message):
        with_variant(_lesson_like(*cells), variant_for("ann", SECRET))


def test_an_edited_variant_cell_is_restored_and_said_to_be_the_airplane():
    given = new_code_cell("condition = rl.example_flight_condition()", metadata=LOCKED)
    released = with_variant(_lesson_like(given), variant_for("ann", SECRET))
    edited = nbformat.reads(nbformat.writes(released), as_version=4)
    edited.cells[1].source = "condition = rl.example_flight_condition()"
    done = sanitize(edited, released)
    assert done.notebook.cells[1].source == released.cells[1].source
    assert len(done.altered) == 1
    assert "the cell giving your airplane ('flight-condition', cell 2" in done.altered[0]
    assert "with your own flight condition" in done.altered[0]


def test_class_draws_are_those_of_variant_for_each_student():
    family = VariantFamily(ranges=(ParameterRange(V_N, "99", "101", "1"),))
    students = [f"s{i:02d}" for i in range(12)]
    drawn = class_variants(students, SECRET, family)
    assert drawn == {s: variant_for(s, SECRET, family) for s in students}
    assert len({variant_key(v) for v in drawn.values()}) <= 3


def test_variant_keys_tell_airplanes_apart():
    a, b = variant_for("ann", SECRET), variant_for("bob", SECRET)
    assert variant_key(a) == variant_key(variant_for("ann", SECRET))
    assert (variant_key(a) == variant_key(b)) == (a.values == b.values)
    assert all(isinstance(value, sympy.Rational) for _, value in a.values)


LESSON_1 = ROOT / "lessons" / "01_modes_of_motion.ipynb"


def _roster(tmp_path: Path) -> Path:
    roster = tmp_path / "roster.csv"
    roster.write_text("student_id,name,email,section\nann,Ann A,ann@uni.example,A\n")
    return roster


def _secret(tmp_path: Path) -> Path:
    secret = tmp_path / "course.secret"
    secret.write_text(SECRET)
    secret.chmod(0o600)
    return secret


def test_lesson_one_declares_variants_and_has_its_flight_condition_cell():
    from rootlocus_grader.author.variants import load_variants

    assert load_variants(LESSON_1.with_name("01_modes_of_motion.checks.toml")) is not None
    lesson = nbformat.read(str(LESSON_1), as_version=4)
    done = with_variant(lesson, variant_for("ann", SECRET))
    assert sum(cell.source == variant_source(variant_for("ann", SECRET))
               for cell in done.cells) == 1


@pytest.mark.parametrize("given, words", [
    ("roster", "drawn from the course secret: give --secret FILE"),
    ("secret", "graded only with the class roster"),
])
def test_grading_a_variant_lesson_with_only_one_of_roster_and_secret_is_refused(
        tmp_path, capsys, given, words):
    submissions = tmp_path / "subs"
    submissions.mkdir()
    nbformat.write(nbformat.read(str(LESSON_1), as_version=4), str(submissions / "ann.ipynb"))
    option = ["--roster", str(_roster(tmp_path))] if given == "roster" else \
        ["--secret", str(_secret(tmp_path))]
    code = main(["grade", str(LESSON_1), str(submissions), "--out", str(tmp_path / "out"),
                 *option, "--sandbox", "none"])
    assert code == 1
    assert words in capsys.readouterr().err
    assert not (tmp_path / "out" / "results").exists()


def test_a_release_per_student_needs_both_roster_and_secret(tmp_path, capsys):
    code = main(["release", str(LESSON_1), "--out", str(tmp_path / "r"),
                 "--roster", str(_roster(tmp_path)), "--sandbox", "none"])
    assert code == 1
    assert "--roster and --secret go together" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_a_world_readable_secret_stops_a_release_before_anything_runs(tmp_path, capsys):
    secret = _secret(tmp_path)
    secret.chmod(0o644)
    code = main(["release", str(LESSON_1), "--out", str(tmp_path / "r"), "--roster",
                 str(_roster(tmp_path)), "--secret", str(secret), "--sandbox", "none"])
    assert code == 1
    assert "chmod 600" in capsys.readouterr().err


@pytest.mark.parametrize("given", ["neither", "roster", "secret"])
def test_the_gradescope_bundle_of_a_lesson_with_variants_needs_roster_and_secret(
        tmp_path, capsys, given):
    option = {"neither": [], "roster": ["--roster", str(_roster(tmp_path))],
              "secret": ["--secret", str(_secret(tmp_path))]}[given]
    code = main(["gradescope", str(LESSON_1), "--out", str(tmp_path / "a.zip"), *option,
                 "--sandbox", "none"])
    assert code == 1
    assert "give --roster ROSTER.csv and --secret FILE" in capsys.readouterr().err
    assert not (tmp_path / "a.zip").exists()


def test_a_solution_cell_that_fails_for_an_airplane_stops_the_release():
    from nbformat.v4 import new_output

    from rootlocus_grader.errors import ReleaseError
    from rootlocus_grader.report.records import SubmissionResult
    from rootlocus_grader.run.pipeline import load_lesson, require_clean_run

    lesson = load_lesson(LESSON_1)
    broken = new_code_cell("assert zeta < 0.1", outputs=[new_output(
        "error", ename="AssertionError", evalue="the phugoid is too damped", traceback=[])])
    executed = new_notebook(cells=[new_code_cell("x = 1"), broken])
    solution = SubmissionResult("solution", str(LESSON_1), "graded", "", (), (), 1.0, 17.0,
                                executed=executed)
    variant = variant_for("ann", SECRET)
    with pytest.raises(ReleaseError, match=r"with the airplane V_N = \d+.* cell 2 raised "
                                           "AssertionError: the phugoid is too damped"):
        require_clean_run(lesson, solution, variant)
    executed.cells.pop()
    require_clean_run(lesson, solution, variant)
