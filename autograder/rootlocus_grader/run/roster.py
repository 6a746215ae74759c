"""The class roster: who the students are, and which of them a submission belongs to.

A roster is a UTF-8 CSV file (a byte-order mark, as spreadsheets write it, is fine) with a header
line naming at least the columns ``student_id``, ``name``, ``email`` and ``section`` (in any
order and case; ``student id`` and ``Student-ID`` mean ``student_id``), and optionally
``canvas_id``, the student's Canvas user id when it differs from the student id. Other columns
are ignored. Every student needs an id and a name; ids, e-mails and Canvas ids are unique.

A submission names its student in the way its layout allows (see
:mod:`rootlocus_grader.run.layouts`): a folder or file name, or an LMS user id. :meth:`Roster.find`
matches that *claim* against the student id, then the e-mail address, then the part of the
address before the ``@`` (the user name of a JupyterHub home); a Canvas user id is matched
against ``canvas_id``, then the student id.

Examples
--------
>>> roster = parse_roster("Student ID,Name,Email,Section\\n"
...                       "s1,Ada Byron,ada@uni.edu,A\\ns2,Zoë Ng,zng@uni.edu,B\\n")
>>> [s.name for s in roster.students]
['Ada Byron', 'Zoë Ng']
>>> roster.find("zng").student_id, roster.find("ADA@uni.edu").student_id, roster.find("s9")
('s2', 's1', None)
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from rootlocus_grader.errors import RosterError

REQUIRED = ("student_id", "name", "email", "section")
OPTIONAL = ("canvas_id",)


@dataclass(frozen=True)
class Student:
    """One student of the roster."""

    student_id: str
    name: str
    email: str
    section: str
    canvas_id: str = ""


@dataclass(frozen=True)
class Roster:
    """The students of a class, with look-ups by id, e-mail and Canvas id."""

    students: tuple[Student, ...]
    _by_id: dict[str, Student] = field(init=False, repr=False, compare=False)
    _by_email: dict[str, Student] = field(init=False, repr=False, compare=False)
    _by_user: dict[str, Student] = field(init=False, repr=False, compare=False)
    _by_canvas: dict[str, Student] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        by_user: dict[str, Student | None] = {}
        for student in self.students:
            if student.email:
                user = student.email.split("@", 1)[0].casefold()
                by_user[user] = None if user in by_user else student    # ambiguous: no match
        object.__setattr__(self, "_by_id", {s.student_id: s for s in self.students})
        object.__setattr__(self, "_by_email", {s.email.casefold(): s for s in self.students
                                               if s.email})
        object.__setattr__(self, "_by_user", {k: v for k, v in by_user.items() if v is not None})
        object.__setattr__(self, "_by_canvas", {s.canvas_id: s for s in self.students
                                                if s.canvas_id})

    def get(self, student_id: str) -> Student | None:
        """The student with this id, or ``None``."""
        return self._by_id.get(student_id)

    def find(self, claim: str, *, canvas_user: bool = False) -> Student | None:
        """The student a submission's claim names, or ``None``.

        Parameters
        ----------
        claim
            What the submission's layout says (folder name, file name, LMS user id).
        canvas_user
            The claim is a Canvas user id (from a Canvas download's file name).
        """
        if canvas_user:
            return self._by_canvas.get(claim) or self._by_id.get(claim)
        folded = claim.casefold()
        return (self._by_id.get(claim) or self._by_email.get(folded)
                or self._by_user.get(folded))


def _column(heading: str) -> str:
    return "_".join(heading.strip().lower().replace("-", " ").split())


def parse_roster(text: str, *, where: str = "the roster") -> Roster:
    """Read a roster from the text of its CSV file.

    Raises
    ------
    RosterError
        Naming the line and column that is wrong, and what to do.

    Examples
    --------
    >>> parse_roster("id,name\\n1,Al\\n")
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.RosterError: the roster has no column student_id, email, section (its header line has id, name); give a header line with the columns student_id, name, email, section
    >>> parse_roster("student_id,name,email,section\\ns1,Al,,A\\ns1,Bo,,B\\n")
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.RosterError: the roster line 3: the student id 's1' is also on line 2; every student needs an id of their own
    """
    if text.startswith("\ufeff"):
        text = text[1:]
    reader = csv.reader(io.StringIO(text))
    try:
        header = next(reader)
    except StopIteration:
        raise RosterError(f"{where} is empty; give a CSV file with a header line "
                          f"{','.join(REQUIRED)} and one line per student") from None
    except csv.Error as error:
        raise RosterError(f"{where} is not a CSV file ({error})") from None
    columns = [_column(h) for h in header]
    missing = [c for c in REQUIRED if c not in columns]
    if missing:
        raise RosterError(f"{where} has no column {', '.join(missing)} (its header line has "
                          f"{', '.join(h.strip() for h in header) or 'nothing'}); give a header "
                          f"line with the columns {', '.join(REQUIRED)}")
    position = {c: columns.index(c) for c in (*REQUIRED, *OPTIONAL) if c in columns}
    students: list[Student] = []
    seen: dict[tuple[str, str], int] = {}
    try:
        for line, row in enumerate(reader, start=2):
            if not any(cell.strip() for cell in row):
                continue
            if len(row) < len(header):
                raise RosterError(f"{where} line {line}: {len(row)} fields, but the header has "
                                  f"{len(header)}; check the commas on that line")
            value = {c: row[i].strip() for c, i in position.items()}
            for column in ("student_id", "name"):
                if not value[column]:
                    raise RosterError(f"{where} line {line}: the {column} is empty; every "
                                      "student needs an id and a name")
            if any(ord(ch) < 0x20 for ch in value["student_id"]):
                raise RosterError(f"{where} line {line}: the student id holds a control "
                                  "character; give a printable id")
            if value["email"] and "@" not in value["email"]:
                raise RosterError(f"{where} line {line}: the email {value['email']!r} has no "
                                  "'@'; give the student's address or leave it empty")
            for column in ("student_id", "email", "canvas_id"):
                key = value.get(column, "")
                if not key:
                    continue
                folded = (column, key.casefold() if column == "email" else key)
                if folded in seen:
                    words = column.replace("_", " ")
                    tail = ("every student needs an id of their own" if column == "student_id"
                            else f"each student's {words} must be their own")
                    raise RosterError(f"{where} line {line}: the {words} {key!r} is also on "
                                      f"line {seen[folded]}; {tail}")
                seen[folded] = line
            students.append(Student(value["student_id"], value["name"], value["email"],
                                    value["section"], value.get("canvas_id", "")))
    except csv.Error as error:
        raise RosterError(f"{where} is not a readable CSV file ({error})") from None
    if not students:
        raise RosterError(f"{where} lists no student; add one line per student under the "
                          "header")
    return Roster(tuple(students))


def read_roster(path: Path) -> Roster:
    """Read the roster file at ``path`` (see :func:`parse_roster`).

    Raises
    ------
    RosterError
        When the file is missing, not UTF-8 text, or not a valid roster.
    """
    where = f"the roster {str(path)!r}"
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise RosterError(f"{where} cannot be read ({error.strerror or error}); give the path "
                          "of the class's roster CSV file") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise RosterError(f"{where} is not UTF-8 text (byte {error.start}); save it as "
                          "'CSV UTF-8' from your spreadsheet") from None
    return parse_roster(text, where=where)


def roster_csv(students: Sequence[Student]) -> str:
    """The roster as CSV text (as kept in ``OUT/roster.csv``).

    Examples
    --------
    >>> text = roster_csv([Student("s1", "Al", "al@x.org", "A", "9")])
    >>> parse_roster(text).students
    (Student(student_id='s1', name='Al', email='al@x.org', section='A', canvas_id='9'),)
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([*REQUIRED, *OPTIONAL])
    for s in students:
        writer.writerow([s.student_id, s.name, s.email, s.section, s.canvas_id])
    return buffer.getvalue()
