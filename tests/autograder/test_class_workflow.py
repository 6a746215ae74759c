"""A course's grading workflow end to end, as an instructor runs it from the README.

A class of four on a roster hands in the test lesson two ways: a Canvas download (one
resubmission, and later a late one) and JupyterHub homes (one student's home holds a stray file
and a checkpoint copy). It is graded, graded again with the late submission added, one question
is overridden, and the gradebook is exported to Canvas with feedback to hand back. Real kernels
in the sandbox, the real command line; the module's tests read what the runs left.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

import nbformat
import pytest

from batch_fixture import FULL, LESSON, PARTLY_WRONG, POINTS, copy_references, seed
from rootlocus_grader.cli import main

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]
FIRST = next(iter(POINTS))
DUE = 1_767_225_600                                  # 2026-01-01T00:00:00Z
ROSTER = ("student_id,name,email,section,canvas_id\n"
          "u1,Ada Byron,ada@uni.edu,A,9001\n"
          "u2,Ben Okri,ben@uni.edu,A,9002\n"
          "u3,Cleo Park,cleo@uni.edu,B,9003\n"
          "u4,Dan Wu,dan@uni.edu,B,9004\n")


def _cli(*argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main([str(a) for a in argv], stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


def _put(path: Path, notebook: nbformat.NotebookNode, mtime: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(notebook, str(path))
    os.utime(path, (mtime, mtime))


def _rows(out: Path) -> dict[str, dict]:
    return {r["student_id"]: r for r in csv.DictReader((out / "grades.csv").open())}


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("course")
    samples, seed_dir = seed(root)
    canvas, hub, out = root / "canvas", root / "hub", root / "out"
    copy_references(seed_dir, out)
    (root / "roster.csv").write_text(ROSTER)
    _put(canvas / "byronada_9001_101_mini.ipynb", samples["blank"], DUE - 7200)
    _put(canvas / "byronada_9001_102_mini-1.ipynb", samples["correct"], DUE - 3600)
    _put(canvas / "okriben_9002_103_mini.ipynb", samples["partly_wrong"], DUE - 60)
    _put(hub / "cleo" / "mini.ipynb", samples["correct"], DUE + 3 * 3600)      # 1 day late
    _put(hub / "cleo" / ".ipynb_checkpoints" / "mini-checkpoint.ipynb", samples["blank"], DUE)
    (hub / "cleo" / "notes.txt").write_text("my notes")
    grade = ["grade", LESSON, canvas, hub, "--out", out, "--roster", root / "roster.csv",
             "--due", "2026-01-01T00:00+00:00", "--late-penalty", "25", "--jobs", "2",
             "--cell-timeout", "10"]
    first = _cli(*grade)
    rows_first = _rows(out) if first[0] == 0 else {}
    results_first = {p.stem: p.stat().st_mtime_ns for p in (out / "results").glob("*.json")}
    _put(canvas / "wudan_LATE_9004_104_mini.ipynb", samples["correct"], DUE + 50 * 3600)
    second = _cli(*grade)
    override = _cli("override", out, "u2", FIRST, "--points", POINTS[FIRST], "--comment",
                    "the method is right; full marks on review")
    export = _cli("export", out, "--canvas", root / "canvas.csv", "--assignment", "Mini (77)")
    return {"root": root, "out": out, "first": first, "second": second, "override": override,
            "export": export, "rows_first": rows_first, "results_first": results_first}


def test_the_first_run_grades_one_submission_per_student_and_accounts_for_every_file(course):
    code, stdout, stderr = course["first"]
    assert code == 0, stderr
    rows = course["rows_first"]
    assert {k: (r["name"], Path(r["source"]).name, r["status"]) for k, r in rows.items()} == {
        "u1": ("Ada Byron", "byronada_9001_102_mini-1.ipynb", "graded"),
        "u2": ("Ben Okri", "okriben_9002_103_mini.ipynb", "graded"),
        "u3": ("Cleo Park", "mini.ipynb", "graded")}
    assert {k: float(r["total"]) for k, r in rows.items()} == \
        {"u1": FULL, "u2": PARTLY_WRONG, "u3": FULL * 0.75}
    assert rows["u3"]["late_days"] == "1"
    assert stdout.splitlines()[1].startswith(
        "files: 6 found, 3 graded, 3 skipped (1 duplicate of a newer submission by the same "
        "student, 1 a Jupyter checkpoint copy, not the saved notebook, 1 not a notebook)")


def test_the_second_run_adds_the_late_student_and_keeps_everyone_else(course):
    code, stdout, stderr = course["second"]
    assert code == 0, stderr
    assert "; 3 reused from an earlier run;" in stdout
    out = course["out"]
    for name, stamp in course["results_first"].items():
        assert (out / "results" / f"{name}.json").stat().st_mtime_ns == stamp, name
    manifest = list(csv.DictReader((out / "manifest.csv").open()))
    assert len(manifest) == 7
    late = next(r for r in manifest if r["path"].endswith("wudan_LATE_9004_104_mini.ipynb"))
    assert (late["status"], late["student_id"]) == ("graded", "u4")


def test_the_override_and_the_late_penalty_reach_the_canvas_export(course):
    for code, _, stderr in (course["override"], course["export"]):
        assert code == 0, stderr
    root, out = course["root"], course["out"]
    rows = _rows(out)
    ben = PARTLY_WRONG - json.loads((out / "results" / "u2.json").read_text())[
        "questions"][FIRST]["points"] + POINTS[FIRST]
    assert {k: float(r["total"]) for k, r in rows.items()} == \
        {"u1": FULL, "u2": ben, "u3": FULL * 0.75, "u4": FULL * 0.25}    # u4: 3 days late
    lines = (root / "canvas.csv").read_text().splitlines()
    assert lines[:2] == ["Student,ID,SIS User ID,SIS Login ID,Section,Mini (77)",
                         f"Points Possible,,,,,{FULL:g}"]
    exported = {line.split(",")[2]: float(line.split(",")[-1]) for line in lines[2:]}
    assert exported == {k: float(r["total"]) for k, r in rows.items()}
    page = (out / "handback" / "u2" / "feedback.html").read_text()
    assert "the method is right; full marks on review" in page


def test_every_student_gets_a_handback_folder_without_active_content(course):
    out = course["out"]
    assert sorted(p.name for p in (out / "handback").iterdir()) == ["u1", "u2", "u3", "u4"]
    for folder in (out / "handback").iterdir():
        notebook = nbformat.read(str(folder / "mini.ipynb"), as_version=4)
        for cell in notebook.cells:
            for output in cell.get("outputs", []):
                assert set(output.get("data", {})) <= {"text/plain", "image/png", "image/jpeg",
                                                       "image/gif"}
        assert set(notebook.metadata) <= {"kernelspec", "language_info", "rootlocus_grader"}
