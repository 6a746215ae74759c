"""Put one submission's reports on disk, so that no failure of ours loses its row.

Per submission, in this order: its locus figures (``figures/<name>/<question>.png``), its
executed notebook scrubbed of active content (``executed/<name>.ipynb``), its feedback page
(``feedback/<name>.html``), its Gradescope file (``gradescope/<name>.json``), and last its
results file (``results/<name>.json``), whose presence marks the submission done.

Drawing and rendering work on student-derived data, so they may fail in ways we did not
foresee. Any such exception (anything but an ``OSError``, which is the disk's and stops the
batch) is caught: the part is left out (or a plain page written instead of the feedback page),
the failure goes into the result's ``report_errors`` and into ``grader.log`` for the
instructor, and the results file is written all the same, so a rerun reuses it and never meets
the failure again.

The feedback page and the Gradescope file are rendered from the results file and the figures
(:func:`render_pages`), so they can be rendered again at any time: after an override, or with
a late policy.
"""

from __future__ import annotations

import datetime as dt
import json
import traceback
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import nbformat

from rootlocus_grader.report.files import file_name, write_atomic
from rootlocus_grader.report.feedback import fallback_html, feedback_html
from rootlocus_grader.report.gradebook import Row, gradebook_rows
from rootlocus_grader.report.gradescope import gradescope_json
from rootlocus_grader.report.late import LatePolicy
from rootlocus_grader.report.overrides import Override
from rootlocus_grader.report.records import SubmissionResult
from rootlocus_grader.report.resultfile import result_from_json, result_text
from rootlocus_grader.report.scrub import executed_notebook

REPORT_DIRS = ("results", "feedback", "gradescope", "executed", "figures")
LOG_FILE = "grader.log"


def log_problem(out_dir: Path, text: str) -> None:
    """Append a time-stamped line (and any traceback under it) to ``OUT/grader.log``."""
    stamp = dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")
    with (out_dir / LOG_FILE).open("a", encoding="utf-8") as log:
        log.write(f"{stamp} {text}\n")


def _failure(out_dir: Path, name: str, what: str, error: Exception) -> str:
    note = f"{what} could not be produced ({type(error).__name__}: {error})"
    detail = "".join(traceback.format_exception(error)).rstrip().replace("\n", "\n    ")
    log_problem(out_dir, f"{name}: {note}; please report it\n    {detail}")
    return note


def figure_path(out_dir: Path, name: str, question_id: str) -> Path:
    """Where the feedback figure of one question of one submission is kept."""
    return out_dir / "figures" / name / f"{file_name(question_id)}.png"


def read_figures(out_dir: Path, result: SubmissionResult) -> dict[str, bytes]:
    """Question id -> PNG bytes of the figures kept for ``result``."""
    found = {}
    for question in result.questions:
        path = figure_path(out_dir, result.name, question.question_id)
        if path.is_file():
            found[question.question_id] = path.read_bytes()
    return found


def render_pages(out_dir: Path, row: Row, *, title: str) -> tuple[str, ...]:
    """Write the feedback page and the Gradescope file of ``row`` (only where they changed);
    return what could not be rendered (a plain page stands in for a feedback page)."""
    result = row.result
    problems = []
    try:
        page = feedback_html(row, title=title, figures=read_figures(out_dir, result))
    except Exception as error:  # noqa: BLE001 - a page of ours failing must not lose the row
        problems.append(_failure(out_dir, result.name, "the feedback page", error))
        page = fallback_html(row, title=title)
    write_atomic(out_dir / "feedback" / f"{result.name}.html", page)
    try:
        text = json.dumps(gradescope_json(row), indent=2, ensure_ascii=False) + "\n"
    except Exception as error:  # noqa: BLE001
        problems.append(_failure(out_dir, result.name, "the Gradescope file", error))
    else:
        write_atomic(out_dir / "gradescope" / f"{result.name}.json", text)
    return tuple(problems)


def write_submission_reports(out_dir: Path, result: SubmissionResult, *, title: str,
                             key: str = "", overrides: Sequence[Override] = (),
                             policy: LatePolicy | None = None,
                             draw: Callable[[Any], bytes] | None = None) -> SubmissionResult:
    """Write every report of one submission, the results file last (see the module's
    description); return the result as written (with its ``report_errors``).

    Raises
    ------
    OSError
        When a file cannot be written (the disk's fault: the batch stops, resumable).
    """
    if draw is None:
        from rootlocus_grader.report.figures import locus_png as draw
    name = result.name
    problems: list[str] = []
    for question in result.questions:
        if question.picture is None:
            continue
        try:
            png = draw(question.picture)
        except Exception as error:  # noqa: BLE001
            problems.append(_failure(out_dir, name, f"the figure of {question.question_id}",
                                     error))
            continue
        write_atomic(figure_path(out_dir, name, question.question_id), png)
    if result.executed is not None:
        try:
            text = nbformat.writes(executed_notebook(result.executed))
        except Exception as error:  # noqa: BLE001
            problems.append(_failure(out_dir, name, "the executed notebook", error))
        else:
            write_atomic(out_dir / "executed" / f"{name}.ipynb", text)
    stored = result_from_json(json.loads(result_text(result)))
    (row,) = gradebook_rows([stored], overrides, policy)
    problems.extend(render_pages(out_dir, row, title=title))
    written = replace(result, report_errors=(*result.report_errors, *problems))
    write_atomic(out_dir / "results" / f"{name}.json", result_text(written, key=key))
    return written


def read_results(out_dir: Path) -> tuple[tuple[SubmissionResult, ...], tuple[str, ...]]:
    """Every result kept in ``OUT/results``, by name; and the files that could not be read."""
    found, unreadable = [], []
    directory = out_dir / "results"
    paths = sorted(directory.glob("*.json")) if directory.is_dir() else []
    for path in paths:
        try:
            found.append(result_from_json(json.loads(path.read_text(encoding="utf-8"))))
        except (OSError, ValueError) as error:
            unreadable.append(f"{path.name}: {error}")
    return tuple(found), tuple(unreadable)
