"""The gradebook: one row per student, with the instructor's overrides and the late policy applied.

A :class:`Row` is what every rendering shows for one student (``grades.csv``, the terminal
table, the feedback page, the Gradescope file, the Canvas export), so they can never disagree:
the grader's points per question, replaced where an instructor set an override, summed, then
reduced by the late penalty.

Examples
--------
>>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
>>> q = QuestionResult("q1", 2.0, 2.0, "passed", "all answers are right", "")
>>> r = SubmissionResult("s1", "bob.ipynb", "graded", "", (q,), (), 1.0, 2.0, student_id="s1",
...                      student_name="Bob")
>>> print(gradebook_csv([Row(r)], ["q1"]).strip())
student_id,name,source,status,points,max,late_days,late_penalty_percent,total,q1_points,q1_status,overrides,report_errors,message
s1,Bob,bob.ipynb,graded,2,2,0,0,2,2,passed,,,
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from rootlocus_grader.report.late import LatePolicy, Lateness, lateness
from rootlocus_grader.report.overrides import Override, for_student
from rootlocus_grader.report.records import QuestionResult, SubmissionResult


def number(value: float) -> str:
    """Points as text: integers without a decimal point, others with up to 3 decimals.

    Examples
    --------
    >>> number(2.0), number(1.3333333)
    ('2', '1.333')
    """
    rounded = round(value, 3)
    return str(int(rounded)) if rounded == int(rounded) else f"{rounded:g}"


@dataclass(frozen=True)
class Row:
    """One student's line of the gradebook.

    Attributes
    ----------
    result
        The grader's result.
    overrides
        Question id -> the instructor's override for it.
    late
        How late the submission was, or ``None``.
    """

    result: SubmissionResult
    overrides: Mapping[str, Override] = field(default_factory=dict)
    late: Lateness | None = None

    def points_of(self, question: QuestionResult) -> float:
        """The question's points, overridden where the instructor set them."""
        override = self.overrides.get(question.question_id)
        return override.points if override is not None else question.points

    @property
    def points(self) -> float:
        """Points before the late penalty."""
        return float(sum(self.points_of(q) for q in self.result.questions))

    @property
    def total(self) -> float:
        """Points after the late penalty: what goes to the LMS.

        Examples
        --------
        >>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
        >>> q = QuestionResult("q1", 1.0, 4.0, "partial", "", "")
        >>> r = SubmissionResult("s", "s.ipynb", "graded", "", (q,), (), 1.0, 4.0)
        >>> row = Row(r, {"q1": Override("s", "q1", 4.0, "fine", "")}, Lateness(1, 25.0, ""))
        >>> row.points, row.total
        (4.0, 3.0)
        """
        penalty = self.late.percent if self.late is not None else 0.0
        return self.points * (1.0 - penalty / 100.0)

    def override_text(self) -> str:
        """The overrides as one line of text (for the gradebook and the summary)."""
        by_id = {q.question_id: q for q in self.result.questions}
        parts = []
        for question_id, o in self.overrides.items():
            was = by_id.get(question_id)
            before = number(was.points) if was is not None else "?"
            parts.append(f"{question_id}: {number(o.points)} (grader {before})"
                         + (f" {o.comment}" if o.comment else ""))
        return "; ".join(parts)


def gradebook_rows(results: Sequence[SubmissionResult], overrides: Sequence[Override] = (),
                   policy: LatePolicy | None = None) -> tuple[Row, ...]:
    """One row per result, with its student's overrides and lateness."""
    return tuple(Row(result, for_student(overrides, result.student_id),
                     lateness(result.submitted, result.marked_late, policy))
                 for result in results)


def gradebook_csv(rows: Sequence[Row], question_ids: Sequence[str]) -> str:
    """``grades.csv``: per student its id, name, source file, status, points, late penalty,
    total, per question points and status, overrides, report errors and message; for a
    lesson with an airplane per student, the label of each student's airplane after the name.

    Examples
    --------
    >>> from rootlocus_grader.report.records import SubmissionResult
    >>> r = SubmissionResult("s1", "s1.ipynb", "graded", "", (), (), 1.0, 2.0, student_id="s1",
    ...                      student_name="Bob", airplane="A-961fae4c")
    >>> print(gradebook_csv([Row(r)], []).splitlines()[1])
    s1,Bob,A-961fae4c,s1.ipynb,graded,0,2,0,0,0,,,
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    airplanes = any(row.result.airplane for row in rows)
    header = ["student_id", "name", *(["airplane"] if airplanes else []), "source", "status",
              "points", "max", "late_days", "late_penalty_percent", "total"]
    for question_id in question_ids:
        header += [f"{question_id}_points", f"{question_id}_status"]
    writer.writerow([*header, "overrides", "report_errors", "message"])
    for row in rows:
        result = row.result
        by_id = {q.question_id: q for q in result.questions}
        late = row.late
        line = [result.student_id, result.student_name,
                *([result.airplane] if airplanes else []), result.source, result.status,
                number(row.points), number(result.max_points),
                str(late.days if late else 0), number(late.percent if late else 0.0),
                number(row.total)]
        for question_id in question_ids:
            question = by_id.get(question_id)
            if question is None:
                line += ["0", result.status]
            else:
                line += [number(row.points_of(question)), question.status]
        writer.writerow([*line, row.override_text(), " | ".join(result.report_errors),
                         result.message])
    return buffer.getvalue()


def gradebook_table(rows: Sequence[Row], question_ids: Sequence[str]) -> str:
    """The gradebook as a plain-text table (for a terminal).

    Examples
    --------
    >>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
    >>> q = QuestionResult("q1", 1.0, 2.0, "partial", "", "")
    >>> print(gradebook_table([Row(SubmissionResult("al", "al.ipynb", "tampered", "", (q,), (),
    ...                                             1.0, 2.0, student_id="al"))], ["q1"]))
    student  total  status    q1
    -------  -----  --------  -----------
    al       1/2    tampered  1 (partial)
    """
    header = ["student", "total", "status", *question_ids]
    lines = [header]
    for row in rows:
        result = row.result
        by_id = {q.question_id: q for q in result.questions}
        line = [result.student_id or result.name,
                f"{number(row.total)}/{number(result.max_points)}", result.status]
        for question_id in question_ids:
            question = by_id.get(question_id)
            if question is None:
                line.append(result.status)
            else:
                mark = "*" if question_id in row.overrides else ""
                line.append(f"{number(row.points_of(question))}{mark} ({question.status})")
        lines.append(line)
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    text = ["  ".join(cell.ljust(width) for cell, width in zip(line, widths)).rstrip()
            for line in lines]
    text.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(text)


def summary_line(rows: Sequence[Row], *, reused: int = 0) -> str:
    """One line: how many students, the mean total, how many have full marks, how many are
    marked tampered (graded as usual) or malformed, late or overridden, and how many were taken
    over unchanged from an earlier run.

    Examples
    --------
    >>> summary_line([])
    'gradebook: 0 students'
    >>> from rootlocus_grader.report.records import SubmissionResult
    >>> summary_line([Row(SubmissionResult("x", "x.ipynb", "malformed", "not JSON", (), (), 0.1,
    ...                                    2.0))], reused=1)
    'gradebook: 1 student, mean 0/2, 0 with full marks, 1 malformed; 1 reused from an earlier run'
    """
    if not rows:
        return "gradebook: 0 students"
    results = [row.result for row in rows]
    tampered = sum(1 for r in results if r.status == "tampered")
    malformed = sum(1 for r in results if r.status == "malformed")
    late = sum(1 for row in rows if row.late is not None)
    overridden = sum(1 for row in rows if row.overrides)
    possible = results[0].max_points
    mean = sum(row.total for row in rows) / len(rows)
    full = sum(1 for row in rows
               if row.result.status != "malformed" and row.total >= row.result.max_points > 0)
    line = (f"gradebook: {len(rows)} student{'s' if len(rows) != 1 else ''}, "
            f"mean {number(mean)}/{number(possible)}, {full} with full marks")
    for count, word in ((tampered, "marked tampered"), (malformed, "malformed"),
                        (late, "late"), (overridden, "with overrides")):
        if count:
            line += f", {count} {word}"
    if reused:
        line += f"; {reused} reused from an earlier run"
    held = sorted({r.limits for r in results if r.limits})
    if held:
        line += f"; limits: {' | '.join(held)}"
    return line
