"""Render grading results: gradebook CSV, per-submission JSON, Gradescope JSON, feedback HTML.

Every renderer is a pure function of :class:`~rootlocus_grader.report.records.SubmissionResult`
values; :func:`write_reports` puts them on disk, each file atomically (temporary file in the
same directory, then ``os.replace``), so an interrupted run never leaves half a file.

Examples
--------
>>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
>>> q = QuestionResult("q1", 2.0, 2.0, "passed", "all answers are right", "")
>>> r = SubmissionResult("bob", "bob.ipynb", "graded", "", (q,), (), 1.0, 2.0)
>>> print(gradebook_csv([r], ["q1"]).strip())
name,status,total,max,q1_points,q1_status,message
bob,graded,2,2,2,passed,
>>> gradescope_json(r)["tests"][0]["status"]
'passed'
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import nbformat

from rootlocus_grader.report.records import QuestionResult, SubmissionResult

_STATUS_WORDS = {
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


def _number(value: float) -> str:
    """Points as text: integers without a decimal point, others with up to 3 decimals.

    Examples
    --------
    >>> _number(2.0), _number(1.3333333)
    ('2', '1.333')
    """
    rounded = round(value, 3)
    return str(int(rounded)) if rounded == int(rounded) else f"{rounded:g}"


def results_json(result: SubmissionResult, *, key: str = "") -> dict[str, Any]:
    """The per-submission result as JSON-able data (``results/<name>.json``).

    Parameters
    ----------
    result
        The submission's result.
    key
        The grading key it was graded under (see :mod:`rootlocus_grader.run.batch`), by which a
        later run of the same batch knows it need not grade it again; ``""`` for none.

    Examples
    --------
    >>> from rootlocus_grader.report.records import SubmissionResult
    >>> results_json(SubmissionResult("x", "x.ipynb", "malformed", "not JSON", (), (), 0.1, 8.0))["total"]
    0.0
    """
    return {
        "name": result.name,
        "source": result.source,
        "status": result.status,
        "message": result.message,
        "total": result.total,
        "max": result.max_points,
        "seconds": round(result.seconds, 3),
        "attempts": result.attempts,
        "limits": result.limits,
        "key": key,
        "notes": list(result.notes),
        "questions": {
            q.question_id: {"points": q.points, "max": q.max_points, "status": q.status,
                            "message": q.message}
            for q in result.questions
        },
    }


def result_from_json(data: Any) -> SubmissionResult:
    """Read back what :func:`results_json` wrote: everything the gradebook and the summary use
    (hints, revealed values, locus pictures and the executed notebook are not in that file).

    Raises
    ------
    ValueError
        When ``data`` is not such a record.

    Examples
    --------
    >>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
    >>> r = SubmissionResult("al", "al.ipynb", "graded", "", (QuestionResult("q1", 1.0, 2.0,
    ...                      "partial", "half", ""),), ("a note",), 1.5, 2.0, attempts=2)
    >>> back = result_from_json(json.loads(json.dumps(results_json(r, key="k"))))
    >>> back == r, back.attempts
    (True, 2)
    >>> result_from_json(dict(results_json(r), status="lost"))
    Traceback (most recent call last):
    ...
    ValueError: unknown submission status 'lost' (this grader writes graded, tampered, malformed); the record was not written by this version of the grader: grade the submission again
    """
    from rootlocus_grader.report.records import QUESTION_STATUSES, SUBMISSION_STATUSES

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
                                            str(entry["message"]), ""))
        return SubmissionResult(name=str(data["name"]), source=str(data["source"]),
                                status=data["status"], message=str(data["message"]),
                                questions=tuple(questions),
                                notes=tuple(str(note) for note in data["notes"]),
                                seconds=float(data["seconds"]), max_points=float(data["max"]),
                                attempts=int(data.get("attempts", 1)),
                                limits=str(data.get("limits", "")))
    except (KeyError, TypeError, AttributeError) as error:
        raise ValueError(f"not a result record of the grader ({type(error).__name__}: "
                         f"{error})") from None


def gradebook_csv(results: Sequence[SubmissionResult], question_ids: Sequence[str]) -> str:
    """The gradebook: one row per submission with total, max, and per-question points and status."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    header = ["name", "status", "total", "max"]
    for question_id in question_ids:
        header += [f"{question_id}_points", f"{question_id}_status"]
    writer.writerow([*header, "message"])
    for result in results:
        by_id = {q.question_id: q for q in result.questions}
        row = [result.name, result.status, _number(result.total), _number(result.max_points)]
        for question_id in question_ids:
            question = by_id.get(question_id)
            if question is None:
                row += ["0", result.status]
            else:
                row += [_number(question.points), question.status]
        writer.writerow([*row, result.message])
    return buffer.getvalue()


def _question_output(question: QuestionResult) -> str:
    lines = [f"{_STATUS_WORDS.get(question.status, question.status)}: {question.message}"]
    if question.status != "passed" and question.hint:
        lines.append(f"Hint: {question.hint}")
    if question.revealed:
        lines.append(f"Expected: {question.revealed}")
    return "\n".join(lines)


def gradescope_json(result: SubmissionResult) -> dict[str, Any]:
    """The submission in Gradescope's ``results.json`` schema.

    Top level ``score``, ``output``, ``execution_time``, ``visibility`` and ``tests``; each test
    has ``name``, ``number``, ``score``, ``max_score``, ``status`` (``passed`` when it earned full
    marks, else ``failed``), ``output`` and ``visibility``.

    Examples
    --------
    >>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
    >>> q = QuestionResult("q2", 0.5, 1.0, "partial", "one root of three is off", "")
    >>> data = gradescope_json(SubmissionResult("a", "a.ipynb", "graded", "", (q,), (), 2.0, 1.0))
    >>> sorted(data), data["tests"][0]["status"]
    (['execution_time', 'output', 'score', 'tests', 'visibility'], 'failed')
    """
    if result.status == "malformed":
        output = f"Your submission could not be graded: {result.message}"
    else:
        output = f"Score: {_number(result.total)} / {_number(result.max_points)}"
        if result.status == "tampered":
            output += f"\nMarked tampered: {result.message}"
        if result.notes:
            output += "\n" + "\n".join(f"Note: {note}" for note in result.notes)
    tests = []
    for number, question in enumerate(result.questions, start=1):
        tests.append({
            "name": question.question_id,
            "number": str(number),
            "score": question.points,
            "max_score": question.max_points,
            "status": "passed" if question.status == "passed" else "failed",
            "output": _question_output(question),
            "visibility": "visible",
        })
    return {"score": result.total, "output": output, "execution_time": round(result.seconds, 3),
            "visibility": "visible", "tests": tests}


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
.tampered { background: #fff1e0; border-left: 4px solid #b26a00; padding: 0.4em 0.7em;
            margin: 0.8em 0; }
img.locus { max-width: 100%; border: 1px solid #e0e0e0; }
"""


def feedback_html(result: SubmissionResult, *, title: str,
                  draw: Callable[[Any], bytes] | None = None) -> str:
    """A feedback page for the student: score, and per question the status, message and hint;
    for locus questions their locus over the true one, as an embedded base64 PNG.

    Parameters
    ----------
    result
        The submission's result.
    title
        The lesson's title.
    draw
        Turns a :class:`~rootlocus_grader.report.records.LocusPicture` into PNG bytes
        (default :func:`rootlocus_grader.report.figures.locus_png`).

    Examples
    --------
    >>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
    >>> q = QuestionResult("q1", 0.0, 1.0, "failed", "<script>x</script>", "Use numpy.roots.")
    >>> page = feedback_html(SubmissionResult("a", "a.ipynb", "graded", "", (q,), (), 1.0, 1.0),
    ...                      title="Modes")
    >>> "<script>" in page, "&lt;script&gt;" in page, "Use numpy.roots." in page
    (False, True, True)
    """
    if draw is None:
        from rootlocus_grader.report.figures import locus_png as draw
    escape = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>{escape(title)}: feedback for {escape(result.name)}</title>",
             f"<style>{_PAGE_STYLE}</style></head><body>",
             f"<h1>{escape(title)}</h1>",
             f"<p>Feedback for <b>{escape(result.name)}</b></p>"]
    status = (f'<p class="verdict">Status: <span class="status" style="color:'
              f'{_SUBMISSION_COLOURS.get(result.status, "#1d1d1d")}">'
              f"{escape(_SUBMISSION_WORDS.get(result.status, result.status))}</span></p>")
    if result.status == "malformed":
        parts.append('<p class="score">Your notebook could not be graded.</p>')
        parts.append(status)
        parts.append(f'<p class="message">{escape(result.message)}</p>')
    else:
        parts.append(f'<p class="score">Score: <b>{_number(result.total)}</b> of '
                     f"{_number(result.max_points)} points</p>")
        parts.append(status)
    if result.status == "tampered":
        parts.append(f'<div class="tampered"><b>Marked tampered</b>'
                     f'<p class="message">{escape(result.message)}</p></div>')
    if result.limits:
        parts.append(f'<p class="limits">Limits while it ran: {escape(result.limits)}</p>')
    if result.notes:
        items = "".join(f"<li>{escape(note)}</li>" for note in result.notes)
        parts.append(f'<div class="notes"><b>Notes</b><ul>{items}</ul></div>')
    for question in result.questions:
        colour = _STATUS_COLOURS.get(question.status, "#1d1d1d")
        parts.append(f'<section class="question" id="{escape(question.question_id)}">')
        parts.append(f"<h2>Question {escape(question.question_id)}: "
                     f"{_number(question.points)} / {_number(question.max_points)}</h2>")
        parts.append(f'<p><span class="status" style="color:{colour}">'
                     f"{escape(_STATUS_WORDS.get(question.status, question.status))}</span></p>")
        if question.message:
            parts.append(f'<p class="message">{escape(question.message)}</p>')
        if question.status != "passed" and question.hint:
            parts.append(f'<p class="hint"><b>Hint:</b> {escape(question.hint)}</p>')
        if question.revealed:
            parts.append(f'<p class="message"><b>Expected:</b> {escape(question.revealed)}</p>')
        if question.picture is not None:
            png = base64.b64encode(draw(question.picture)).decode("ascii")
            parts.append(f'<p><img class="locus" alt="your locus (red dots) over the true '
                         f'locus (blue lines)" src="data:image/png;base64,{png}"></p>')
        parts.append("</section>")
    parts.append("</body></html>")
    return "\n".join(parts)


def gradebook_table(results: Sequence[SubmissionResult], question_ids: Sequence[str]) -> str:
    """The gradebook as a plain-text table (for a terminal).

    Examples
    --------
    >>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
    >>> q = QuestionResult("q1", 1.0, 2.0, "partial", "", "")
    >>> print(gradebook_table([SubmissionResult("al", "al.ipynb", "tampered", "", (q,), (), 1.0, 2.0)], ["q1"]))
    name  total  status    q1
    ----  -----  --------  -----------
    al    1/2    tampered  1 (partial)
    """
    header = ["name", "total", "status", *question_ids]
    rows = [header]
    for result in results:
        by_id = {q.question_id: q for q in result.questions}
        row = [result.name, f"{_number(result.total)}/{_number(result.max_points)}",
               result.status]
        for question_id in question_ids:
            question = by_id.get(question_id)
            row.append(result.status if question is None
                       else f"{_number(question.points)} ({question.status})")
        rows.append(row)
    widths = [max(len(row[i]) for row in rows) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip()
             for row in rows]
    lines.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(lines)


def summary_line(results: Sequence[SubmissionResult], *, reused: int = 0) -> str:
    """One line: how many submissions, the mean score, how many have full marks, how many are
    marked tampered (graded as usual) or malformed, and how many of them were taken over
    unchanged from an earlier run of the batch.

    Examples
    --------
    >>> from rootlocus_grader.report.records import SubmissionResult
    >>> summary_line([])
    'graded 0 submissions'
    >>> summary_line([SubmissionResult("x", "x.ipynb", "malformed", "not JSON", (), (), 0.1, 2.0)],
    ...              reused=1)
    'graded 1 submission: mean 0/2, 0 with full marks, 1 malformed; 1 reused from an earlier run'
    """
    if not results:
        return "graded 0 submissions"
    tampered = sum(1 for r in results if r.status == "tampered")
    malformed = sum(1 for r in results if r.status == "malformed")
    possible = results[0].max_points
    mean = sum(r.total for r in results) / len(results)
    full = sum(1 for r in results if r.status != "malformed" and r.total >= r.max_points > 0)
    line = (f"graded {len(results)} submission{'s' if len(results) != 1 else ''}: "
            f"mean {_number(mean)}/{_number(possible)}, {full} with full marks")
    if tampered:
        line += f", {tampered} marked tampered"
    if malformed:
        line += f", {malformed} malformed"
    if reused:
        line += f"; {reused} reused from an earlier run"
    held = sorted({r.limits for r in results if r.limits})
    if held:
        line += f"; limits: {' | '.join(held)}"
    return line


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same directory and ``os.replace``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(payload)
        os.replace(temporary, path)
    except OSError as error:
        Path(temporary).unlink(missing_ok=True)
        if error.filename is None:      # a failed write names no file: name the target
            raise OSError(error.errno, error.strerror, str(path)) from error
        raise
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


REPORT_DIRS = ("results", "feedback", "gradescope", "executed")

FIGURES_NOTE = ("**Graded run: figures are not drawn.** Nothing is graded from a picture (a "
                "locus figure is graded from the data it plots), so the grader's kernel drew no "
                "image, and each figure shows below as its text, such as `<Figure size 640x480 "
                "with 1 Axes>`. Run the notebook in JupyterLab to see them.")
"""The note heading an executed notebook whose figures were not drawn."""


def executed_notebook(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """The executed notebook as written to ``executed/``: headed by :data:`FIGURES_NOTE`
    when the grader's kernel did not draw its figures (the input is not changed; the result
    shares its cells).

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> run = new_notebook(cells=[new_code_cell("1")],
    ...                    metadata={"rootlocus_grader": {"figures_drawn": False}})
    >>> [cell.cell_type for cell in executed_notebook(run).cells], len(run.cells)
    (['markdown', 'code'], 1)
    >>> run.metadata["rootlocus_grader"]["figures_drawn"] = True
    >>> len(executed_notebook(run).cells)
    1
    """
    import copy

    from rootlocus_grader.keys import FIGURES_DRAWN, GRADER_KEY

    section = notebook.metadata.get(GRADER_KEY)
    if not (isinstance(section, dict) and section.get(FIGURES_DRAWN) is False):
        return notebook
    out = copy.copy(notebook)
    out["cells"] = [nbformat.v4.new_markdown_cell(FIGURES_NOTE), *notebook.cells]
    return out


def write_submission_reports(out_dir: Path, result: SubmissionResult, *, title: str,
                             key: str = "") -> None:
    """Write the ``executed/``, ``feedback/``, ``gradescope/`` and ``results/`` files of one
    submission, each atomically and ``results/<name>.json`` last, so that its presence means
    the whole set was written (``key`` goes into it, see :func:`results_json`)."""
    if result.executed is not None:
        write_atomic(out_dir / "executed" / f"{result.name}.ipynb",
                     nbformat.writes(executed_notebook(result.executed)))
    write_atomic(out_dir / "feedback" / f"{result.name}.html", feedback_html(result, title=title))
    write_atomic(out_dir / "gradescope" / f"{result.name}.json",
                 json.dumps(gradescope_json(result), indent=2) + "\n")
    write_atomic(out_dir / "results" / f"{result.name}.json",
                 json.dumps(results_json(result, key=key), indent=2) + "\n")


def write_gradebook(out_dir: Path, results: Sequence[SubmissionResult],
                    question_ids: Sequence[str]) -> None:
    """Write ``grades.csv``."""
    write_atomic(out_dir / "grades.csv", gradebook_csv(results, question_ids))
