"""The class-wide similarity report of answer cells: planted copies found, honest pairs left alone."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import nbformat
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from class_fixture import (ANSWERS, LESSON, QUESTIONS, build_class, copied_pairs,  # noqa: E402
                           released_lesson, submission, write_class)
from rootlocus_grader.cli import main  # noqa: E402
from rootlocus_grader.errors import IntegrityError  # noqa: E402
from rootlocus_grader.integrity.page import integrity_page  # noqa: E402
from rootlocus_grader.integrity.similarity import (THRESHOLD, answer_document,  # noqa: E402
                                                   similarity_report, starter_document)


@pytest.fixture(scope="module")
def generated_class(tmp_path_factory):
    members = build_class(honest=10, seed=2026)
    folder = tmp_path_factory.mktemp("class")
    write_class(members, folder / "submissions")
    (folder / "submissions" / "broken.ipynb").write_text("not a notebook")
    out = folder / "report"
    code = main(["similarity", str(LESSON), str(folder / "submissions"), "--out", str(out)],
                stdout=open(folder / "stdout.txt", "w"), stderr=sys.stderr)
    assert code == 0
    return members, out, (folder / "stdout.txt").read_text()


def test_planted_copies_are_found_and_honest_pairs_are_not(generated_class):
    members, out, _ = generated_class
    report = json.loads((out / "similarity.json").read_text())
    truth = copied_pairs(members)
    flagged = {frozenset((p["first"], p["second"])) for p in report["pairs"] if p["flagged"]}
    heavy = {pair for pair, shared in truth.items() if shared >= 4}
    assert heavy and heavy <= flagged                       # every copy of 4 or more questions
    assert flagged <= set(truth)                            # no honest pair flagged
    honest = [p["score"] for p in report["pairs"] if frozenset((p["first"], p["second"])) not in truth]
    assert max(honest) < THRESHOLD <= min(p["score"] for p in report["pairs"]
                                          if frozenset((p["first"], p["second"])) in heavy)


def test_the_report_accounts_for_every_file(generated_class):
    members, out, stdout = generated_class
    report = json.loads((out / "similarity.json").read_text())
    assert [s["path"] for s in report["skipped"]] == ["broken.ipynb"]
    names = {p["first"] for p in report["pairs"]} | {p["second"] for p in report["pairs"]}
    assert names == {m.name for m in members}
    assert f"compared {len(members)} submissions (1 skipped)" in stdout


def test_the_page_shows_flagged_pairs_side_by_side(generated_class):
    _, out, _ = generated_class
    page = (out / "similarity.html").read_text()
    assert "copier02 and honest02" in page and "class=\"line match\"" in page
    assert "<script" not in page


def test_the_starter_code_never_counts():
    released = released_lesson()
    starter = starter_document(nbformat.read(LESSON, as_version=4), ANSWERS)
    blank = answer_document(released, list(QUESTIONS))
    assert blank == starter
    members = build_class(honest=10, seed=7)
    documents = {"blank1": blank, "blank2": blank,
                 **{m.name: answer_document(submission(released, m.cells), list(QUESTIONS))
                    for m in members[:3]}}
    report = similarity_report(documents, boilerplate=starter)
    pair = next(p for p in report.pairs if {p.first, p.second} == {"blank1", "blank2"})
    assert pair.score == 0.0


def test_renaming_and_reordering_do_not_hide_a_copy():
    from class_fixture import SOLUTIONS, disguise
    import random
    original = SOLUTIONS["q4"][1]
    copy = disguise(original, ANSWERS["q4"], random.Random(3))
    assert copy != original and "omega_ph" in copy
    report = similarity_report({"a": original, "b": copy, "c": SOLUTIONS["q4"][3]}, boilerplate="",
                               common_fraction=1.0)
    scores = {frozenset((p.first, p.second)): p.score for p in report.pairs}
    assert scores[frozenset("ab")] >= THRESHOLD and scores[frozenset("ac")] < 0.3


def test_student_text_is_escaped_on_the_page():
    hostile = ("x = '<script>alert(1)</script>'  # </pre><img src=x onerror=alert(1)>\n"
               "values = np.roots(np.polyadd(den_a1, gain * np.asarray(num_a1)))\n")
    report = similarity_report({"<b>mallory</b>": hostile, "eve": hostile}, boilerplate="",
                               common_fraction=1.0)
    page = integrity_page("t<i>", report, ())
    assert "<script>" not in page and "<img" not in page and "<b>mallory" not in page
    assert report.flagged and "&lt;script&gt;" in page


def test_bad_inputs_get_clear_errors(tmp_path):
    with pytest.raises(IntegrityError, match="at least two"):
        similarity_report({"a": "x = 1"}, boilerplate="")
    with pytest.raises(IntegrityError, match="threshold"):
        similarity_report({"a": "x = 1", "b": "y = 2"}, boilerplate="", threshold=0)
    empty = tmp_path / "empty"
    empty.mkdir()
    err = open(tmp_path / "err.txt", "w")
    assert main(["similarity", str(LESSON), str(empty), "--out", str(tmp_path / "o")],
                stdout=sys.stdout, stderr=err) == 1
    err.close()
    assert "holds 0 readable notebook(s)" in (tmp_path / "err.txt").read_text()


def test_the_roster_names_the_students_and_leaves_out_anyone_else(generated_class, tmp_path):
    members, out, _ = generated_class
    submissions = out.parent / "submissions"
    kept = [m.name for m in members][1:]
    roster = tmp_path / "roster.csv"
    roster.write_text("student_id,name,email,section\n"
                      + "".join(f"{name},Ms {name.title()},,A\n" for name in kept))
    report_dir = tmp_path / "report"
    assert main(["similarity", str(LESSON), str(submissions), "--out", str(report_dir),
                 "--roster", str(roster)], stdout=open(tmp_path / "out.txt", "w"),
                stderr=sys.stderr) == 0
    report = json.loads((report_dir / "similarity.json").read_text())
    names = {p["first"] for p in report["pairs"]} | {p["second"] for p in report["pairs"]}
    assert names == {f"Ms {name.title()} ({name})" for name in kept}
    skipped = {s["path"]: s["reason"] for s in report["skipped"]}
    assert set(skipped) == {f"{members[0].name}.ipynb", "broken.ipynb"}
    assert skipped[f"{members[0].name}.ipynb"].startswith("not on the roster")
