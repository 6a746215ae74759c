"""Who submitted to Gradescope, and which of an autograder bundle's airplanes is theirs.

A Gradescope autograder for a lesson with an airplane per student (``[variants]`` in its check
spec) holds every distinct airplane of the class, with its references, and a map from each
roster student to the number of their airplane: :func:`student_rows` builds that map from the
roster and the students' variants (never the course secret itself), :func:`airplane_rows` the
list of airplanes it points into.

Gradescope writes ``/autograder/submission_metadata.json`` for every submission; its ``users``
list has the submitter, or the members of a group, each with ``name``, ``email`` and, when the
course roster has one, ``sid`` (the student id; ``id`` is Gradescope's own user number and is
not used). :func:`read_submitters` reads that list, and :func:`airplane_of` finds each user in
the bundled roster as the grader's roster does (:mod:`rootlocus_grader.run.roster`): the ``sid``
against the student id, then the e-mail address; it refuses a user who is not on the roster and
a group whose members fly different airplanes.

Examples
--------
>>> rows = [{"student_id": "s1", "email": "ann@uni.edu", "airplane": 0},
...         {"student_id": "s2", "email": "bob@uni.edu", "airplane": 1}]
>>> metadata = {"users": [{"name": "Bob B", "email": "BOB@uni.edu", "sid": ""}]}
>>> airplane_of(rows, read_submitters(metadata))
1
>>> airplane_of(rows, read_submitters({"users": [{"name": "Eve", "email": "eve@x.org"}]}))
Traceback (most recent call last):
...
rootlocus_grader.errors.SubmitterError: Eve (e-mail eve@x.org) is not on the class roster this autograder was built with, so it has no airplane for them and this notebook was not graded (0 points for now). Instructor: add the student to the roster, build the autograder again with rootlocus-grader gradescope LESSON --roster ROSTER.csv --secret FILE, upload it and regrade this submission.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from rootlocus.variants import Variant
from rootlocus_grader.errors import SubmitterError
from rootlocus_grader.run.roster import Roster, Student

STUDENTS_FILE = "students.json"
"""The bundle's student -> airplane map, beside the released notebook in ``lesson/``."""

AIRPLANES_FILE = "airplanes.json"
"""The bundle's airplanes: each one's values, released notebook and references."""


@dataclass(frozen=True)
class Submitter:
    """One user of a Gradescope submission, as ``submission_metadata.json`` names them.

    Attributes
    ----------
    name
        The user's name on Gradescope (for messages).
    email
        Their e-mail address on Gradescope (may be empty).
    sid
        Their student id on Gradescope's roster (may be empty).
    """

    name: str
    email: str
    sid: str

    def words(self) -> str:
        """How messages name the user.

        Examples
        --------
        >>> Submitter("Ann A", "ann@uni.edu", "s1").words()
        'Ann A (student id s1, e-mail ann@uni.edu)'
        >>> Submitter("", "", "").words()
        'a user without name, student id or e-mail'
        """
        known = [f"student id {self.sid}" if self.sid else "",
                 f"e-mail {self.email}" if self.email else ""]
        detail = ", ".join(part for part in known if part)
        if not self.name and not detail:
            return "a user without name, student id or e-mail"
        if not detail:
            return self.name
        return f"{self.name} ({detail})" if self.name else detail


def _text(value: Any) -> str:
    return value.strip() if isinstance(value, str) else ""


def read_submitters(metadata: Any) -> tuple[Submitter, ...]:
    """The users of a submission, from Gradescope's parsed ``submission_metadata.json``.

    Raises
    ------
    SubmitterError
        When the metadata is not an object with a non-empty ``users`` list of objects.

    Examples
    --------
    >>> read_submitters({"users": [{"email": "a@b.c", "id": 7, "name": "A", "sid": "s1"}]})
    (Submitter(name='A', email='a@b.c', sid='s1'),)
    >>> read_submitters({"users": []})
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.SubmitterError: Gradescope's submission metadata lists no user, so the autograder cannot tell whose airplane to grade this notebook for (0 points for now). Instructor: regrade the submission; if this happens again, check the assignment's settings on Gradescope.
    """
    users = metadata.get("users") if isinstance(metadata, dict) else None
    if not isinstance(users, list) or not users \
            or not all(isinstance(user, dict) for user in users):
        raise SubmitterError("Gradescope's submission metadata lists no user, so the autograder "
                             "cannot tell whose airplane to grade this notebook for (0 points "
                             "for now). Instructor: regrade the submission; if this happens "
                             "again, check the assignment's settings on Gradescope.")
    return tuple(Submitter(_text(user.get("name")), _text(user.get("email")),
                           _text(user.get("sid"))) for user in users)


def _roster(rows: Sequence[Mapping[str, Any]]) -> tuple[Roster, dict[str, int]]:
    students = tuple(Student(str(row["student_id"]), "", str(row["email"]), "")
                     for row in rows)
    return Roster(students), {str(row["student_id"]): int(row["airplane"]) for row in rows}


def _find(roster: Roster, user: Submitter) -> Student | None:
    by_sid = roster.get(user.sid) if user.sid else None
    if by_sid is not None:
        return by_sid
    return roster.find(user.email) if user.email else None


def airplane_of(rows: Sequence[Mapping[str, Any]], users: Sequence[Submitter]) -> int:
    """The number of the airplane a submission by ``users`` is graded for.

    Parameters
    ----------
    rows
        The bundle's student -> airplane map (:func:`student_rows`).
    users
        The submission's users (:func:`read_submitters`): one, or a group.

    Raises
    ------
    SubmitterError
        When a user is not on the roster, or the members of a group have different airplanes.

    Examples
    --------
    >>> rows = [{"student_id": "s1", "email": "ann@uni.edu", "airplane": 0},
    ...         {"student_id": "s2", "email": "bob@uni.edu", "airplane": 1},
    ...         {"student_id": "s3", "email": "cy@uni.edu", "airplane": 0}]
    >>> airplane_of(rows, [Submitter("Ann", "old@home.org", "s1"), Submitter("Cy", "cy@uni.edu", "")])
    0
    >>> airplane_of(rows, [Submitter("Ann", "ann@uni.edu", ""), Submitter("Bob", "", "s2")])
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.SubmitterError: The members of this group, Ann and Bob, were given different airplanes, and one notebook is graded for one airplane only, so it was not graded (0 points for now). Each member should submit their own notebook on their own. Instructor: remove the group on Gradescope, or regrade each member's own submission.
    """
    roster, airplanes = _roster(rows)
    found: list[int] = []
    for user in users:
        student = _find(roster, user)
        if student is None:
            raise SubmitterError(
                f"{user.words()} is not on the class roster this autograder was built with, "
                "so it has no airplane for them and this notebook was not graded (0 points for "
                "now). Instructor: add the student to the roster, build the autograder again "
                "with rootlocus-grader gradescope LESSON --roster ROSTER.csv --secret FILE, "
                "upload it and regrade this submission.")
        found.append(airplanes[student.student_id])
    if len(set(found)) > 1:
        names = [user.name or user.email or user.sid or "a member" for user in users]
        listed = ", ".join(names[:-1]) + f" and {names[-1]}"
        raise SubmitterError(
            f"The members of this group, {listed}, were given different airplanes, and one "
            "notebook is graded for one airplane only, so it was not graded (0 points for "
            "now). Each member should submit their own notebook on their own. Instructor: "
            "remove the group on Gradescope, or regrade each member's own submission.")
    return found[0]


def airplane_rows(variants: Mapping[str, Variant]) -> tuple[list[str], dict[str, int]]:
    """The distinct airplanes of a class, in first-seen order, and each student's number.

    Parameters
    ----------
    variants
        Student id -> variant
        (:func:`~rootlocus_grader.author.variants.class_variants`).

    Returns
    -------
    tuple
        The airplanes' :func:`~rootlocus_grader.author.variants.variant_key` texts, and student
        id -> the position of their airplane in that list.

    Examples
    --------
    >>> import sympy
    >>> fast = Variant(values=(("V_N", sympy.Integer(101)),), attempt=0)
    >>> slow = Variant(values=(("V_N", sympy.Integer(100)),), attempt=2)
    >>> airplane_rows({"s1": fast, "s2": slow, "s3": fast})
    (['[["V_N", "101"]]', '[["V_N", "100"]]'], {'s1': 0, 's2': 1, 's3': 0})
    """
    from rootlocus_grader.author.variants import variant_key

    position: dict[str, int] = {}
    number: dict[str, int] = {}
    for student, variant in variants.items():
        number[student] = position.setdefault(variant_key(variant), len(position))
    return list(position), number


def student_rows(roster: Roster, number: Mapping[str, int]) -> list[dict[str, Any]]:
    """The bundle's student -> airplane map: each roster student's id, e-mail and airplane.

    Examples
    --------
    >>> from rootlocus_grader.run.roster import parse_roster
    >>> roster = parse_roster("student_id,name,email,section\\ns1,Ann,ann@uni.edu,A\\n")
    >>> student_rows(roster, {"s1": 0})
    [{'student_id': 's1', 'email': 'ann@uni.edu', 'airplane': 0}]
    """
    return [{"student_id": s.student_id, "email": s.email, "airplane": number[s.student_id]}
            for s in roster.students]


__all__ = ["AIRPLANES_FILE", "STUDENTS_FILE", "Submitter", "read_submitters", "airplane_of",
           "airplane_rows", "student_rows"]
