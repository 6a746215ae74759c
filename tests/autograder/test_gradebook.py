"""The gradebook around the grading: it only grows, belongs to one lesson, survives our own
failures, takes overrides and a late policy, exports to Canvas and hands back feedback, shows
progress, and follows the umask.

Everything runs through ``rootlocus-grader`` itself; the runner is replaced by one that grades
without a kernel (what is under test is what happens around the kernels: see
``test_class_workflow.py`` for the same with real ones).
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import stat
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output

import rootlocus_grader.report.outputs as outputs_module
import rootlocus_grader.run.batch as batch_module
from batch_fixture import FULL, LESSON, POINTS
from lesson_fixture import MINI_SPEC
from rootlocus_grader.cli import main
from rootlocus_grader.report.files import write_atomic
from rootlocus_grader.report.records import Curve, LocusPicture, QuestionResult, SubmissionResult
from rootlocus_grader.run.batch import Done, submission_key

FIRST = next(iter(POINTS))
PICTURE = LocusPicture(reference=(Curve((0.0, -1.0), (0.0, 1.0)),),
                       student=(Curve((0.0,), (0.5,)),))
ROSTER = ("student_id,name,email,section,canvas_id\n"
          "s1,Ada Byron,ada@uni.edu,A,9001\n"
          "s2,Ben Okri,ben@uni.edu,B,9002\n"
          "s3,Cleo Park,cleo@uni.edu,B,9003\n")


class TTY(io.StringIO):
    def isatty(self) -> bool:
        return True


def _run_cli(argv, stderr=None):
    out, err = io.StringIO(), stderr if stderr is not None else io.StringIO()
    code = main([str(a) for a in argv], stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


def _executed() -> nbformat.NotebookNode:
    """An executed notebook with active content in it."""
    html = new_output("display_data", data={"text/html": "<script>steal()</script>",
                                            "application/javascript": "steal()",
                                            "text/plain": "<HTML object>"})
    widget = new_output("display_data", data={
        "application/vnd.jupyter.widget-view+json": {"model_id": "x"}, "text/plain": "W"})
    return new_notebook(cells=[new_markdown_cell("# notes"),
                               new_code_cell("show()", outputs=[html, widget],
                                             metadata={"trusted": True, "nbgrader": {}})],
                        metadata={"widgets": {"application/vnd.jupyter.widget-state+json": {}},
                                  "kernelspec": {"name": "python3", "display_name": "Python 3"}})


class Marker:
    """A runner giving full marks, with a locus picture and an executed notebook, except where
    told otherwise; it remembers which submissions it was given."""

    def __init__(self) -> None:
        self.asked: list[str] = []
        self.points: dict[str, float] = {}

    def __call__(self, _batch, pending, fingerprint):
        for job in pending:
            self.asked.append(job.name)
            first = self.points.get(job.student_id, POINTS[FIRST])
            questions = tuple(
                QuestionResult(q, first if q == FIRST else p, p,
                               "passed" if q != FIRST or first == p else "partial", "ok", "a hint",
                               picture=PICTURE if q == FIRST else None)
                for q, p in POINTS.items())
            result = SubmissionResult(job.name, str(job.path), "graded", "", questions, (), 0.1,
                                      FULL, executed=_executed())
            yield Done(job=job, key=submission_key(job.path.read_bytes(), fingerprint),
                       result=result)


@pytest.fixture
def runner(monkeypatch):
    fake = Marker()
    monkeypatch.setattr(batch_module, "prepare_batch", lambda *_args: object())
    monkeypatch.setattr(batch_module, "local_runner", lambda _jobs: fake)
    return fake


def _submit(directory: Path, names, *, mtime: float | None = None) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    for name in names:
        path = directory / f"{name}.ipynb"
        path.write_text(json.dumps({"submission of": name}))
        if mtime is not None:
            os.utime(path, (mtime, mtime))


def _rows(out: Path) -> dict[str, dict]:
    return {r["student_id"]: r for r in csv.DictReader((out / "grades.csv").open())}


def _grade(tmp_path, subs, *extra, stderr=None):
    (tmp_path / "roster.csv").write_text(ROSTER)
    return _run_cli(["grade", LESSON, subs, "--out", tmp_path / "out", "--roster",
                     tmp_path / "roster.csv", "--sandbox", "none", *extra], stderr=stderr)


# ----------------------------------------------------------------------------- a growing gradebook

def test_grading_more_into_the_same_directory_keeps_every_row(tmp_path, runner):
    assert _grade(tmp_path, tmp_path / "first")[0] == 1          # no such directory yet
    _submit(tmp_path / "first", ["s1", "s2"])
    _submit(tmp_path / "later", ["s3"])
    code, stdout, _ = _grade(tmp_path, tmp_path / "first")
    assert code == 0 and "roster: 3 students, 2 in the gradebook; nothing handed in by s3" in stdout
    code, stdout, err = _grade(tmp_path, tmp_path / "later")
    assert code == 0, err
    rows = _rows(tmp_path / "out")
    assert {k: float(r["total"]) for k, r in rows.items()} == {"s1": FULL, "s2": FULL,
                                                                "s3": FULL}
    assert stdout.startswith("gradebook: 3 students,")
    assert "roster: 3 students, 3 in the gradebook\n" in stdout
    assert runner.asked == ["s1", "s2", "s3"]
    # the same first folder again: nothing graded, nothing lost
    code, stdout, _ = _grade(tmp_path, tmp_path / "first")
    assert code == 0 and runner.asked == ["s1", "s2", "s3"] and len(_rows(tmp_path / "out")) == 3
    assert "; 2 reused from an earlier run;" in stdout


def test_another_lesson_is_refused_in_a_directory_that_holds_a_gradebook(tmp_path, runner):
    _submit(tmp_path / "subs", ["s1"])
    assert _grade(tmp_path, tmp_path / "subs")[0] == 0
    other = tmp_path / "lessons" / "other.ipynb"
    other.parent.mkdir()
    shutil.copy(LESSON, other)
    shutil.copy(MINI_SPEC, other.with_name("other.checks.toml"))
    code, _, err = _run_cli(["grade", other, tmp_path / "subs", "--out", tmp_path / "out",
                             "--sandbox", "none"])
    assert code == 1
    assert (f"{str(tmp_path / 'out')!r} holds the gradebook of lesson 'mini', not of 'other'; "
            "give each lesson its own --out directory") in err
    assert runner.asked == ["s1"] and len(_rows(tmp_path / "out")) == 1


def test_a_notebook_of_another_lesson_is_named_as_such_and_not_run(tmp_path, runner):
    lessons = tmp_path / "lessons"
    lessons.mkdir()
    shutil.copy(LESSON, lessons / "mini.ipynb")
    shutil.copy(MINI_SPEC, lessons / "mini.checks.toml")
    sibling = nbformat.read(str(LESSON), as_version=4)
    sibling.cells[0].source = "# Lesson 9 — Something else\n\nOther text."
    nbformat.write(sibling, str(lessons / "09_other.ipynb"))
    shutil.copy(MINI_SPEC, lessons / "09_other.checks.toml")
    subs = tmp_path / "subs"
    subs.mkdir()
    nbformat.write(sibling, str(subs / "s2.ipynb"))
    _submit(subs, ["s1"])
    (tmp_path / "roster.csv").write_text(ROSTER)
    code, stdout, err = _run_cli(["grade", lessons / "mini.ipynb", subs, "--out", tmp_path / "out",
                                  "--roster", tmp_path / "roster.csv", "--sandbox", "none"])
    assert code == 0, err
    assert runner.asked == ["s1"]
    assert (f"another lesson's notebook: {subs / 's2.ipynb'} is lesson '09_other', not 'mini'; "
            "not graded") in stdout
    row = _rows(tmp_path / "out")["s2"]
    assert row["status"] == "malformed" and "this is the notebook of lesson '09_other'" in \
        row["message"]
    assert "tampered" not in row["message"]


# ----------------------------------------------------------------------------- our own failures

def test_a_failure_writing_one_submissions_reports_costs_only_that_part(tmp_path, runner,
                                                                        monkeypatch):
    import rootlocus_grader.report.figures as figures

    def draw(picture):
        raise ZeroDivisionError("singular matrix in the transform")

    real_page = outputs_module.feedback_html

    def page(row, *, title, figures=None):
        if row.result.student_id == "s2":
            raise OverflowError("a number too large for the page")
        return real_page(row, title=title, figures=figures)

    real_scrub, real_scope = outputs_module.executed_notebook, outputs_module.gradescope_json

    def scrub(notebook):
        raise RecursionError("a notebook nested too deeply")

    def scope(row):
        if row.result.student_id == "s3":
            raise ValueError("Out of range float values are not JSON compliant")
        return real_scope(row)

    monkeypatch.setattr(figures, "locus_png", draw)
    monkeypatch.setattr(outputs_module, "feedback_html", page)
    monkeypatch.setattr(outputs_module, "executed_notebook", scrub)
    monkeypatch.setattr(outputs_module, "gradescope_json", scope)
    _submit(tmp_path / "subs", ["s1", "s2", "s3"])
    code, _, err = _grade(tmp_path, tmp_path / "subs")
    assert code == 0, err
    out = tmp_path / "out"
    rows = _rows(out)
    assert sorted(rows) == ["s1", "s2", "s3"] and all(float(r["total"]) == FULL
                                                      for r in rows.values())
    assert f"the figure of {FIRST} could not be produced (ZeroDivisionError: singular matrix" \
        in rows["s1"]["report_errors"]
    assert "the feedback page could not be produced (OverflowError" in rows["s2"]["report_errors"]
    assert "the executed notebook could not be produced (RecursionError" in \
        rows["s3"]["report_errors"]
    assert "the Gradescope file could not be produced (ValueError" in rows["s3"]["report_errors"]
    assert not (out / "executed" / "s3.ipynb").exists()
    assert (out / "gradescope" / "s1.json").is_file() and (out / "feedback" / "s3.html").is_file()
    s2 = (out / "feedback" / "s2.html").read_text()
    assert f"<p>Score: {FULL:g} of {FULL:g}</p>" in s2          # the plain page instead
    assert "your instructor has been told" in s2
    log = (out / "grader.log").read_text()
    assert "s1: the figure of" in log and "ZeroDivisionError" in log and "Traceback" in log
    for name in ("s1", "s2", "s3"):
        assert json.loads((out / "results" / f"{name}.json").read_text())["report_errors"]
    # a rerun meets none of it again: everything is reused
    monkeypatch.setattr(figures, "locus_png", lambda picture: b"\x89PNG")
    monkeypatch.setattr(outputs_module, "executed_notebook", real_scrub)
    code, stdout, _ = _grade(tmp_path, tmp_path / "subs")
    assert code == 0 and runner.asked == ["s1", "s2", "s3"]
    assert "; 3 reused from an earlier run;" in stdout


# ----------------------------------------------------------------------------- overrides, late

def test_an_override_shows_everywhere_and_survives_a_regrade(tmp_path, runner):
    runner.points["s1"] = 0.0
    _submit(tmp_path / "subs", ["s1", "s2"])
    assert _grade(tmp_path, tmp_path / "subs")[0] == 0
    out = tmp_path / "out"
    code, stdout, err = _run_cli(["override", out, "s1", FIRST, "--points", "0.5", "--comment",
                                  "right method, one sign slip"])
    assert code == 0, err
    assert f"override: {FIRST} of s1 is 0.5 points (the grader gave 0)" in stdout
    expected = FULL - POINTS[FIRST] + 0.5
    row = _rows(out)["s1"]
    assert float(row[f"{FIRST}_points"]) == 0.5 and float(row["total"]) == expected
    assert "right method, one sign slip" in row["overrides"]
    page = (out / "feedback" / "s1.html").read_text()
    assert "Set by your instructor:</b> 0.5 points (the grader gave 0): right method, one sign " \
           "slip" in page
    scope = json.loads((out / "gradescope" / "s1.json").read_text())
    assert scope["score"] == expected and "Set by your instructor: 0.5" in \
        scope["tests"][0]["output"]
    kept = (out / "overrides.csv").read_bytes()
    # a changed submission is graded again; the override still holds and its file is untouched
    runner.points["s1"] = POINTS[FIRST]
    (tmp_path / "subs" / "s1.ipynb").write_text(json.dumps({"a new": "version"}))
    assert _grade(tmp_path, tmp_path / "subs")[0] == 0
    assert runner.asked == ["s1", "s2", "s1"]
    assert (out / "overrides.csv").read_bytes() == kept
    assert float(_rows(out)["s1"][f"{FIRST}_points"]) == 0.5


@pytest.mark.parametrize("argv, message", [
    (["s1", "q99", "--points", "1"], "lesson 'mini' has no question 'q99'; its questions are"),
    (["nobody", FIRST, "--points", "1"], "no student 'nobody' is graded in"),
    (["s1", FIRST, "--points", "-1"], "--points must be between 0 and"),
    (["s1", FIRST, "--points", "nan"], "--points must be between 0 and"),
])
def test_a_bad_override_is_refused_with_what_is_known(tmp_path, runner, argv, message):
    _submit(tmp_path / "subs", ["s1"])
    assert _grade(tmp_path, tmp_path / "subs")[0] == 0
    code, _, err = _run_cli(["override", tmp_path / "out", *argv])
    assert code == 1 and message in err
    assert not (tmp_path / "out" / "overrides.csv").exists()


def test_an_override_needs_a_grading_directory(tmp_path):
    code, _, err = _run_cli(["override", tmp_path, "s1", "q1", "--points", "1"])
    assert code == 1 and "is not the output directory of a grading run" in err


def test_the_late_policy_counts_started_days_from_file_times_and_canvas_marks(tmp_path, runner):
    due = 1_767_225_600                       # 2026-01-01T00:00:00Z
    subs = tmp_path / "subs"
    _submit(subs, ["s1"], mtime=due - 60)                       # on time
    _submit(subs, ["s2"], mtime=due + 36 * 3600)                # 1.5 days: 2 started days
    (subs / "parkcleo_LATE_9003_77_mini.ipynb").write_text("{}")   # marked late, file time lost
    os.utime(subs / "parkcleo_LATE_9003_77_mini.ipynb", (due - 5, due - 5))
    code, stdout, err = _grade(tmp_path, subs, "--due", "2026-01-01T00:00+00:00",
                               "--late-penalty", "10")
    assert code == 0, err
    rows = _rows(tmp_path / "out")
    assert {k: (r["late_days"], r["late_penalty_percent"], float(r["total"]))
            for k, r in rows.items()} == {"s1": ("0", "0", FULL), "s2": ("2", "20", FULL * 0.8),
                                          "s3": ("1", "10", FULL * 0.9)}
    page = (tmp_path / "out" / "feedback" / "s2.html").read_text()
    assert "2 days late (handed in 2026-01-02 12:00 UTC, due 2026-01-01 00:00 UTC)" in page
    assert "2 late" in stdout.splitlines()[0]
    # the policy is kept: a later run without it still applies it
    _submit(subs, ["s1"], mtime=due - 60)
    assert _grade(tmp_path, subs)[0] == 0
    assert _rows(tmp_path / "out")["s2"]["late_days"] == "2"
    assert _grade(tmp_path, subs, "--due", "2026-01-01T00:00")[0] == 1      # half a policy


# ----------------------------------------------------------------------------- exports

def test_export_writes_a_canvas_gradebook_and_scrubbed_handback_folders(tmp_path, runner):
    runner.points["s2"] = 0.0
    _submit(tmp_path / "subs", ["s1", "s2"])
    assert _grade(tmp_path, tmp_path / "subs")[0] == 0
    out = tmp_path / "out"
    assert _run_cli(["override", out, "s2", FIRST, "--points", "1"])[0] == 0
    code, stdout, err = _run_cli(["export", out, "--canvas", tmp_path / "canvas.csv",
                                  "--assignment", "Lesson 2 (1234)"])
    assert code == 0, err
    lines = (tmp_path / "canvas.csv").read_text().splitlines()
    assert lines[0] == "Student,ID,SIS User ID,SIS Login ID,Section,Lesson 2 (1234)"
    assert lines[1] == f"Points Possible,,,,,{FULL:g}"
    assert lines[2] == f"Ada Byron,9001,s1,ada@uni.edu,A,{FULL:g}"
    assert lines[3] == f"Ben Okri,9002,s2,ben@uni.edu,B,{FULL - POINTS[FIRST] + 1:g}"
    assert "handback: 2 student folders" in stdout and "canvas: 2 students" in stdout
    for student in ("s1", "s2"):
        folder = out / "handback" / student
        assert sorted(p.name for p in folder.iterdir()) == ["feedback.html", "mini.ipynb"]
        notebook = nbformat.read(str(folder / "mini.ipynb"), as_version=4)
        text = json.dumps(notebook)
        assert "steal()" not in text and "widget" not in text and "trusted" not in text
        assert notebook.metadata == {"kernelspec": {"name": "python3", "display_name": "Python 3"}}
    assert "Set by your instructor" in (out / "handback" / "s2" / "feedback.html").read_text()


# ----------------------------------------------------------------------------- progress, modes

def test_progress_is_drawn_on_a_terminal_and_silent_elsewhere(tmp_path, runner):
    _submit(tmp_path / "subs", ["s1", "s2", "s3"])
    code, _, drawn = _grade(tmp_path, tmp_path / "subs", stderr=TTY())
    assert code == 0
    final = drawn.rstrip().split("\r")[-1]
    assert final.startswith("grading: 100%") and "3/3 [" in final and "notebook" in final
    shutil.rmtree(tmp_path / "out")
    code, _, quiet = _grade(tmp_path, tmp_path / "subs")
    assert code == 0 and quiet == ""


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_reports_follow_the_umask_and_the_cache_stays_private(tmp_path, runner, umask, mode):
    _submit(tmp_path / "subs", ["s1"])
    old = os.umask(umask)
    try:
        assert _grade(tmp_path, tmp_path / "subs")[0] == 0
        write_atomic(tmp_path / "out" / ".private" / "references-x.json", "{}", private=True)
    finally:
        os.umask(old)
    out = tmp_path / "out"
    for path in ("grades.csv", "manifest.csv", "feedback/s1.html", "gradescope/s1.json",
                 "results/s1.json", "executed/s1.ipynb", f"figures/s1/{FIRST}.png"):
        assert stat.S_IMODE((out / path).stat().st_mode) == mode, path
    assert stat.S_IMODE((out / "feedback").stat().st_mode) == 0o777 & ~umask
    assert stat.S_IMODE((out / ".private").stat().st_mode) == 0o700
    assert stat.S_IMODE((out / ".private" / "references-x.json").stat().st_mode) == 0o600
