"""Decide, for every file found, whose submission it is and whether it is graded; account for all.

Each notebook's claim (:mod:`rootlocus_grader.run.layouts`) is matched against the roster when
there is one (a claim the roster does not know is skipped as *not on the roster*, never given to
someone else); without a roster the claim is the student id. A student with several notebooks
has one graded: among those named like the lesson's notebook if any (so a JupyterHub home with
every lesson in it is graded on the right one), the newest (the LMS's submission id, then the
file time); the others are skipped as duplicates, naming the one graded. A student's report
name is :func:`~rootlocus_grader.report.files.file_name` of the student id, so two students can
never share one, and grading again puts a student's new result over their old one.

``OUT/manifest.csv`` lists every file with what became of it: ``graded``, ``tampered`` or
``malformed`` (from its result) or ``skipped`` with the reason.

Examples
--------
>>> from pathlib import Path
>>> from rootlocus_grader.run.layouts import Found, claim_of
>>> found = [Found(Path("d/gina/old.ipynb"), claim=claim_of(("gina", "old.ipynb")), mtime=1.0),
...          Found(Path("d/gina/new.ipynb"), claim=claim_of(("gina", "new.ipynb")), mtime=2.0),
...          Found(Path("d/notes.txt"), "not a notebook")]
>>> [(e.status, e.student_id, e.reason) for e in assign(found, None, "lesson.ipynb")]
[('skipped', 'gina', 'duplicate of a newer submission by the same student (d/gina/new.ipynb)'), ('to grade', 'gina', ''), ('skipped', '', 'not a notebook')]
"""

from __future__ import annotations

import csv
import io
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from rootlocus_grader.report.files import file_name
from rootlocus_grader.run.layouts import Found
from rootlocus_grader.run.roster import Roster

TO_GRADE = "to grade"
SKIPPED = "skipped"


@dataclass(frozen=True)
class Entry:
    """What became of one file found.

    Attributes
    ----------
    found
        The file.
    status
        ``to grade`` or ``skipped`` (after grading, the manifest shows the result's status).
    reason
        Why it is skipped, or ``""``.
    student_id, student_name
        Whose it is (``""`` when unknown).
    name
        The report name (``""`` when skipped).
    """

    found: Found
    status: str
    reason: str
    student_id: str = ""
    student_name: str = ""
    name: str = ""


def _order(found: Found) -> tuple[int, float, str]:
    assert found.claim is not None
    return found.claim.submission_id, found.mtime, str(found.path)


def assign(found: Sequence[Found], roster: Roster | None, lesson_file: str) -> tuple[Entry, ...]:
    """One entry per file found, in the same order (see the module's description).

    Parameters
    ----------
    found
        The files.
    roster
        The class roster, or ``None`` (then a notebook's claim is its student id).
    lesson_file
        The lesson notebook's file name (``02_evans_rules.ipynb``).
    """
    entries: dict[int, Entry] = {}
    groups: dict[str, list[int]] = {}
    names: dict[str, str] = {}
    for index, item in enumerate(found):
        if item.skipped or item.claim is None:
            entries[index] = Entry(item, SKIPPED, item.skipped or "not a notebook")
            continue
        claim = item.claim
        if roster is not None:
            student = roster.find(claim.claim, canvas_user=claim.layout == "canvas")
            if student is None:
                entries[index] = Entry(item, SKIPPED, f"not on the roster (the {claim.layout} "
                                                      f"layout names {claim.claim!r})")
                continue
            student_id, names[student.student_id] = student.student_id, student.name
        else:
            student_id = claim.claim
            names.setdefault(student_id, claim.lms_name)
        groups.setdefault(student_id, []).append(index)
    for student_id, indices in groups.items():
        named = [i for i in indices
                 if found[i].claim.file == lesson_file]  # type: ignore[union-attr]
        candidates = named or indices
        chosen = max(candidates, key=lambda i: _order(found[i]))
        for i in indices:
            if i == chosen:
                entries[i] = Entry(found[i], TO_GRADE, "", student_id, names[student_id],
                                   file_name(student_id))
            elif i in candidates:
                entries[i] = Entry(found[i], SKIPPED, "duplicate of a newer submission by the "
                                   f"same student ({found[chosen].path})", student_id,
                                   names[student_id])
            else:
                entries[i] = Entry(found[i], SKIPPED, f"another notebook of the same student "
                                   f"(the lesson's is {lesson_file}: {found[chosen].path})",
                                   student_id, names[student_id])
    return tuple(entries[i] for i in range(len(found)))


def category(reason: str) -> str:
    """The kind of a skip reason, for counting (its words before any parenthesis).

    Examples
    --------
    >>> category("unreadable (Permission denied)")
    'unreadable'
    """
    return reason.split(" (", 1)[0]


def manifest_csv(entries: Sequence[Entry], statuses: Mapping[str, str]) -> str:
    """``manifest.csv``: per file its path, status, reason, student id, name and report name.

    Parameters
    ----------
    entries
        The entries of :func:`assign`.
    statuses
        Report name -> the status of its result (``graded``, ``tampered``, ``malformed``).
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["path", "status", "reason", "student_id", "name", "report"])
    for entry in entries:
        status = statuses.get(entry.name, entry.status) if entry.status == TO_GRADE \
            else entry.status
        writer.writerow([str(entry.found.path), status, entry.reason, entry.student_id,
                         entry.student_name, entry.name])
    return buffer.getvalue()


def files_line(entries: Sequence[Entry], statuses: Mapping[str, str]) -> str:
    """One line accounting for every file: how many graded, tampered, malformed, skipped (by
    reason).

    Examples
    --------
    >>> from pathlib import Path
    >>> e = [Entry(Found(Path("a.txt"), "not a notebook"), SKIPPED, "not a notebook"),
    ...      Entry(Found(Path("b.ipynb")), TO_GRADE, "", "b", "", "b")]
    >>> files_line(e, {"b": "malformed"})
    'files: 2 found, 1 malformed, 1 skipped (1 not a notebook)'
    """
    counts: Counter[str] = Counter()
    skipped: Counter[str] = Counter()
    for entry in entries:
        if entry.status == TO_GRADE:
            counts[statuses.get(entry.name, "not graded")] += 1
        else:
            skipped[category(entry.reason)] += 1
    parts = [f"{counts[s]} {s}" for s in ("graded", "tampered", "malformed", "not graded")
             if counts[s]]
    if skipped:
        reasons = ", ".join(f"{n} {why}" for why, n in skipped.most_common())
        parts.append(f"{sum(skipped.values())} skipped ({reasons})")
    return f"files: {len(entries)} found, " + ", ".join(parts)
