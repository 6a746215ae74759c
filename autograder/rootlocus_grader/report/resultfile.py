"""The per-submission results file ``results/<name>.json``: written last, it marks a submission done.

It holds everything every other report is rendered from (points, statuses, messages, hints,
revealed values, the student's identity, when it was handed in, what went wrong writing its
reports), so the gradebook, the feedback pages and the LMS exports can be rendered again at any
time (after an override, with a late policy) without grading anything again.

Examples
--------
>>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
>>> r = SubmissionResult("x", "x.ipynb", "malformed", "not JSON", (), (), 0.1, 8.0)
>>> results_json(r)["total"], results_json(r, key="k")["key"]
(0.0, 'k')
"""

from __future__ import annotations

import json
from typing import Any

from rootlocus_grader.report.records import (
    QUESTION_STATUSES,
    SUBMISSION_STATUSES,
    QuestionResult,
    SubmissionResult,
)


def results_json(result: SubmissionResult, *, key: str = "") -> dict[str, Any]:
    """The per-submission result as JSON-able data.

    Parameters
    ----------
    result
        The submission's result.
    key
        The grading key it was graded under (see :mod:`rootlocus_grader.run.batch`), by which a
        later run of the same batch knows it need not grade it again; ``""`` for none.
    """
    return {
        "name": result.name,
        "student_id": result.student_id,
        "student_name": result.student_name,
        "source": result.source,
        "submitted": result.submitted,
        "marked_late": result.marked_late,
        "status": result.status,
        "message": result.message,
        "total": result.total,
        "max": result.max_points,
        "seconds": round(result.seconds, 3),
        "attempts": result.attempts,
        "limits": result.limits,
        "airplane": result.airplane,
        "key": key,
        "notes": list(result.notes),
        "report_errors": list(result.report_errors),
        "questions": {
            q.question_id: {"points": q.points, "max": q.max_points, "status": q.status,
                            "message": q.message, "hint": q.hint, "revealed": q.revealed}
            for q in result.questions
        },
    }


def result_text(result: SubmissionResult, *, key: str = "") -> str:
    """:func:`results_json` as the text of the results file."""
    return json.dumps(results_json(result, key=key), indent=2, ensure_ascii=False) + "\n"


def result_from_json(data: Any) -> SubmissionResult:
    """Read back what :func:`results_json` wrote (the locus pictures and the executed notebook
    are not in that file: they are in ``figures/`` and ``executed/``).

    Raises
    ------
    ValueError
        When ``data`` is not such a record.

    Examples
    --------
    >>> r = SubmissionResult("al", "al.ipynb", "graded", "", (QuestionResult("q1", 1.0, 2.0,
    ...                      "partial", "half", "a hint", revealed="1.5"),), ("a note",), 1.5,
    ...                      2.0, attempts=2, student_id="s1", student_name="Al Ng",
    ...                      report_errors=("the figure of q1 could not be drawn",))
    >>> back = result_from_json(json.loads(result_text(r, key="k")))
    >>> back == r, back.attempts, back.student_name
    (True, 2, 'Al Ng')
    >>> result_from_json(dict(results_json(r), status="lost"))
    Traceback (most recent call last):
    ...
    ValueError: unknown submission status 'lost' (this grader writes graded, tampered, malformed); the record was not written by this version of the grader: grade the submission again
    """
    try:
        if data["status"] not in SUBMISSION_STATUSES:
            raise ValueError(f"unknown submission status {data['status']!r} (this grader "
                             f"writes {', '.join(SUBMISSION_STATUSES)}); the record was not "
                             "written by this version of the grader: grade the submission again")
        questions = []
        for question_id, entry in dict(data["questions"]).items():
            if entry["status"] not in QUESTION_STATUSES:
                raise ValueError(f"unknown question status {entry['status']!r}")
            questions.append(QuestionResult(str(question_id), float(entry["points"]),
                                            float(entry["max"]), entry["status"],
                                            str(entry["message"]), str(entry["hint"]),
                                            revealed=str(entry["revealed"])))
        return SubmissionResult(name=str(data["name"]), source=str(data["source"]),
                                status=data["status"], message=str(data["message"]),
                                questions=tuple(questions),
                                notes=tuple(str(note) for note in data["notes"]),
                                seconds=float(data["seconds"]), max_points=float(data["max"]),
                                attempts=int(data["attempts"]),
                                limits=str(data.get("limits", "")),
                                airplane=str(data.get("airplane", "")),
                                student_id=str(data["student_id"]),
                                student_name=str(data["student_name"]),
                                submitted=str(data["submitted"]),
                                marked_late=bool(data["marked_late"]),
                                report_errors=tuple(str(e) for e in data["report_errors"]))
    except (KeyError, TypeError, AttributeError) as error:
        raise ValueError(f"not a result record of the grader ({type(error).__name__}: "
                         f"{error})") from None
