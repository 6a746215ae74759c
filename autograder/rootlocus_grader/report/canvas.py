"""A gradebook Canvas can import (Grades → Import): one assignment column, one row per student.

Canvas reads a CSV whose first columns are ``Student`` (the name, "Last, First" as Canvas
exports it, though Canvas matches on the ids), ``ID`` (the Canvas user id), ``SIS User ID``,
``SIS Login ID`` and ``Section``, followed by one column per assignment, headed by the
assignment's name (with its Canvas id in parentheses, ``Lesson 2 (1234)``, to update an existing
assignment; a new name creates one). A second line starting ``Points Possible`` gives each
assignment's maximum. Canvas needs one of ``ID``, ``SIS User ID`` or ``SIS Login ID`` per row.

Examples
--------
>>> from rootlocus_grader.report.gradebook import Row
>>> from rootlocus_grader.report.records import SubmissionResult
>>> from rootlocus_grader.run.roster import Student
>>> r = SubmissionResult("s1", "x.ipynb", "graded", "", (), (), 0.0, 10.0, student_id="s1",
...                      student_name="Ada Byron")
>>> roster = {"s1": Student("s1", "Ada Byron", "ada@uni.edu", "A1", "777")}
>>> print(canvas_csv([Row(r)], roster, assignment="Lesson 2", max_points=10.0).strip())
Student,ID,SIS User ID,SIS Login ID,Section,Lesson 2
Points Possible,,,,,10
Ada Byron,777,s1,ada@uni.edu,A1,0
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from typing import Any

from rootlocus_grader.report.gradebook import Row, number

HEADER = ("Student", "ID", "SIS User ID", "SIS Login ID", "Section")


def canvas_csv(rows: Sequence[Row], roster: Mapping[str, Any], *, assignment: str,
               max_points: float) -> str:
    """The Canvas import file of ``rows``.

    Parameters
    ----------
    rows
        The gradebook rows (overrides and late penalty applied).
    roster
        Student id -> :class:`~rootlocus_grader.run.roster.Student`; a student not on it is
        exported with the SIS User ID alone.
    assignment
        The assignment column's heading.
    max_points
        The assignment's points possible.
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([*HEADER, assignment])
    writer.writerow(["Points Possible", "", "", "", "", number(max_points)])
    for row in rows:
        result = row.result
        student = roster.get(result.student_id)
        if student is not None:
            fields = [student.name, student.canvas_id, student.student_id, student.email,
                      student.section]
        else:
            fields = [result.student_name, "", result.student_id, "", ""]
        writer.writerow([*fields, number(row.total)])
    return buffer.getvalue()
