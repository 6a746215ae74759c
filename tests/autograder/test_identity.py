"""Identity: the roster, the submission layouts, the manifest, and report names that never meet.

The command-line tests run ``rootlocus-grader grade`` for real with the runner replaced by one
that gives every submission full marks without a kernel (what is under test is which file
becomes whose row, and that every file is accounted for).
"""

from __future__ import annotations

import csv
import io
import json
import os
import time
from pathlib import Path

import pytest

import rootlocus_grader.run.batch as batch_module
from batch_fixture import FULL, LESSON, POINTS, entries_of
from rootlocus_grader.cli import main
from rootlocus_grader.errors import RosterError
from rootlocus_grader.report.files import NAME_BYTES, file_name
from rootlocus_grader.report.records import QuestionResult, SubmissionResult
from rootlocus_grader.run.batch import Done, submission_key
from rootlocus_grader.run.layouts import collect
from rootlocus_grader.run.manifest import SKIPPED, TO_GRADE, assign
from rootlocus_grader.run.roster import parse_roster, read_roster

LESSON_FILE = LESSON.name
ROSTER = ("student_id,name,email,section,canvas_id\n"
          "s1,Ada Byron,ada@uni.edu,A,9001\n"
          "s2,Zoë Ng,zng@uni.edu,A,9002\n"
          "s3,Gina Ruiz,gina@uni.edu,B,9003\n")


def _run_cli(argv):
    out, err = io.StringIO(), io.StringIO()
    code = main(argv, stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


def _notebook(tag: str) -> str:
    """Distinct bytes per file (the fake runner never parses them)."""
    return json.dumps({"cells": [], "metadata": {}, "nbformat": 4, "nbformat_minor": 5,
                       "tag": tag})


class FullMarks:
    """A runner giving each job full marks at once; it remembers the jobs it was given."""

    def __init__(self) -> None:
        self.jobs: list = []

    def __call__(self, _batch, pending, fingerprint):
        for job in pending:
            self.jobs.append(job)
            questions = tuple(QuestionResult(q, p, p, "passed", "right", "")
                              for q, p in POINTS.items())
            yield Done(job=job, key=submission_key(job.path.read_bytes(), fingerprint),
                       result=SubmissionResult(job.name, str(job.path), "graded", "", questions,
                                               (), 0.1, FULL))


@pytest.fixture
def runner(monkeypatch):
    fake = FullMarks()
    monkeypatch.setattr(batch_module, "prepare_batch", lambda *_args: object())
    monkeypatch.setattr(batch_module, "local_runner", lambda _jobs: fake)
    return fake


def _manifest(out: Path) -> dict[str, dict]:
    return {Path(row["path"]).name: row
            for row in csv.DictReader((out / "manifest.csv").open(encoding="utf-8"))}


# ----------------------------------------------------------------------------- the roster

def test_a_roster_reads_with_a_byte_order_mark_any_heading_case_and_unicode(tmp_path):
    path = tmp_path / "roster.csv"
    path.write_bytes(("\ufeffStudent ID,Name,E-mail,Section\n"
                      "s1, Ada Byron ,ada@uni.edu,A\nzoë,Zoë Ng,,B\n").encode())
    with pytest.raises(RosterError, match="has no column email"):
        read_roster(path)          # "E-mail" is not "email": said, not guessed
    path.write_bytes(("\ufeffStudent ID,Name,Email,Section\n"
                      "s1, Ada Byron ,ada@uni.edu,A\nzoë,Zoë Ng,,B\n").encode())
    roster = read_roster(path)
    assert [(s.student_id, s.name, s.email) for s in roster.students] == \
        [("s1", "Ada Byron", "ada@uni.edu"), ("zoë", "Zoë Ng", "")]
    assert roster.find("ada").student_id == "s1" and roster.find("zoë").name == "Zoë Ng"


@pytest.mark.parametrize("text, message", [
    ("", "is empty; give a CSV file with a header line student_id,name,email,section"),
    ("name,email\nAl,a@b.c\n", "has no column student_id, section (its header line has name, "
                               "email)"),
    ("student_id,name,email,section\n", "lists no student"),
    ("student_id,name,email,section\n,Al,,A\n", "line 2: the student_id is empty"),
    ("student_id,name,email,section\ns1,,,A\n", "line 2: the name is empty"),
    ("student_id,name,email,section\ns1,Al,,A\ns1,Bo,,A\n",
     "line 3: the student id 's1' is also on line 2"),
    ("student_id,name,email,section\ns1,Al,x@u.edu,A\ns2,Bo,X@u.edu,A\n",
     "line 3: the email 'X@u.edu' is also on line 2"),
    ("student_id,name,email,section\ns1,Al,nobody,A\n", "the email 'nobody' has no '@'"),
    ("student_id,name,email,section\ns1,Al\n", "line 2: 2 fields, but the header has 4"),
])
def test_a_bad_roster_says_what_is_wrong(text, message):
    with pytest.raises(RosterError) as raised:
        parse_roster(text)
    assert message in str(raised.value)


def test_a_bad_roster_stops_grade_before_any_work(tmp_path, runner):
    (tmp_path / "subs").mkdir()
    (tmp_path / "subs" / "s1.ipynb").write_text(_notebook("s1"))
    (tmp_path / "roster.csv").write_bytes(b"student_id,name,email,section\n\xff\xfe,x,,A\n")
    code, _, err = _run_cli(["grade", str(LESSON), str(tmp_path / "subs"), "--out",
                             str(tmp_path / "out"), "--roster", str(tmp_path / "roster.csv"),
                             "--sandbox", "none"])
    assert code == 1 and "is not UTF-8 text" in err and "'CSV UTF-8'" in err
    code, _, err = _run_cli(["grade", str(LESSON), str(tmp_path / "subs"), "--out",
                             str(tmp_path / "out"), "--roster", str(tmp_path / "missing.csv"),
                             "--sandbox", "none"])
    assert code == 1 and "missing.csv' cannot be read" in err
    assert runner.jobs == [] and not (tmp_path / "out").exists()


# ----------------------------------------------------------------------------- layouts

def _class_tree(root: Path) -> Path:
    """A download mixing every layout and every kind of file the grader must account for."""
    subs = root / "subs"
    (subs / "gina").mkdir(parents=True)
    (subs / "submitted" / "zng" / "lesson").mkdir(parents=True)
    (subs / "gina" / ".ipynb_checkpoints").mkdir()
    (subs / "byronada_9001_111_mini.ipynb").write_text(_notebook("ada first"))
    (subs / "byronada_LATE_9001_222_mini-1.ipynb").write_text(_notebook("ada again, late"))
    (subs / "gina" / LESSON_FILE).write_text(_notebook("gina"))
    (subs / "gina" / "01_other_lesson.ipynb").write_text(_notebook("gina, another lesson"))
    (subs / "gina" / ".ipynb_checkpoints" / "mini-checkpoint.ipynb").write_text(_notebook("c"))
    (subs / "submitted" / "zng" / "lesson" / "work.ipynb").write_text(_notebook("zoe"))
    (subs / "stranger.ipynb").write_text(_notebook("not in the class"))
    (subs / "readme.txt").write_text("not a notebook")
    (subs / "solution.ipynb").symlink_to(LESSON)
    (subs / "linked_folder").symlink_to(subs / "gina", target_is_directory=True)
    os.mkfifo(subs / "pipe.ipynb")
    return subs


def test_every_file_of_a_mixed_download_is_accounted_for(tmp_path):
    subs = _class_tree(tmp_path)
    entries = assign(collect([subs]), parse_roster(ROSTER), LESSON_FILE)
    by_file = {e.found.path.relative_to(subs).as_posix(): e for e in entries}
    assert sorted(by_file) == sorted(p.relative_to(subs).as_posix() for p in subs.rglob("*")
                                     if not (p.is_dir() and not p.is_symlink()))
    graded = {k: e.student_id for k, e in by_file.items() if e.status == TO_GRADE}
    assert graded == {"byronada_LATE_9001_222_mini-1.ipynb": "s1", f"gina/{LESSON_FILE}": "s3",
                      "submitted/zng/lesson/work.ipynb": "s2"}
    reasons = {k: e.reason for k, e in by_file.items() if e.status == SKIPPED}
    assert reasons["byronada_9001_111_mini.ipynb"].startswith(
        "duplicate of a newer submission by the same student (")
    assert reasons["gina/01_other_lesson.ipynb"].startswith(
        f"another notebook of the same student (the lesson's is {LESSON_FILE}")
    assert reasons["gina/.ipynb_checkpoints/mini-checkpoint.ipynb"] == \
        "a Jupyter checkpoint copy, not the saved notebook"
    assert reasons["stranger.ipynb"] == "not on the roster (the flat layout names 'stranger')"
    assert reasons["readme.txt"] == "not a notebook"
    assert reasons["solution.ipynb"] == reasons["linked_folder"] == \
        "symlink refused (the grader never follows links)"
    assert reasons["pipe.ipynb"] == "not a regular file"
    ada = by_file["byronada_LATE_9001_222_mini-1.ipynb"]
    assert ada.found.claim.marked_late and ada.name == "s1" and ada.student_name == "Ada Byron"


def test_an_unreadable_file_is_skipped_with_the_reason(tmp_path, monkeypatch):
    (tmp_path / "a.ipynb").write_text(_notebook("a"))
    (tmp_path / "b.ipynb").write_text(_notebook("b"))
    real_open = os.open

    def refusing(path, flags, *args, **kwargs):
        if Path(path).name == "b.ipynb":
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, flags, *args, **kwargs)

    monkeypatch.setattr(os, "open", refusing)
    entries = entries_of([tmp_path])
    assert [(e.found.path.name, e.status, e.reason) for e in entries] == \
        [("a.ipynb", TO_GRADE, ""), ("b.ipynb", SKIPPED, "unreadable (Permission denied)")]


# ----------------------------------------------------------------------------- report names

def test_names_that_used_to_collide_stay_apart_and_unicode_stays(tmp_path):
    for stem in ("bob smith", "bob_smith", "zoë", "zo_", "a%2Fb", "a?b"):
        (tmp_path / f"{stem}.ipynb").write_text(_notebook(stem))
    entries = entries_of([tmp_path])
    names = {e.student_id: e.name for e in entries}
    assert names == {"bob smith": "bob smith", "bob_smith": "bob_smith", "zoë": "zoë",
                     "zo_": "zo_", "a%2Fb": "a%252Fb", "a?b": "a%3Fb"}
    assert len(set(names.values())) == len(names)


def test_two_thousand_colliding_names_stay_distinct_and_short():
    ids = [f"student {i}{sep}" for i in range(500) for sep in (" ", "_", "?", "%3F")]
    names = [file_name(i) for i in ids]
    assert len(set(names)) == len(ids) == 2000
    long_ids = ["ü" * 130 + str(i) for i in range(2000)]    # 260+ bytes each, same start
    long_names = [file_name(i) for i in long_ids]
    assert len(set(long_names)) == 2000
    assert max(len(n.encode()) for n in long_names) <= NAME_BYTES


def test_a_255_byte_file_name_is_graded(tmp_path, runner):
    stem = "é" * 124 + "x"                                # 249 bytes + ".ipynb" = 255
    subs = tmp_path / "subs"
    subs.mkdir()
    (subs / f"{stem}.ipynb").write_text(_notebook("long"))
    code, stdout, err = _run_cli(["grade", str(LESSON), str(subs), "--out", str(tmp_path / "out"),
                                  "--sandbox", "none"])
    assert code == 0, err
    rows = list(csv.DictReader((tmp_path / "out" / "grades.csv").open(encoding="utf-8")))
    assert [(r["student_id"], float(r["total"])) for r in rows] == [(stem, FULL)]
    assert "files: 1 found, 1 graded" in stdout


# ----------------------------------------------------------------------------- through the command

def test_grade_with_a_roster_writes_the_manifest_and_the_identity_columns(tmp_path, runner):
    subs = _class_tree(tmp_path)
    (tmp_path / "roster.csv").write_text(ROSTER)
    out = tmp_path / "out"
    code, stdout, err = _run_cli(["grade", str(LESSON), str(subs), "--out", str(out),
                                  "--roster", str(tmp_path / "roster.csv"), "--sandbox", "none"])
    assert code == 0, err
    assert sorted(job.student_id for job in runner.jobs) == ["s1", "s2", "s3"]
    rows = {r["student_id"]: r for r in csv.DictReader((out / "grades.csv").open())}
    assert {k: (r["name"], Path(r["source"]).name) for k, r in rows.items()} == {
        "s1": ("Ada Byron", "byronada_LATE_9001_222_mini-1.ipynb"),
        "s2": ("Zoë Ng", "work.ipynb"), "s3": ("Gina Ruiz", LESSON_FILE)}
    manifest = _manifest(out)
    assert len(manifest) == 11
    assert manifest["work.ipynb"]["status"] == "graded"
    assert manifest["solution.ipynb"]["status"] == "skipped"
    lines = stdout.splitlines()
    assert lines[1] == ("files: 11 found, 3 graded, 8 skipped (2 symlink refused, "
                        "1 duplicate of a newer submission by the same student, "
                        "1 a Jupyter checkpoint copy, not the saved notebook, "
                        "1 another notebook of the same student, 1 not a regular file, "
                        "1 not a notebook, 1 not on the roster) "
                        f"(every file in {out / 'manifest.csv'})")
    assert lines[2] == "roster: 3 students, 3 in the gradebook"
    assert all(len(line) < 400 for line in lines) and len(lines) == 3


def test_a_run_is_near_instant_to_plan_for_two_thousand_files(tmp_path):
    subs = tmp_path / "subs"
    subs.mkdir()
    for i in range(2000):
        (subs / f"student {i}{' _?'[i % 3]}.ipynb").write_text(_notebook(str(i)))
    began = time.perf_counter()
    entries = entries_of([subs])
    seconds = time.perf_counter() - began
    assert len({e.name for e in entries}) == 2000
    print(f"planned 2000 submissions in {seconds:.3f} s")   # measured, not asserted
