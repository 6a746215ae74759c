"""Report: gradebook CSV, result JSON, Gradescope JSON and feedback HTML, written atomically."""

from __future__ import annotations

import base64
import csv
import dataclasses
import html
import io
import json
import re

import matplotlib.image
import numpy as np
import pytest

from rootlocus_grader.report.feedback import feedback_html
from rootlocus_grader.report.files import write_atomic
from rootlocus_grader.report.gradebook import Row, gradebook_csv, gradebook_table, summary_line
from rootlocus_grader.report.gradescope import gradescope_json
from rootlocus_grader.report.outputs import write_submission_reports
from rootlocus_grader.report.resultfile import result_from_json, results_json
from rootlocus_grader.run.batch import finished_result
from rootlocus_grader.run.pipeline import tampered_message
from rootlocus_grader.report.records import (
    SUBMISSION_STATUSES,
    Curve,
    LocusPicture,
    QuestionResult,
    SubmissionResult,
)

ANGLE = np.linspace(0, np.pi, 30)
PICTURE = LocusPicture(reference=(Curve(tuple(-1 + np.cos(ANGLE)), tuple(np.sin(ANGLE))),),
                       student=(Curve(tuple(-1 + np.cos(ANGLE[::3])), tuple(np.sin(ANGLE[::3]))),))
QUESTIONS = (
    QuestionResult("q1", 2.0, 2.0, "passed", "omega_n: correct", "hint one"),
    QuestionResult("q2", 0.0, 2.0, "error", "your answer cell raised ZeroDivisionError: boom",
                   "hint <two>", revealed="poles = [-3.]"),
    QuestionResult("q3", 1.5, 3.0, "partial", "on the locus but not covering it", "", picture=PICTURE),
)
GRADED = SubmissionResult("alice", "subs/alice.ipynb", "graded", "", QUESTIONS,
                          ("the locked cell 'setup' was changed; the grader ran the original",),
                          3.2, 7.0, student_id="alice", student_name="Alice Liddell")
MALFORMED = SubmissionResult("bob", "subs/bob.ipynb", "malformed",
                             "the file is not a Jupyter notebook: it is not JSON", (), (), 0.01, 7.0,
                             student_id="bob")
ALTERED = ("the locked cell 'setup' (cell 2 of your notebook) was changed; the grader ran the "
           "released version of it instead, and your points come from that run; leave cells "
           "marked read-only as they are",)
TAMPERED = SubmissionResult("carol", "subs/carol.ipynb", "tampered", tampered_message(ALTERED),
                            QUESTIONS, ("the locked cell 'system' was deleted; the grader ran "
                                        "the original",), 3.0, 7.0, student_id="carol")


def test_csv_has_a_row_per_submission_with_points_and_statuses():
    rows = list(csv.DictReader(io.StringIO(gradebook_csv([Row(GRADED), Row(MALFORMED)],
                                                         ["q1", "q2", "q3"]))))
    assert [(r["student_id"], r["name"], r["source"]) for r in rows] == \
        [("alice", "Alice Liddell", "subs/alice.ipynb"), ("bob", "", "subs/bob.ipynb")]
    assert rows[0]["total"] == "3.5" and rows[0]["max"] == "7"
    assert (rows[0]["q2_points"], rows[0]["q2_status"]) == ("0", "error")
    assert rows[1]["status"] == "malformed" and rows[1]["q1_status"] == "malformed"
    assert "not JSON" in rows[1]["message"]


def test_result_json_has_points_max_status_message_per_question():
    data = json.loads(json.dumps(results_json(GRADED)))
    assert data["total"] == 3.5 and data["max"] == 7.0
    assert data["questions"]["q3"] == {"points": 1.5, "max": 3.0, "status": "partial",
                                       "message": "on the locus but not covering it",
                                       "hint": "", "revealed": ""}
    assert (data["student_id"], data["student_name"]) == ("alice", "Alice Liddell")


def test_gradescope_json_follows_the_schema():
    data = gradescope_json(Row(GRADED))
    assert set(data) == {"score", "output", "execution_time", "visibility", "tests"}
    assert data["score"] == 3.5 and isinstance(data["output"], str)
    for test, question in zip(data["tests"], QUESTIONS, strict=True):
        assert set(test) == {"name", "number", "score", "max_score", "status", "output",
                             "visibility"}
        assert test["status"] == ("passed" if question.status == "passed" else "failed")
        assert (test["score"], test["max_score"]) == (question.points, question.max_points)
        assert test["visibility"] in ("visible", "hidden", "after_due_date", "after_published")
    assert "Hint: hint <two>" in data["tests"][1]["output"]
    assert "Hint" not in data["tests"][0]["output"]
    assert gradescope_json(Row(MALFORMED))["tests"] == []
    assert "not JSON" in gradescope_json(Row(MALFORMED))["output"]


def test_feedback_page_escapes_text_and_embeds_the_locus_plot(tmp_path):
    write_submission_reports(tmp_path, GRADED, title="Mini <lesson>")
    page = (tmp_path / "feedback" / "alice.html").read_text()
    assert "hint &lt;two&gt;" in page and "<two>" not in page and "Mini &lt;lesson&gt;" in page
    assert "ZeroDivisionError: boom" in page and "poles = [-3.]" in page
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    assert len(images) == 1
    pixels = matplotlib.image.imread(io.BytesIO(base64.b64decode(images[0])), format="png")
    red = (pixels[..., 0] > 0.75) & (pixels[..., 1] < 0.3) & (pixels[..., 2] < 0.3)
    blue = (pixels[..., 2] > 0.6) & (pixels[..., 0] < 0.3)
    assert red.sum() > 50 and blue.sum() > 50


def test_malformed_feedback_says_why():
    page = feedback_html(Row(MALFORMED), title="Mini")
    assert "could not be graded" in page and "not JSON" in page


def test_table_and_summary():
    table = gradebook_table([Row(GRADED), Row(MALFORMED), Row(TAMPERED)], ["q1", "q2", "q3"])
    assert table.splitlines()[2].split()[:4] == ["alice", "3.5/7", "graded", "2"]
    assert table.splitlines()[3].split()[:3] == ["bob", "0/7", "malformed"]
    assert table.splitlines()[4].split()[:4] == ["carol", "3.5/7", "tampered", "2"]
    assert summary_line([Row(GRADED), Row(MALFORMED)]) == \
        "gradebook: 2 students, mean 1.75/7, 0 with full marks, 1 malformed"
    full = QuestionResult("q1", 7.0, 7.0, "passed", "right", "")
    marked = dataclasses.replace(TAMPERED, questions=(full,))
    assert summary_line([Row(marked), Row(GRADED), Row(MALFORMED)]) == \
        "gradebook: 3 students, mean 3.5/7, 1 with full marks, 1 marked tampered, 1 malformed"


def test_tampered_message_says_what_was_altered_and_that_points_are_kept():
    message = tampered_message([*ALTERED, "cell 9 of your notebook carries marks that only the "
                                "grader writes"])
    assert message.startswith("Your notebook was changed where students may not change it, so "
                              "it is marked tampered. The mark itself costs no points")
    assert message.endswith(" The locked cell 'setup' (cell 2 of your notebook) was changed; "
                            "the grader ran the released version of it instead, and your points "
                            "come from that run; leave cells marked read-only as they are. Cell "
                            "9 of your notebook carries marks that only the grader writes.")


def test_a_tampered_submission_keeps_its_points_everywhere_and_says_why():
    rows = list(csv.DictReader(io.StringIO(gradebook_csv([Row(TAMPERED)], ["q1", "q2", "q3"]))))
    assert (rows[0]["status"], rows[0]["total"], rows[0]["q1_status"]) == ("tampered", "3.5",
                                                                          "passed")
    assert rows[0]["message"] == TAMPERED.message and "'setup'" in rows[0]["message"]
    data = gradescope_json(Row(TAMPERED))
    assert data["score"] == 3.5 == TAMPERED.total
    assert [test["score"] for test in data["tests"]] == [q.points for q in QUESTIONS]
    lines = data["output"].split("\n")
    assert lines[:2] == ["Score: 3.5 / 7", f"Marked tampered: {TAMPERED.message}"]
    assert lines[2] == f"Note: {TAMPERED.notes[0]}"
    assert "Marked tampered" not in gradescope_json(Row(GRADED))["output"]
    page = feedback_html(Row(TAMPERED), title="Mini")
    status = re.search(r'Status: <span class="status" style="color:(#[0-9a-f]{6})">([^<]*)<', page)
    assert status.groups() == ("#b26a00", "graded, and marked tampered")
    assert "Score: <b>3.5</b> of 7 points" in page
    box = re.search(r'<div class="tampered"><b>Marked tampered</b><p class="message">([^<]*)</p>',
                    page)
    assert box.group(1) == html.escape(TAMPERED.message)
    assert "The locked cell &#x27;setup&#x27; (cell 2 of your notebook) was changed" in box.group(1)
    plain = re.search(r'Status: <span class="status" style="color:(#[0-9a-f]{6})">([^<]*)<',
                      feedback_html(Row(GRADED), title="Mini"))
    assert plain.groups() == ("#1b7f3b", "graded")
    assert "Marked tampered" not in feedback_html(Row(GRADED), title="Mini")


@pytest.mark.parametrize("result", [GRADED, MALFORMED, TAMPERED], ids=lambda r: r.status)
def test_every_status_round_trips_through_the_results_file(result):
    assert result.status in SUBMISSION_STATUSES
    back = result_from_json(json.loads(json.dumps(results_json(result, key="k"))))
    unpictured = tuple(dataclasses.replace(q, picture=None) for q in result.questions)
    assert back == dataclasses.replace(result, questions=unpictured)   # figures are files


def test_an_unknown_status_is_a_clear_error_and_the_batch_grades_it_again(tmp_path):
    write_submission_reports(tmp_path, TAMPERED, title="Mini", key="k1")
    assert finished_result(tmp_path, "carol", "k1").status == "tampered"
    record = tmp_path / "results" / "carol.json"
    data = json.loads(record.read_text())
    with pytest.raises(ValueError, match=r"unknown submission status 'regraded' \(this grader "
                                         r"writes graded, tampered, malformed\)"):
        result_from_json({**data, "status": "regraded"})
    record.write_text(json.dumps({**data, "status": "regraded"}))
    assert finished_result(tmp_path, "carol", "k1") is None      # not reused: graded again


def test_reports_are_written_atomically(tmp_path):
    write_submission_reports(tmp_path, GRADED, title="Mini")
    written = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*"))
    assert written == ["feedback", "feedback/alice.html", "figures", "figures/alice",
                       "figures/alice/q3.png", "gradescope", "gradescope/alice.json",
                       "results", "results/alice.json"]
    target = tmp_path / "x.txt"
    write_atomic(target, "one")
    with pytest.raises(TypeError):
        write_atomic(target, 5)  # type: ignore[arg-type]
    assert target.read_text() == "one" and list(tmp_path.glob(".x.txt.*")) == []
