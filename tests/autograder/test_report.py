"""Report: gradebook CSV, result JSON, Gradescope JSON and feedback HTML, written atomically."""

from __future__ import annotations

import base64
import csv
import io
import json
import re

import matplotlib.image
import numpy as np
import pytest

from rootlocus_grader.report import (
    feedback_html,
    gradebook_csv,
    gradebook_table,
    gradescope_json,
    results_json,
    summary_line,
    write_atomic,
    write_submission_reports,
)
from rootlocus_grader.results import Curve, LocusPicture, QuestionResult, SubmissionResult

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
                          3.2, 7.0)
MALFORMED = SubmissionResult("bob", "subs/bob.ipynb", "malformed",
                             "the file is not a Jupyter notebook: it is not JSON", (), (), 0.01, 7.0)


def test_csv_has_a_row_per_submission_with_points_and_statuses():
    rows = list(csv.DictReader(io.StringIO(gradebook_csv([GRADED, MALFORMED], ["q1", "q2", "q3"]))))
    assert [r["name"] for r in rows] == ["alice", "bob"]
    assert rows[0]["total"] == "3.5" and rows[0]["max"] == "7"
    assert (rows[0]["q2_points"], rows[0]["q2_status"]) == ("0", "error")
    assert rows[1]["status"] == "malformed" and rows[1]["q1_status"] == "malformed"
    assert "not JSON" in rows[1]["message"]


def test_result_json_has_points_max_status_message_per_question():
    data = json.loads(json.dumps(results_json(GRADED)))
    assert data["total"] == 3.5 and data["max"] == 7.0
    assert data["questions"]["q3"] == {"points": 1.5, "max": 3.0, "status": "partial",
                                       "message": "on the locus but not covering it"}


def test_gradescope_json_follows_the_schema():
    data = gradescope_json(GRADED)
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
    assert gradescope_json(MALFORMED)["tests"] == []
    assert "not JSON" in gradescope_json(MALFORMED)["output"]


def test_feedback_page_escapes_text_and_embeds_the_locus_plot():
    page = feedback_html(GRADED, title="Mini <lesson>")
    assert "hint &lt;two&gt;" in page and "<two>" not in page and "Mini &lt;lesson&gt;" in page
    assert "ZeroDivisionError: boom" in page and "poles = [-3.]" in page
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    assert len(images) == 1
    pixels = matplotlib.image.imread(io.BytesIO(base64.b64decode(images[0])), format="png")
    red = (pixels[..., 0] > 0.75) & (pixels[..., 1] < 0.3) & (pixels[..., 2] < 0.3)
    blue = (pixels[..., 2] > 0.6) & (pixels[..., 0] < 0.3)
    assert red.sum() > 50 and blue.sum() > 50


def test_malformed_feedback_says_why():
    page = feedback_html(MALFORMED, title="Mini")
    assert "could not be graded" in page and "not JSON" in page


def test_table_and_summary():
    table = gradebook_table([GRADED, MALFORMED], ["q1", "q2", "q3"])
    assert table.splitlines()[2].split()[:3] == ["alice", "3.5/7", "2"]
    assert "malformed" in table.splitlines()[3]
    assert summary_line([GRADED, MALFORMED]) == \
        "graded 2 submissions: mean 1.75/7, 0 with full marks, 1 malformed"


def test_reports_are_written_atomically(tmp_path):
    write_submission_reports(tmp_path, GRADED, title="Mini")
    written = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*"))
    assert written == ["feedback", "feedback/alice.html", "gradescope", "gradescope/alice.json",
                       "results", "results/alice.json"]
    target = tmp_path / "x.txt"
    write_atomic(target, "one")
    with pytest.raises(TypeError):
        write_atomic(target, 5)  # type: ignore[arg-type]
    assert target.read_text() == "one" and list(tmp_path.glob(".x.txt.*")) == []
