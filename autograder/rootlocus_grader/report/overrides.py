"""Instructors' overrides: points set by hand for one question of one student, with a comment.

They live in ``OUT/overrides.csv`` (columns ``student_id, question, points, comment, set``),
written only by ``rootlocus-grader override``; grading again never rewrites that file, and every
output (gradebook, feedback page, Gradescope file, Canvas export) applies them. One override per
student and question: a new one replaces the old.

Examples
--------
>>> first = Override("s1", "q2", 1.5, "right idea, sign slip", "2026-01-05T10:00:00+00:00")
>>> later = Override("s1", "q2", 2.0, "on reflection: full marks", "2026-01-06T10:00:00+00:00")
>>> [o.points for o in with_override((first,), later)]
[2.0]
>>> parse_overrides(overrides_csv((first,))) == (first,)
True
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass

from rootlocus_grader.errors import OverrideError

OVERRIDES_FILE = "overrides.csv"
COLUMNS = ("student_id", "question", "points", "comment", "set")


@dataclass(frozen=True)
class Override:
    """Points set by an instructor for one question of one student.

    Attributes
    ----------
    student_id
        The student.
    question
        The question id.
    points
        The points given instead of the grader's.
    comment
        Why, for the student.
    set
        When it was set (ISO 8601).
    """

    student_id: str
    question: str
    points: float
    comment: str
    set: str


def with_override(overrides: Sequence[Override], new: Override) -> tuple[Override, ...]:
    """``overrides`` with ``new`` in place of any override of the same student and question."""
    kept = [o for o in overrides if (o.student_id, o.question) != (new.student_id, new.question)]
    return (*kept, new)


def overrides_csv(overrides: Sequence[Override]) -> str:
    """The text of ``overrides.csv``."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for o in overrides:
        writer.writerow([o.student_id, o.question, repr(o.points), o.comment, o.set])
    return buffer.getvalue()


def parse_overrides(text: str, *, where: str = OVERRIDES_FILE) -> tuple[Override, ...]:
    """Read the text of ``overrides.csv``.

    Raises
    ------
    OverrideError
        When a line is not an override (the message names the line).

    Examples
    --------
    >>> parse_overrides("student_id,question,points,comment,set\\ns1,q1,lots,,x\\n")
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.OverrideError: overrides.csv line 2: points 'lots' is not a number; fix the line or set the override again with rootlocus-grader override
    """
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None:
        return ()
    if tuple(header) != COLUMNS:
        raise OverrideError(f"{where} does not start with the header {','.join(COLUMNS)}; it "
                            "was not written by rootlocus-grader override: fix or remove it")
    found = []
    for line, row in enumerate(reader, start=2):
        if not row:
            continue
        if len(row) != len(COLUMNS):
            raise OverrideError(f"{where} line {line}: {len(row)} fields instead of "
                                f"{len(COLUMNS)}; fix the line or set the override again with "
                                "rootlocus-grader override")
        student_id, question, points, comment, when = row
        try:
            value = float(points)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise OverrideError(f"{where} line {line}: points {points!r} is not a number; fix "
                                "the line or set the override again with rootlocus-grader "
                                "override")
        found.append(Override(student_id, question, value, comment, when))
    return tuple(found)


def for_student(overrides: Sequence[Override], student_id: str) -> dict[str, Override]:
    """Question id -> the override of that question for ``student_id``.

    Examples
    --------
    >>> o = Override("s1", "q2", 1.0, "", "")
    >>> for_student((o,), "s1"), for_student((o,), "s2")
    ({'q2': Override(student_id='s1', question='q2', points=1.0, comment='', set='')}, {})
    """
    return {o.question: o for o in overrides if o.student_id == student_id}
