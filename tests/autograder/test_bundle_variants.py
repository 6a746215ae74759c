"""The Gradescope autograder of a lesson with an airplane per student, run as Gradescope runs it.

Lesson 1 with a check spec that varies the airspeed over two values (as the class test
builds it) is bundled for a roster of three, two of whom fly different airplanes. Each run
unpacks the bundle into a fresh Gradescope-like root (see ``test_bundle.py``), writes the
submission and Gradescope's ``submission_metadata.json``, and reads ``results.json``.
"""

from __future__ import annotations

import io
import json
import stat
import subprocess
import zipfile

import nbformat
import pytest

from test_bundle import _run, _unpack
from test_variants_class import FAMILY, _filled, _given, _solutions, _typed, build_lesson
from rootlocus_grader.author.variants import class_variants, variant_key
from rootlocus_grader.cli import main

SECRET = "the instructor's secret for the Gradescope tests"
CANDIDATES = [f"u{i:02d}" for i in range(1, 21)]

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]


@pytest.fixture(scope="module")
def bundle(tmp_path_factory) -> dict:
    """The bundle of a three-student class, and what the tests need to submit as each."""
    from rootlocus_grader.author.secret import read_secret
    from rootlocus_grader.run.pipeline import (GradeOptions, load_lesson, reference_answers,
                                               student_releases)

    folder = tmp_path_factory.mktemp("bundle-variants")
    lesson_path = build_lesson(folder / "lesson")
    secret_file = folder / "course.secret"
    secret_file.write_text(SECRET + "\n")
    secret_file.chmod(0o600)
    secret = read_secret(secret_file)
    drawn = class_variants(CANDIDATES, secret, FAMILY)
    first = CANDIDATES[0]
    other = next(s for s in CANDIDATES if variant_key(drawn[s]) != variant_key(drawn[first]))
    third = next(s for s in CANDIDATES if s not in (first, other))
    students = [first, other, third]
    roster = folder / "roster.csv"
    roster.write_text("student_id,name,email,section\n" + "".join(
        f"{s},Student {s.upper()},{s}@uni.example,A\n" for s in students))
    out, cache = folder / "autograder.zip", folder / "grades"
    assert main(["gradescope", str(lesson_path), "--out", str(out), "--roster", str(roster),
                 "--secret", str(secret_file), "--cache", str(cache), "--jobs", "2"]) == 0
    lesson = load_lesson(lesson_path)
    variants = {s: drawn[s] for s in students}
    releases = student_releases(lesson, variants, GradeOptions(), cache)   # cached, not run
    refs = {s: reference_answers(lesson, GradeOptions(), cache, variants[s]).values
            for s in students}
    return {"zip": out, "folder": folder, "lesson": lesson, "students": students,
            "secret": secret, "secret_text": secret_file.read_text(),
            "released": {s: releases[s].released for s in students}, "refs": refs,
            "solutions": _solutions(lesson.notebook)}


def _submit(bundle: dict, name: str, notebook, users: list[dict] | None) -> dict:
    root = _unpack(bundle, name)
    nbformat.write(notebook, str(root / "submission" / f"{bundle['lesson'].name}.ipynb"))
    if users is not None:
        (root / "submission_metadata.json").write_text(json.dumps(
            {"id": 1, "submission_method": "upload", "users": users}))
    return _run(root)


def _user(student: str, *, sid: bool = True) -> dict:
    return {"email": f"{student}@uni.example", "id": 1000 + int(student[1:]),
            "name": f"Student {student.upper()}", "sid": student if sid else ""}


def test_the_bundle_holds_every_airplane_and_nothing_of_the_secret(bundle):
    with zipfile.ZipFile(bundle["zip"]) as archive:
        modes = {info.filename: (info.external_attr >> 16) & 0o777 for info in archive.infolist()}
        texts = {name: archive.read(name) for name in modes}
    name = bundle["lesson"].name
    wheel = next(n for n in texts if n.endswith(".whl"))
    assert set(texts) == {"setup.sh", "run_autograder", "bundle.json", wheel,
                          f"lesson/{name}.checks.toml", f"lesson/released/0/{name}.ipynb",
                          "lesson/airplanes.json", "lesson/students.json"}
    assert modes["lesson/airplanes.json"] == modes["lesson/students.json"] == 0o600
    setup = texts["setup.sh"].decode()
    assert 'chmod 600 "$SOURCE/lesson/airplanes.json" "$SOURCE/lesson/students.json"' in setup
    assert subprocess.run(["bash", "-n", "-c", setup]).returncode == 0
    rows = json.loads(texts["lesson/students.json"])
    assert [row["student_id"] for row in rows] == bundle["students"]
    assert set(rows[0]) == {"student_id", "email", "airplane"}
    airplanes = json.loads(texts["lesson/airplanes.json"])["airplanes"]
    assert len(airplanes) == 2 and rows[0]["airplane"] != rows[1]["airplane"]
    released = texts[f"lesson/released/0/{name}.ipynb"].decode()
    assert "BEGIN SOLUTION" not in released
    members = dict(texts)
    inner = zipfile.ZipFile(io.BytesIO(texts[wheel]))
    members.update({f"{wheel}/{n}": inner.read(n) for n in inner.namelist()})
    for secret in {bundle["secret"], bundle["secret_text"].strip()}:
        found = [n for n, data in members.items() if secret.encode() in data]
        assert not found, found
    assert stat.S_IMODE(bundle["zip"].stat().st_mode) == 0o600


def test_each_student_is_graded_for_their_own_airplane(bundle):
    first, other, _ = bundle["students"]
    for student, user in ((first, _user(first)), (other, _user(other, sid=False))):
        notebook = _filled(bundle["released"][student], bundle["solutions"])
        results = _submit(bundle, f"own-{student}", notebook, [user])
        assert results["tests"] and all(t["status"] == "passed" for t in results["tests"])
        assert results["score"] == bundle["lesson"].max_points, results["output"]
        text = json.dumps(results)
        assert not any(s in text for s in bundle["students"] if s != student)


def test_typed_values_fit_only_their_own_airplane(bundle):
    first, other, _ = bundle["students"]
    released, refs = bundle["released"], bundle["refs"]
    own = _submit(bundle, "typed-own", _filled(released[first], _typed(refs[first])),
                  [_user(first)])
    assert own["score"] == bundle["lesson"].max_points, own["output"]
    for student, source in ((first, other), (other, first)):
        copied = _filled(released[student], _typed(refs[source]))
        results = _submit(bundle, f"copied-{student}", copied, [_user(student)])
        failed = [t["name"] for t in results["tests"] if t["status"] == "failed"]
        assert len(failed) >= 5, results["tests"]
        assert results["score"] < bundle["lesson"].max_points


def test_an_edited_airplane_cell_is_put_back_and_marked_tampered(bundle):
    first, other, _ = bundle["students"]
    notebook = _filled(bundle["released"][first], bundle["solutions"])
    _given(notebook).source = _given(bundle["released"][other]).source
    results = _submit(bundle, "edited", notebook, [_user(first)])
    assert "Marked tampered" in results["output"]
    assert "The cell giving your airplane ('flight-condition'" in results["output"]
    assert results["score"] == bundle["lesson"].max_points      # judged for their own airplane


STRANGER = {"email": "eve@else.example", "id": 9, "name": "Eve", "sid": "x99"}


@pytest.mark.parametrize("case, words", [
    ("stranger", "Eve (student id x99, e-mail eve@else.example) is not on the class roster"),
    ("group", "were given different airplanes"),
    ("no metadata", "lists no user"),
])
def test_who_cannot_be_given_an_airplane_gets_0_and_a_message(bundle, case, words):
    first, other, _ = bundle["students"]
    users = {"stranger": [STRANGER], "group": [_user(first), _user(other)],
             "no metadata": None}[case]
    notebook = _filled(bundle["released"][first], bundle["solutions"])
    results = _submit(bundle, f"nobody-{case.replace(' ', '-')}", notebook, users)
    assert results["score"] == 0.0 and results["tests"] == []
    assert words in results["output"]
    assert results["stdout_visibility"] == "hidden"
