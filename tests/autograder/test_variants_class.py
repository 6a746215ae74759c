"""A class of 50 with an airplane each, end to end: release, hand in, grade, copied values.

The lesson is lesson 1 with a check spec that varies only the airspeed, over two values,
so the 50 students share two airplanes and the reference cache by variant is exercised; one
batch is graded once (module-scoped) and every assertion reads it.
"""

from __future__ import annotations

import copy
import csv
import io
import json
from pathlib import Path

import nbformat
import numpy as np
import pytest
import sympy

from rootlocus.aircraft import V_N
from rootlocus.variants import ParameterRange, VariantFamily
from rootlocus_grader.author.variants import (VARIANT_CELL_ID, class_variants, variant_key,
                                              variant_label)
from rootlocus_grader.cli import main
from rootlocus_grader.keys import LESSON_KEY
from rootlocus_grader.prepare.sanitize import is_answer, nbgrader

ROOT = Path(__file__).resolve().parents[2]
SOURCE = ROOT / "lessons" / "01_modes_of_motion.ipynb"
SECRET = "the instructor's secret for the class tests"
FAMILY = VariantFamily(ranges=(ParameterRange(V_N, "100", "101", "1"),))
VARIANTS = '\n[variants]\nV_N = { low = "100", high = "101", step = "1" }\n'
STUDENTS = [f"s{i:02d}" for i in range(1, 51)]


def build_lesson(folder: Path) -> Path:
    """Lesson 1 whose [variants] table varies the airspeed only, over two values."""
    notebook = nbformat.read(str(SOURCE), as_version=4)
    (given,) = [cell for cell in notebook.cells
                if nbgrader(cell).get("grade_id") == VARIANT_CELL_ID]
    assert given.source.strip().endswith("condition = rl.example_flight_condition()")
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / SOURCE.name
    nbformat.write(notebook, str(target))
    spec = SOURCE.with_name(SOURCE.name.replace(".ipynb", ".checks.toml")).read_text()
    head, _, _ = spec.partition("\n[variants]\n")         # the table is the spec's last
    (folder / target.name.replace(".ipynb", ".checks.toml")).write_text(head + VARIANTS)
    return target


def _solutions(lesson: nbformat.NotebookNode) -> dict[str, str]:
    out = {}
    for cell in lesson.cells:
        if is_answer(cell):
            out[str(nbgrader(cell)["grade_id"])] = "\n".join(
                line for line in cell.source.split("\n") if "### " not in line)
    return out


def _literal(value) -> str:
    if isinstance(value, sympy.Poly):
        return repr([float(c) for c in value.all_coeffs()])
    if isinstance(value, np.ndarray):
        return f"np.array({[complex(x) for x in value.ravel()]!r})"
    if isinstance(value, complex):
        return repr(value)
    return repr(float(value))


def _typed(references: dict) -> dict[str, str]:
    """Answer cells that type the numbers of ``references`` (question -> variable -> value)."""
    return {qid: "\n".join(f"{name} = {_literal(value)}" for name, value in values.items())
            for qid, values in references.items()}


def _filled(released: nbformat.NotebookNode, sources: dict[str, str]) -> nbformat.NotebookNode:
    notebook = copy.deepcopy(released)
    for cell in notebook.cells:
        if is_answer(cell):
            cell.source = sources[str(nbgrader(cell)["grade_id"])]
    return notebook


def _given(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    (cell,) = [c for c in notebook.cells if nbgrader(c).get("grade_id") == VARIANT_CELL_ID]
    return cell


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """Release to 50 students, hand in a mix, grade once; everything the tests look at."""
    from rootlocus_grader.author.secret import read_secret
    from rootlocus_grader.run.pipeline import CACHE_DIR, GradeOptions, load_lesson, \
        reference_answers

    root = tmp_path_factory.mktemp("variants-class")
    lesson_path = build_lesson(root / "lesson")
    roster = root / "roster.csv"
    roster.write_text("student_id,name,email,section\n" + "".join(
        f"{s},Student {s.upper()},{s}@uni.example,{'AB'[i % 2]}\n"
        for i, s in enumerate(STUDENTS)))
    secret_file = root / "course.secret"
    secret_file.write_text(SECRET + "\n")
    secret_file.chmod(0o600)
    secret = read_secret(secret_file)
    variants = class_variants(STUDENTS, secret, FAMILY)
    keys = sorted({variant_key(v) for v in variants.values()})
    assert len(keys) == 2, "this secret's 50 draws give both airspeeds"
    group = {key: [s for s in STUDENTS if variant_key(variants[s]) == key] for key in keys}
    a, b = group[keys[0]], group[keys[1]]
    out, release = root / "out", root / "release"
    printed = io.StringIO()
    assert main(["release", str(lesson_path), "--out", str(release), "--roster", str(roster),
                 "--secret", str(secret_file), "--cache", str(out), "--jobs", "2"],
                stdout=printed) == 0
    cached = sorted((out / CACHE_DIR).glob("references-*.json"))
    stamps = {p.name: p.stat().st_mtime_ns for p in cached}

    lesson = load_lesson(lesson_path)
    options = GradeOptions()
    refs = {key: reference_answers(lesson, options, out, variants[group[key][0]]).values
            for key in keys}
    solutions = _solutions(lesson.notebook)
    mine = {s: nbformat.read(str(release / lesson.name / f"{s}.ipynb"), as_version=4)
            for s in STUDENTS}
    plan: dict[str, tuple[str, nbformat.NotebookNode]] = {}
    for s in a[:6] + b[:6]:
        plan[s] = ("correct", _filled(mine[s], solutions))
    wrong = dict(solutions, q4="omega_ph, zeta_ph, period_ph = 0.5, 0.5, 5.0")
    for s in a[6:8] + b[6:8]:
        plan[s] = ("partly wrong", _filled(mine[s], wrong))
    for s in a[8:10]:
        plan[s] = ("copied", _filled(mine[s], _typed(refs[keys[1]])))
    for s in b[8:10]:
        plan[s] = ("copied", _filled(mine[s], _typed(refs[keys[0]])))
    plan[a[10]] = ("typed own", _filled(mine[a[10]], _typed(refs[keys[0]])))
    plan[b[10]] = ("typed own", _filled(mine[b[10]], _typed(refs[keys[1]])))
    for s in a[11:13] + b[11:12]:
        plan[s] = ("blank", copy.deepcopy(mine[s]))
    for s in a[13:14] + b[13:14]:
        other = copy.deepcopy(mine[s])
        other.metadata[LESSON_KEY] = {"name": "02_evans_rules", "title": "Evans' rules"}
        plan[s] = ("wrong lesson", other)
    for s, source in ((a[14], b[0]), (b[14], a[0])):
        edited = _filled(mine[s], solutions)
        _given(edited).source = _given(mine[source]).source     # another student's airplane
        plan[s] = ("edited variant", edited)
    submissions = root / "submissions"
    submissions.mkdir()
    for s, (_, notebook) in plan.items():
        nbformat.write(notebook, str(submissions / f"{s}.ipynb"))
    for name in ("stranger", "s99"):
        nbformat.write(_filled(mine[a[0]], solutions), str(submissions / f"{name}.ipynb"))
    code = main(["grade", str(lesson_path), str(submissions), "--out", str(out),
                 "--roster", str(roster), "--secret", str(secret_file), "--jobs", "2"])
    assert code == 0
    results = {}
    for path in (out / "results").glob("*.json"):
        data = json.loads(path.read_text())
        results[data["student_id"]] = data
    return {"root": root, "out": out, "release": release, "lesson": lesson, "plan": plan,
            "variants": variants, "keys": keys, "groups": (a, b), "refs": refs,
            "results": results, "grades": {r["student_id"]: r for r in _csv(out / "grades.csv")},
            "manifest": _csv(out / "manifest.csv"), "cached": stamps, "secret": secret,
            "printed": printed.getvalue()}


pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]


def _kind(graded, kind):
    return [s for s, (k, _) in graded["plan"].items() if k == kind]


def test_every_roster_student_gets_a_notebook_with_their_own_airplane(graded):
    folder = graded["release"] / graded["lesson"].name
    assert sorted(p.stem for p in folder.glob("*.ipynb")) == STUDENTS
    a, b = graded["groups"]
    first_a = nbformat.read(str(folder / f"{a[0]}.ipynb"), as_version=4)
    first_b = nbformat.read(str(folder / f"{b[0]}.ipynb"), as_version=4)
    assert nbformat.read(str(folder / f"{a[1]}.ipynb"), as_version=4) == first_a
    differ = [i for i, (x, y) in enumerate(zip(first_a.cells, first_b.cells)) if x != y]
    assert [nbgrader(first_a.cells[i]).get("grade_id") for i in differ] == [VARIANT_CELL_ID]
    for student in (a[0], b[0]):
        value = graded["variants"][student].decimal("V_N")
        cell = _given(nbformat.read(str(folder / f"{student}.ipynb"), as_version=4))
        assert f'aircraft.V_N: sympy.Rational("{value}")' in cell.source
        assert cell.metadata["nbgrader"]["locked"] is True and cell.metadata["editable"] is False


def test_references_are_computed_once_per_airplane_and_reused_by_grading(graded):
    from rootlocus_grader.run.pipeline import CACHE_DIR

    cached = sorted((graded["out"] / CACHE_DIR).glob("references-*.json"))
    assert len(cached) == 2
    assert {p.name: p.stat().st_mtime_ns for p in cached} == graded["cached"]


def test_correct_work_scores_full_marks_for_each_airplane(graded):
    for student in _kind(graded, "correct") + _kind(graded, "typed own"):
        result = graded["results"][student]
        assert (result["status"], result["total"]) == ("graded", result["max"]), student


def test_partly_wrong_work_loses_the_wrong_question_only(graded):
    for student in _kind(graded, "partly wrong"):
        by = graded["results"][student]["questions"]
        assert by["q4"]["points"] == 0
        assert all(q["points"] == q["max"] for qid, q in by.items() if qid != "q4")


def test_the_other_airplanes_typed_values_are_wrong_where_the_airplane_matters(graded):
    keys, refs = graded["keys"], graded["refs"]
    differs = {qid for qid in refs[keys[0]] if any(
        not np.allclose(np.asarray(_as_numbers(refs[keys[0]][qid][n])),
                        np.asarray(_as_numbers(refs[keys[1]][qid][n])), rtol=1e-9)
        for n in refs[keys[0]][qid])}
    assert len(differs) >= 5
    for student in _kind(graded, "copied"):
        for qid, question in graded["results"][student]["questions"].items():
            if qid in differs:
                assert question["points"] < question["max"], (student, qid)
            else:
                assert question["points"] == question["max"], (student, qid)


def _as_numbers(value):
    if isinstance(value, sympy.Poly):
        return [float(c) for c in value.all_coeffs()]
    return value


def test_the_release_prints_each_students_airplane_and_grades_csv_names_it(graded):
    printed = graded["printed"]
    assert "50 notebooks" in printed and "2 distinct airplanes" in printed
    assert "blank notebook running clean" in printed
    labels = {variant_label(v) for v in graded["variants"].values()}
    assert len(labels) == 2 and all(label.startswith("A-") for label in labels)
    for student, variant in graded["variants"].items():
        assert f"  {student}  {variant_label(variant)}\n" in printed
    for student, row in graded["grades"].items():
        assert row["airplane"] == variant_label(graded["variants"][student]), student
    for student in graded["results"]:           # nothing the student gets back carries it
        label = graded["grades"][student]["airplane"]
        for folder, suffix in (("feedback", ".html"), ("gradescope", ".json")):
            path = graded["out"] / folder / f"{student}{suffix}"
            if path.is_file():
                assert label not in path.read_text(encoding="utf-8"), path


def test_copied_values_name_every_student_of_the_airplane_for_the_instructor_only(graded):
    out, variants = graded["out"], graded["variants"]
    findings = json.loads((out / "copied_values.json").read_text())
    assert sorted(f["student_id"] for f in findings) == sorted(_kind(graded, "copied"))
    for finding in findings:
        copier = finding["student_id"]
        assert finding["student"] == f"Student {copier.upper()} ({copier})"
        assert finding["fits_source"] >= 5 and finding["fits_own"] == 0
        # every student of the batch with the airplane the copy fits, and no one else; a
        # notebook of another lesson is no answers handed in
        fitting = {s for s in graded["results"]
                   if variant_key(variants[s]) != variant_key(variants[copier])}
        sources = finding["sources"]
        assert {s["student_id"] for s in sources} == fitting
        for source in sources:
            assert source["student"] == f"Student {source['student_id'].upper()} " \
                                        f"({source['student_id']})"
            status = graded["results"][source["student_id"]]["status"]
            assert source["handed_in"] is (status in ("graded", "tampered")), source
        same = {s["student_id"]: s["same_values"] for s in sources}
        # the copy typed the airplane's right values as the "typed own" student of that
        # airplane did: all of them the same; those who computed them handed in the same
        # plain numbers (a typed list is not the same value as a computed polynomial); a
        # blank notebook none of them
        for student in _kind(graded, "typed own"):
            if student in same:
                assert same[student] == finding["fits_source"], (copier, student)
                assert sources[0]["same_values"] == finding["fits_source"]
        for student in _kind(graded, "correct"):
            if student in same:
                assert 0 < same[student] <= finding["fits_source"], (copier, student)
        for student in _kind(graded, "blank"):
            if student in same:
                assert same[student] == 0, (copier, student)
        assert [s["same_values"] for s in sources] == sorted(
            (s["same_values"] for s in sources), reverse=True)
    page = (out / "integrity.html").read_text()
    for finding in findings:
        assert finding["student"] in page
        assert all(source["student"] in page for source in finding["sources"])
    handed_back = [p for folder in ("feedback", "results", "gradescope") for p in
                   (out / folder).glob("*")]
    assert handed_back
    for path in handed_back + [out / "grades.csv"]:
        text = path.read_text(encoding="utf-8", errors="replace")
        assert "fits the variant" not in text and "another student's airplane" not in text, path


def test_an_edited_airplane_is_restored_flagged_and_graded_for_the_students_own(graded):
    for student in _kind(graded, "edited variant"):
        result, row = graded["results"][student], graded["grades"][student]
        assert result["status"] == "tampered" and row["status"] == "tampered"
        assert result["total"] == result["max"]
        assert "cell giving your airplane ('flight-condition'" in result["message"]
        assert "cell giving your airplane" in row["message"]
        feedback = (graded["out"] / "feedback" / f"{student}.html").read_text()
        assert "cell giving your airplane" in feedback


def test_blank_and_wrong_lesson_notebooks(graded):
    for student in _kind(graded, "blank"):
        result = graded["results"][student]
        assert result["status"] == "graded" and result["total"] == 0
        assert all(q["status"] == "missing" for q in result["questions"].values())
    for student in _kind(graded, "wrong lesson"):
        result = graded["results"][student]
        assert result["status"] == "malformed" and "02_evans_rules" in result["message"]


def test_every_file_is_in_the_manifest_and_off_roster_files_are_skipped(graded):
    rows = {Path(r["path"]).stem: r for r in graded["manifest"]}
    assert set(rows) == set(graded["plan"]) | {"stranger", "s99"}
    expected = {"correct": "graded", "partly wrong": "graded", "copied": "graded",
                "typed own": "graded", "blank": "graded", "wrong lesson": "malformed",
                "edited variant": "tampered"}
    for student, (kind, _) in graded["plan"].items():
        assert rows[student]["status"] == expected[kind], (student, kind)
        assert rows[student]["student_id"] == student
    for name in ("stranger", "s99"):
        assert rows[name]["status"] == "skipped"
        assert rows[name]["reason"].startswith("not on the roster")
    assert set(graded["results"]) == set(graded["plan"])
    assert set(graded["grades"]) == set(graded["plan"])


def test_the_secret_is_in_nothing_the_grader_wrote(graded):
    secret = graded["secret"]
    for folder in (graded["out"], graded["release"]):
        for path in folder.rglob("*"):
            if path.is_file():
                assert secret not in path.read_text(encoding="utf-8", errors="replace"), path


def test_a_blank_that_fails_for_one_airplane_stops_the_release(tmp_path):
    """Every airplane's blank runs: a cell after an answer that breaks, while the answer is
    still ..., for one of the two airspeeds only stops the release, naming that airplane."""
    from rootlocus_grader.author.secret import read_secret
    from rootlocus_grader.errors import ReleaseError
    from rootlocus_grader.run.pipeline import GradeOptions, load_lesson, release_class
    from rootlocus_grader.run.roster import read_roster

    lesson_path = build_lesson(tmp_path / "lesson")
    notebook = nbformat.read(str(lesson_path), as_version=4)
    (position,) = [i for i, cell in enumerate(notebook.cells)
                   if nbgrader(cell).get("grade_id") == "q1"]
    notebook.cells.insert(position + 1, nbformat.v4.new_code_cell(
        "if condition[V_N] == 101:\n    coefficients = delta_lon.all_coeffs()"))
    nbformat.write(notebook, str(lesson_path))
    # its number in the student's notebook, which has the self-check's cell after the setup
    number = position + 3
    roster_file = tmp_path / "roster.csv"
    roster_file.write_text("student_id,name,email,section\n" + "".join(
        f"{s},Student {s},{s}@uni.example,A\n" for s in STUDENTS[:6]))
    secret_file = tmp_path / "course.secret"
    secret_file.write_text(SECRET + "\n")
    secret_file.chmod(0o600)
    secret = read_secret(secret_file)
    speeds = {variant_key(v) for v in class_variants(STUDENTS[:6], secret, FAMILY).values()}
    assert len(speeds) == 2, "these six students have both airspeeds"
    with pytest.raises(ReleaseError, match=r"blank student notebook .* with the airplane "
                                           rf"V_N = 101 does not run clean: cell {number} "
                                           r"error \(AttributeError"):
        release_class(load_lesson(lesson_path), read_roster(roster_file), secret,
                      tmp_path / "release", GradeOptions(), jobs=2)
    assert not (tmp_path / "release").exists()
