"""The grader's result model: plain frozen data, computed by the pipeline, rendered by :mod:`rootlocus_grader.report`.

Examples
--------
>>> q = QuestionResult("q1", points=1.0, max_points=2.0, status="partial",
...                    message="zeta: off by 12 %", hint="")
>>> r = SubmissionResult(name="alice", source="alice.ipynb", status="graded", message="",
...                      questions=(q,), notes=(), seconds=2.5, max_points=2.0)
>>> r.total, r.max_points
(1.0, 2.0)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

QuestionStatus = Literal["passed", "partial", "failed", "missing", "error", "timeout",
                         "kernel_died", "tampered"]
QUESTION_STATUSES: tuple[str, ...] = ("passed", "partial", "failed", "missing", "error",
                                      "timeout", "kernel_died", "tampered")
SubmissionStatus = Literal["graded", "tampered", "malformed"]
SUBMISSION_STATUSES: tuple[str, ...] = ("graded", "tampered", "malformed")
"""``graded``: run and judged. ``tampered``: run and judged just the same (points kept), but the
notebook was altered where students may not alter it; the message says how. ``malformed``: not
a readable notebook, nothing run."""


@dataclass(frozen=True)
class Curve:
    """One polyline of a locus picture, in the complex plane (real parts ``x``, imaginary ``y``)."""

    x: tuple[float, ...]
    y: tuple[float, ...]


@dataclass(frozen=True)
class LocusPicture:
    """What the feedback plot of a locus question shows: the true locus and the student's."""

    reference: tuple[Curve, ...]
    student: tuple[Curve, ...]


@dataclass(frozen=True)
class QuestionResult:
    """The grade of one question of one submission.

    Attributes
    ----------
    question_id
        The question's id from the check spec.
    points, max_points
        Points earned and available.
    status
        One of :data:`QUESTION_STATUSES`.
    message
        What the grader found, for the student.
    hint
        The check spec's public hint.
    revealed
        The expected answer as text, when the spec allows showing it; else empty.
    picture
        For locus questions, the curves of the feedback plot.
    """

    question_id: str
    points: float
    max_points: float
    status: QuestionStatus
    message: str
    hint: str
    revealed: str = ""
    picture: LocusPicture | None = None


@dataclass(frozen=True)
class SubmissionResult:
    """The grade of one submission.

    Attributes
    ----------
    name
        The submission's name in the reports: its student id, escaped for file names
        (:func:`rootlocus_grader.report.files.file_name`).
    source
        The path it was read from.
    status
        One of :data:`SUBMISSION_STATUSES`: ``graded``; ``tampered`` when it was graded as
        usual but the notebook was altered where students may not alter it; ``malformed`` when
        the file could not be read as a notebook.
    message
        For malformed submissions, what is wrong with the file; for tampered ones, what was
        altered, what the grader ran instead and what to do next time; else empty.
    questions
        One result per question (empty for malformed submissions).
    notes
        Things the student should know that cost no points (restored locked cells ...).
    seconds
        Wall-clock time spent on it.
    max_points
        Points available in the lesson.
    executed
        The executed notebook (outputs capped), or ``None``.
    attempts
        How many kernels ran it: 2 when the first kernel died and it was run once more.
    student_id
        The student's id (from the roster, or the identity the submission's layout gives:
        its folder, its LMS user id, or its file name); the gradebook's key.
    student_name
        The student's name from the roster (or the LMS file name), or ``""``.
    submitted
        When it was handed in (ISO 8601, UTC; the file's modification time), or ``""``.
    marked_late
        The LMS marked it late (Canvas's ``_LATE_`` in the file name).
    report_errors
        What went wrong while writing this submission's reports (a figure that could not be
        drawn, a page that could not be rendered): for the instructor, costing no points.
    limits
        The caps that held while it ran and what enforced them ("" when it did not run).
    airplane
        The label of the student's airplane in a lesson with variants, for the instructor's
        gradebook (``""`` for other lessons; never shown to the student).
    """

    name: str
    source: str
    status: SubmissionStatus
    message: str
    questions: tuple[QuestionResult, ...]
    notes: tuple[str, ...]
    seconds: float
    max_points: float
    executed: Any = field(default=None, compare=False, repr=False)
    attempts: int = 1
    student_id: str = ""
    student_name: str = ""
    submitted: str = ""
    marked_late: bool = False
    report_errors: tuple[str, ...] = ()
    limits: str = ""
    airplane: str = ""

    @property
    def total(self) -> float:
        """Points earned."""
        return float(sum(q.points for q in self.questions))
