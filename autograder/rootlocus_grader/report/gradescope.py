"""One student's result in Gradescope's ``results.json`` schema.

Top level ``score``, ``output``, ``execution_time``, ``visibility`` and ``tests``; each test has
``name``, ``number``, ``score``, ``max_score``, ``status`` (``passed`` when it earned full marks,
else ``failed``), ``output`` and ``visibility``. Overrides and the late penalty are applied as
in the gradebook.

Examples
--------
>>> from rootlocus_grader.report.gradebook import Row
>>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
>>> q = QuestionResult("q2", 0.5, 1.0, "partial", "one root of three is off", "")
>>> data = gradescope_json(Row(SubmissionResult("a", "a.ipynb", "graded", "", (q,), (), 2.0, 1.0)))
>>> sorted(data), data["tests"][0]["status"]
(['execution_time', 'output', 'score', 'tests', 'visibility'], 'failed')
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rootlocus_grader.report.feedback import STATUS_WORDS
from rootlocus_grader.report.gradebook import Row, number
from rootlocus_grader.report.records import QuestionResult


def _question_output(row: Row, question: QuestionResult) -> str:
    lines = [f"{STATUS_WORDS.get(question.status, question.status)}: {question.message}"]
    if question.status == "partial":
        lines.insert(0, f"Partial credit: {number(question.points)} of "
                        f"{number(question.max_points)} points.")
    override = row.overrides.get(question.question_id)
    if override is not None:
        lines.append(f"Set by your instructor: {number(override.points)} points (the grader "
                     f"gave {number(question.points)})"
                     + (f": {override.comment}" if override.comment else ""))
    if question.status != "passed" and question.hint:
        lines.append(f"Hint: {question.hint}")
    if question.revealed:
        lines.append(f"Expected: {question.revealed}")
    return "\n".join(lines)


def gradescope_json(row: Row, visibility: Mapping[str, str] | None = None) -> dict[str, Any]:
    """The row in Gradescope's ``results.json`` schema.

    ``visibility`` maps question ids to Gradescope's visibility of their test (``visible``,
    ``hidden``, ``after_due_date``, ``after_published``: the check spec's ``visibility``);
    questions it does not name are ``visible``.
    """
    result = row.result
    if result.status == "malformed":
        output = f"Your submission could not be graded: {result.message}"
    else:
        output = f"Score: {number(row.total)} / {number(result.max_points)}"
        if row.late is not None:
            output += (f"\nLate by {row.late.days} day{'s' if row.late.days != 1 else ''} "
                       f"({row.late.basis}): {number(row.late.percent)} % off")
        if result.status == "tampered":
            output += f"\nMarked tampered: {result.message}"
        if result.notes:
            output += "\n" + "\n".join(f"Note: {note}" for note in result.notes)
    tests = []
    for position, question in enumerate(result.questions, start=1):
        points = row.points_of(question)
        tests.append({
            "name": question.question_id,
            "number": str(position),
            "score": points,
            "max_score": question.max_points,
            "status": "passed" if points >= question.max_points else "failed",
            "output": _question_output(row, question),
            "visibility": (visibility or {}).get(question.question_id, "visible"),
        })
    return {"score": row.total, "output": output, "execution_time": round(result.seconds, 3),
            "visibility": "visible", "tests": tests}
