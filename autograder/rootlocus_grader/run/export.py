"""Out of the output directory: feedback to hand back per student, and a Canvas gradebook.

``OUT/handback/<student>/`` holds, per student of the gradebook, the feedback page
(``feedback.html``) and the executed notebook (``<lesson>.ipynb``) scrubbed of active content
(:mod:`rootlocus_grader.report.scrub`): a folder per student, named from the student id, ready
to be copied to their home, attached in the LMS or served. The Canvas file
(:mod:`rootlocus_grader.report.canvas`) takes each student's total after overrides and the late
penalty.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import nbformat

from rootlocus_grader.report.canvas import canvas_csv
from rootlocus_grader.report.files import write_atomic
from rootlocus_grader.report.gradebook import Row
from rootlocus_grader.report.outputs import log_problem
from rootlocus_grader.report.scrub import scrub_notebook
from rootlocus_grader.run.outdir import GradebookState, kept_roster

HANDBACK_DIR = "handback"


def write_handback(out_dir: Path, rows: Sequence[Row], state: GradebookState) -> int:
    """Write ``OUT/handback/<name>/`` for every row; return how many folders were written.

    A notebook that cannot be read back is left out of its folder (and logged); the feedback
    page is always there.
    """
    for row in rows:
        name = row.result.name
        folder = out_dir / HANDBACK_DIR / name
        write_atomic(folder / "feedback.html",
                     (out_dir / "feedback" / f"{name}.html").read_bytes())
        executed = out_dir / "executed" / f"{name}.ipynb"
        if not executed.is_file():
            continue
        try:
            notebook = nbformat.reads(executed.read_text(encoding="utf-8"), as_version=4)
            text = nbformat.writes(scrub_notebook(notebook))
        except Exception as error:  # noqa: BLE001 - one notebook must not stop the hand-back
            log_problem(out_dir, f"{name}: the executed notebook could not be handed back "
                                 f"({type(error).__name__}: {error})")
            continue
        write_atomic(folder / f"{state.lesson}.ipynb", text)
    return len(rows)


def write_canvas(out_dir: Path, rows: Sequence[Row], state: GradebookState, target: Path, *,
                 assignment: str | None = None) -> None:
    """Write the Canvas import file of the gradebook to ``target``; the assignment column is
    headed ``assignment`` (default: the lesson's title)."""
    roster = kept_roster(out_dir)
    students = {s.student_id: s for s in roster.students} if roster is not None else {}
    write_atomic(target, canvas_csv(rows, students, assignment=assignment or state.title,
                                    max_points=state.max_points))
