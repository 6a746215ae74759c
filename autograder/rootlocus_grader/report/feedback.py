"""The feedback page a student gets back: score, per question status, message, hint, figure.

A pure function of a gradebook :class:`~rootlocus_grader.report.gradebook.Row` and the PNG
figures drawn when it was graded, so it can be rendered again after an override or with a late
policy. Everything the student wrote is escaped; the page runs no script.

Examples
--------
>>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
>>> q = QuestionResult("q1", 0.0, 1.0, "failed", "<script>x</script>", "Use numpy.roots.")
>>> r = SubmissionResult("s1", "a.ipynb", "graded", "", (q,), (), 1.0, 1.0, student_id="s1")
>>> page = feedback_html(Row(r), title="Modes")
>>> "<script>" in page, "&lt;script&gt;" in page, "Use numpy.roots." in page
(False, True, True)
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping

from rootlocus_grader.report.gradebook import Row, number

STATUS_WORDS = {
    "passed": "passed", "partial": "partly right", "failed": "not right yet",
    "missing": "not answered", "error": "your cell raised an error",
    "timeout": "ran out of time", "kernel_died": "the kernel died",
    "tampered": "could not be graded", "malformed": "not a readable notebook",
}
_STATUS_COLOURS = {
    "passed": "#1b7f3b", "partial": "#b26a00", "failed": "#b00020", "missing": "#555555",
    "error": "#b00020", "timeout": "#b00020", "kernel_died": "#b00020", "tampered": "#b00020",
}
_SUBMISSION_WORDS = {
    "graded": "graded", "tampered": "graded, and marked tampered",
    "malformed": "not a readable notebook",
}
_SUBMISSION_COLOURS = {"graded": "#1b7f3b", "tampered": "#b26a00", "malformed": "#b00020"}
REPORT_TROUBLE = ("Part of this page could not be produced (the grader failed on it); your "
                  "instructor has been told. Your points are not affected.")

_PAGE_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 880px; margin: 2em auto; padding: 0 1em;
       color: #1d1d1d; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
.score { font-size: 1.3em; margin: 0.3em 0 1.2em; }
section.question { border: 1px solid #d0d0d0; border-radius: 8px; padding: 0.8em 1.1em;
                   margin: 1em 0; }
section.question h2 { font-size: 1.15em; margin: 0 0 0.3em; }
.status { font-weight: 600; }
.hint { background: #f4f6fb; border-left: 4px solid #6b8cce; padding: 0.4em 0.7em; }
.message { white-space: pre-wrap; }
.notes { background: #fff7e6; border-left: 4px solid #e0a030; padding: 0.4em 0.7em; }
.override { background: #eef7ee; border-left: 4px solid #1b7f3b; padding: 0.4em 0.7em; }
.tampered { background: #fff1e0; border-left: 4px solid #b26a00; padding: 0.4em 0.7em;
            margin: 0.8em 0; }
img.locus { max-width: 100%; border: 1px solid #e0e0e0; }
"""


def feedback_html(row: Row, *, title: str, figures: Mapping[str, bytes] | None = None) -> str:
    """A feedback page for the student.

    Parameters
    ----------
    row
        The student's gradebook row (result, overrides, lateness).
    title
        The lesson's title.
    figures
        Question id -> PNG of the student's locus over the true one (embedded as base64).
    """
    figures = figures or {}
    result = row.result
    escape = html.escape
    who = result.student_name or result.student_id or result.name
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>{escape(title)}: feedback for {escape(who)}</title>",
             f"<style>{_PAGE_STYLE}</style></head><body>",
             f"<h1>{escape(title)}</h1>",
             f"<p>Feedback for <b>{escape(who)}</b>"
             + (f" ({escape(result.student_id)})" if result.student_name and result.student_id
                else "") + "</p>"]
    status = (f'<p class="verdict">Status: <span class="status" style="color:'
              f'{_SUBMISSION_COLOURS.get(result.status, "#1d1d1d")}">'
              f"{escape(_SUBMISSION_WORDS.get(result.status, result.status))}</span></p>")
    if result.status == "malformed":
        parts.append('<p class="score">Your notebook could not be graded.</p>')
        parts.append(status)
        parts.append(f'<p class="message">{escape(result.message)}</p>')
    else:
        parts.append(f'<p class="score">Score: <b>{number(row.total)}</b> of '
                     f"{number(result.max_points)} points</p>")
        parts.append(status)
    if row.late is not None:
        parts.append(f'<div class="notes"><b>Late</b><p>{row.late.days} day'
                     f'{"s" if row.late.days != 1 else ""} late ({escape(row.late.basis)}): '
                     f"{number(row.late.percent)} % off, {number(row.points)} points become "
                     f"{number(row.total)}.</p></div>")
    if result.status == "tampered":
        parts.append(f'<div class="tampered"><b>Marked tampered</b>'
                     f'<p class="message">{escape(result.message)}</p></div>')
    if result.limits:
        parts.append(f'<p class="limits">Limits while it ran: {escape(result.limits)}</p>')
    if result.notes:
        items = "".join(f"<li>{escape(note)}</li>" for note in result.notes)
        parts.append(f'<div class="notes"><b>Notes</b><ul>{items}</ul></div>')
    if result.report_errors:
        parts.append(f'<div class="notes"><p>{escape(REPORT_TROUBLE)}</p></div>')
    for question in result.questions:
        colour = _STATUS_COLOURS.get(question.status, "#1d1d1d")
        override = row.overrides.get(question.question_id)
        parts.append(f'<section class="question" id="{escape(question.question_id)}">')
        parts.append(f"<h2>Question {escape(question.question_id)}: "
                     f"{number(row.points_of(question))} / {number(question.max_points)}</h2>")
        parts.append(f'<p><span class="status" style="color:{colour}">'
                     f"{escape(STATUS_WORDS.get(question.status, question.status))}</span></p>")
        if question.message:
            parts.append(f'<p class="message">{escape(question.message)}</p>')
        if override is not None:
            comment = f": {escape(override.comment)}" if override.comment else ""
            parts.append(f'<p class="override"><b>Set by your instructor:</b> '
                         f"{number(override.points)} points (the grader gave "
                         f"{number(question.points)}){comment}</p>")
        if question.status != "passed" and question.hint:
            parts.append(f'<p class="hint"><b>Hint:</b> {escape(question.hint)}</p>')
        if question.revealed:
            parts.append(f'<p class="message"><b>Expected:</b> {escape(question.revealed)}</p>')
        png = figures.get(question.question_id)
        if png is not None:
            data = base64.b64encode(png).decode("ascii")
            parts.append(f'<p><img class="locus" alt="your locus (red dots) over the true '
                         f'locus (blue lines)" src="data:image/png;base64,{data}"></p>')
        parts.append("</section>")
    parts.append("</body></html>")
    return "\n".join(parts)


def fallback_html(row: Row, *, title: str) -> str:
    """A plain page with the score alone, for when :func:`feedback_html` fails.

    Examples
    --------
    >>> from rootlocus_grader.report.records import SubmissionResult
    >>> "Score: 0 of 2" in fallback_html(Row(SubmissionResult("s", "s.ipynb", "graded", "",
    ...                                                  (), (), 0.0, 2.0)), title="L")
    True
    """
    escape = html.escape
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{escape(title)}</title></head><body><h1>{escape(title)}</h1>"
            f"<p>Score: {number(row.total)} of {number(row.result.max_points)}</p>"
            f"<p>{escape(REPORT_TROUBLE)}</p></body></html>\n")
