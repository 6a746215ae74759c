"""Find every file under the submission paths, and what each says about whose it is.

Submissions arrive in a few common layouts, told apart by where a notebook sits below the
directory given on the command line:

- *flat*: ``DIR/alice.ipynb``: the file name (without ``.ipynb``) names the student;
- *Canvas download*: ``DIR/smithjane_1234_56789_lesson2.ipynb`` (name, Canvas user id,
  submission id, the file's own name; ``smithjane_LATE_1234_...`` when Canvas marked it late):
  the user id names the student, the submission id orders resubmissions;
- *one folder per student*: ``DIR/STUDENT/...`` at any depth (JupyterHub homes
  ``DIR/gina/lesson2.ipynb``, nbgrader's ``submitted/STUDENT/LESSON/*.ipynb`` given as
  ``submitted/``, or the course folder holding ``submitted/``): the first folder names the
  student.

Nothing is followed through a symbolic link: a link (to a file or a folder) is refused and
reported, and files are opened with ``O_NOFOLLOW``. Every other file is reported too, with
why it is not graded (not a notebook, a Jupyter checkpoint copy, unreadable, not a regular
file), so that :mod:`rootlocus_grader.run.manifest` can account for all of them.

Examples
--------
>>> claim_of(("alice.ipynb",)).claim, claim_of(("gina", "work", "l2.ipynb")).claim
('alice', 'gina')
>>> c = claim_of(("smithjane_LATE_1234_56789_evans-1.ipynb",))
>>> (c.layout, c.claim, c.lms_name, c.marked_late, c.submission_id, c.file)
('canvas', '1234', 'smithjane', True, 56789, 'evans.ipynb')
>>> claim_of(("submitted", "s7", "lesson2", "evans.ipynb")).claim
's7'
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from rootlocus_grader.errors import SubmissionPathError

CANVAS_NAME = re.compile(r"^(?P<name>[^_]+)_(?P<late>LATE_)?(?P<user>\d+)_(?P<sub>\d+)_"
                         r"(?P<file>.+)$")
CANVAS_COPY = re.compile(r"-\d+(?=\.ipynb$)")
CHECKPOINTS = ".ipynb_checkpoints"


@dataclass(frozen=True)
class Claim:
    """What a notebook's place says about it.

    Attributes
    ----------
    layout
        ``flat``, ``canvas``, ``folder`` or ``nbgrader``.
    claim
        Who it says the student is (file name, Canvas user id, folder name).
    file
        The notebook's own file name (for Canvas, without the LMS's prefix and copy number).
    lms_name
        The student's name as the LMS wrote it (Canvas), or ``""``.
    marked_late
        The LMS marked it late.
    submission_id
        The LMS's submission id (later submissions have larger ids), or 0.
    """

    layout: str
    claim: str
    file: str
    lms_name: str = ""
    marked_late: bool = False
    submission_id: int = 0


@dataclass(frozen=True)
class Found:
    """One file under the submission paths.

    Attributes
    ----------
    path
        Where it is.
    skipped
        Why it is not a submission (``""`` when it is one).
    claim
        What its place says about it (``None`` when skipped).
    mtime
        Its modification time (seconds since the epoch), or 0.
    """

    path: Path
    skipped: str = ""
    claim: Claim | None = None
    mtime: float = 0.0


def claim_of(parts: Sequence[str]) -> Claim:
    """The claim of a notebook at ``parts`` (its path below the directory given), see the
    module's description."""
    file = parts[-1]
    if len(parts) == 1:
        match = CANVAS_NAME.match(file)
        if match:
            return Claim("canvas", match["user"], CANVAS_COPY.sub("", match["file"]),
                         lms_name=match["name"], marked_late=bool(match["late"]),
                         submission_id=int(match["sub"]))
        return Claim("flat", file.removesuffix(".ipynb"), file)
    if parts[0] == "submitted" and len(parts) >= 3:
        return Claim("nbgrader", parts[1], file)
    return Claim("folder", parts[0], file)


def _regular(path: Path) -> tuple[str, float]:
    """Why ``path`` (not a link) cannot be read as a submission, or ``""``; and its mtime."""
    try:
        info = os.lstat(path)
    except OSError as error:
        return f"unreadable ({error.strerror})", 0.0
    if stat.S_ISLNK(info.st_mode):
        return "symlink refused (the grader never follows links)", info.st_mtime
    if not stat.S_ISREG(info.st_mode):
        return "not a regular file", info.st_mtime
    try:
        descriptor = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except OSError as error:
        return f"unreadable ({error.strerror})", info.st_mtime
    os.close(descriptor)
    return "", info.st_mtime


def _walk(directory: Path) -> Iterator[tuple[Path, bool]]:
    """Every entry below ``directory`` that is not a folder to descend into, depth first in
    name order, with whether it is a link; links to folders are not descended into."""
    try:
        entries = sorted(os.scandir(directory), key=lambda entry: entry.name)
    except OSError:
        yield directory, False          # reported as unreadable
        return
    for entry in entries:
        path = Path(entry.path)
        if entry.is_symlink():
            yield path, True
        elif entry.is_dir(follow_symlinks=False):
            yield from _walk(path)
        else:
            yield path, False


def _found(path: Path, parts: Sequence[str], is_link: bool) -> Found:
    if is_link:
        return Found(path, "symlink refused (the grader never follows links)")
    problem, mtime = _regular(path)
    if problem:
        return Found(path, problem, mtime=mtime)
    if not path.name.endswith(".ipynb"):
        return Found(path, "not a notebook", mtime=mtime)
    if CHECKPOINTS in parts:
        return Found(path, "a Jupyter checkpoint copy, not the saved notebook", mtime=mtime)
    return Found(path, claim=claim_of(parts), mtime=mtime)


def collect(paths: Sequence[Path | str]) -> tuple[Found, ...]:
    """Every file under ``paths`` (files or directories, as given on the command line).

    Raises
    ------
    SubmissionPathError
        For a path that does not exist.
    """
    found: list[Found] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir() and not path.is_symlink():
            for inner, is_link in _walk(path):
                parts = inner.relative_to(path).parts or (inner.name,)
                found.append(_found(inner, parts, is_link))
        elif path.is_symlink():
            found.append(Found(path, "symlink refused (the grader never follows links)"))
        elif path.exists():
            found.append(_found(path, (path.name,), False))
        else:
            raise SubmissionPathError(f"submission {str(path)!r} does not exist; check the path")
    return tuple(found)


def read_submission_file(path: Path) -> bytes:
    """The bytes of a submission, never through a symbolic link.

    Raises
    ------
    OSError
        When it cannot be read (``ELOOP`` when it has become a link).
    """
    descriptor = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    with os.fdopen(descriptor, "rb") as handle:
        return handle.read()
