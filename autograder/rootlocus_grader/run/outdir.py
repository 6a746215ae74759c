"""The output directory of a lesson's grading: checked, locked, owned by one lesson, merged.

Before any work the directory is created, each report folder proved writable with a probe
file, its free space compared with an estimate of what the batch will write, and a lock taken
so that no second grading run writes there at the same time. The private reference cache
(``OUT/.private``) is kept 0700; every report follows the umask
(:mod:`rootlocus_grader.report.files`).

A directory belongs to one lesson: ``OUT/lesson.json`` records it (with its questions and the
late policy) the first time, and grading or exporting another lesson there is refused. The
gradebook only grows: ``grades.csv`` is rebuilt from *every* results file in the directory
(one per student), with the overrides and the late policy applied, so grading more submissions,
a late one or a changed one into the same directory adds or replaces that student's row and
never drops another's. :func:`refresh` renders the gradebook and every student's pages again
(files whose content is unchanged are left as they are).

Examples
--------
>>> estimate_bytes([]) == ESTIMATE_FIXED
True
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from rootlocus_grader.errors import GradebookLessonError, OutputDirectoryError, OverrideError
from rootlocus_grader.report.files import write_atomic
from rootlocus_grader.report.gradebook import Row, gradebook_csv, gradebook_rows
from rootlocus_grader.report.late import LatePolicy, parse_due
from rootlocus_grader.report.outputs import REPORT_DIRS, log_problem, read_results, render_pages
from rootlocus_grader.report.overrides import OVERRIDES_FILE, Override, parse_overrides
from rootlocus_grader.run.pipeline import CACHE_DIR
from rootlocus_grader.run.roster import Roster, parse_roster, roster_csv

ESTIMATE_PER_SUBMISSION = 256 * 1024
ESTIMATE_FIXED = 1024 * 1024
LOCK_FILE = "batch.lock"
LESSON_FILE = "lesson.json"
ROSTER_FILE = "roster.csv"
GRADES_FILE = "grades.csv"
MANIFEST_FILE = "manifest.csv"


# ----------------------------------------------------------------------------- checks and lock

def estimate_bytes(sizes: Sequence[int]) -> int:
    """A generous estimate of what grading submissions of these sizes writes: per submission
    the executed notebook and the feedback page (twice its size plus room for outputs and locus
    pictures), plus the gradebook and the reference cache.

    Examples
    --------
    >>> estimate_bytes([10_000, 20_000]) > 2 * ESTIMATE_PER_SUBMISSION
    True
    """
    return ESTIMATE_FIXED + sum(2 * size + ESTIMATE_PER_SUBMISSION for size in sizes)


def _mib(count: int) -> str:
    return f"{count / (1024 * 1024):.1f} MiB"


def unusable(directory: Path, what: str, error: OSError) -> OutputDirectoryError:
    """The error of an output directory that cannot be used for ``what``."""
    reason = error.strerror or str(error)
    return OutputDirectoryError(
        f"the output directory {str(directory)!r} cannot be used: {what} failed ({reason}). "
        "Give an --out directory that can be created and written, on a disk with free space")


def _probe_writable(directory: Path) -> None:
    probe = directory / f".probe-{os.getpid()}.tmp"
    try:
        with probe.open("wb") as handle:
            handle.write(b"rootlocus-grader write probe\n")
            handle.flush()
            os.fsync(handle.fileno())
        probe.unlink()
    except OSError as error:
        raise unusable(directory, "writing a probe file", error) from None


@contextlib.contextmanager
def output_directory(out_dir: Path) -> Iterator[Path]:
    """Create ``out_dir`` and its report folders, prove each writable with a probe file, and
    hold a lock on it so that no second grading run writes there at the same time.

    Raises
    ------
    OutputDirectoryError
        When a folder cannot be created or written, or another run holds the lock.
    """
    private = out_dir / CACHE_DIR
    folders = (out_dir, private, *(out_dir / name for name in REPORT_DIRS))
    for directory in folders:
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise unusable(directory, "creating it", error) from None
    try:
        os.chmod(private, 0o700)
    except OSError as error:
        raise unusable(private, "making it private", error) from None
    for directory in folders:
        _probe_writable(directory)
    lock_path = private / LOCK_FILE
    try:
        handle: IO[str] = lock_path.open("a+")
    except OSError as error:
        raise unusable(private, "opening the lock file", error) from None
    try:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            raise OutputDirectoryError(
                f"another rootlocus-grader run (pid {holder}) is writing to {str(out_dir)!r}; "
                "wait for it to finish, or give another --out directory") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()}\n")
        handle.flush()
        yield out_dir
    finally:
        handle.close()


def remove_stale_temporaries(out_dir: Path) -> int:
    """Delete the temporary files an interrupted run left behind (``.NAME.*.tmp`` files of
    atomic writes); call it only while holding :func:`output_directory`'s lock.

    Returns
    -------
    int
        How many were removed.
    """
    removed = 0
    for directory in (out_dir, out_dir / CACHE_DIR, *(out_dir / name for name in REPORT_DIRS)):
        for path in directory.rglob(".*.tmp") if directory.is_dir() else ():
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
                removed += 1
    return removed


def check_free_space(out_dir: Path, sizes: Sequence[int]) -> None:
    """Raise :class:`OutputDirectoryError` unless ``out_dir``'s disk has room for the estimate
    of :func:`estimate_bytes`."""
    needed = estimate_bytes(sizes)
    free = shutil.disk_usage(out_dir).free
    if free < needed:
        raise OutputDirectoryError(
            f"not enough free space for the reports in {str(out_dir)!r}: grading "
            f"{len(sizes)} submission{'s' if len(sizes) != 1 else ''} writes up to about "
            f"{_mib(needed)}, and its disk has {_mib(free)} free. Free some space or give "
            "another --out directory; nothing was graded")


# ----------------------------------------------------------------------------- the lesson it holds

@dataclass(frozen=True)
class GradebookState:
    """What ``OUT/lesson.json`` records: the lesson graded there, and its late policy.

    Attributes
    ----------
    lesson
        The lesson's name (``02_evans_rules``).
    title
        Its title.
    questions
        (question id, points) in order.
    policy
        The late policy, or ``None``.
    """

    lesson: str
    title: str
    questions: tuple[tuple[str, float], ...]
    policy: LatePolicy | None = None

    @property
    def question_ids(self) -> tuple[str, ...]:
        """The question ids, in order."""
        return tuple(q for q, _ in self.questions)

    @property
    def max_points(self) -> float:
        """The lesson's points."""
        return float(sum(p for _, p in self.questions))

    def to_json(self) -> dict[str, Any]:
        """The content of ``lesson.json``."""
        policy = self.policy
        return {"lesson": self.lesson, "title": self.title,
                "questions": [{"id": q, "points": p} for q, p in self.questions],
                "due": policy.due.isoformat() if policy else None,
                "late_penalty_percent_per_day": policy.percent_per_day if policy else None}

    @classmethod
    def from_json(cls, data: Any) -> GradebookState:
        """Read ``lesson.json``'s content.

        Raises
        ------
        ValueError
            When it is not such a record.
        """
        try:
            policy = None
            if data["due"] is not None:
                policy = LatePolicy(parse_due(str(data["due"])),
                                    float(data["late_penalty_percent_per_day"]))
            return cls(str(data["lesson"]), str(data["title"]),
                       tuple((str(q["id"]), float(q["points"])) for q in data["questions"]),
                       policy)
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"not a lesson record of the grader ({error})") from None


def read_state(out_dir: Path) -> GradebookState | None:
    """The lesson recorded in ``out_dir``, or ``None`` when there is none yet.

    Raises
    ------
    OutputDirectoryError
        When ``lesson.json`` exists but cannot be read.
    """
    path = out_dir / LESSON_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except OSError as error:
        raise unusable(out_dir, f"reading {LESSON_FILE}", error) from None
    try:
        return GradebookState.from_json(json.loads(text))
    except ValueError as error:
        raise OutputDirectoryError(f"{str(path)!r} is damaged ({error}); it records which "
                                   "lesson this directory grades: restore it, or grade into a "
                                   "new --out directory") from None


def claim_for_lesson(out_dir: Path, state: GradebookState, *, policy_given: bool) -> GradebookState:
    """Record ``state``'s lesson in ``out_dir``, or refuse when another lesson is recorded
    there; without a new policy (``policy_given`` false) the recorded one stays.

    Raises
    ------
    GradebookLessonError
        When ``out_dir`` holds another lesson's gradebook.
    """
    recorded = read_state(out_dir)
    if recorded is not None and recorded.lesson != state.lesson:
        raise GradebookLessonError(
            f"{str(out_dir)!r} holds the gradebook of lesson {recorded.lesson!r}, not of "
            f"{state.lesson!r}; give each lesson its own --out directory")
    if recorded is not None and not policy_given:
        state = GradebookState(state.lesson, state.title, state.questions, recorded.policy)
    write_atomic(out_dir / LESSON_FILE, json.dumps(state.to_json(), indent=2,
                                                   ensure_ascii=False) + "\n")
    return state


def require_state(out_dir: Path) -> GradebookState:
    """The lesson recorded in ``out_dir``.

    Raises
    ------
    OverrideError
        When ``out_dir`` is not a grading output directory.
    """
    state = read_state(out_dir)
    if state is None:
        raise OverrideError(f"{str(out_dir)!r} is not the output directory of a grading run "
                            f"(it has no {LESSON_FILE}); give the --out directory of "
                            "rootlocus-grader grade")
    return state


# ----------------------------------------------------------------------------- roster, overrides

def keep_roster(out_dir: Path, roster: Roster) -> None:
    """Keep the roster given to this run as ``OUT/roster.csv`` (for exports)."""
    write_atomic(out_dir / ROSTER_FILE, roster_csv(roster.students))


def kept_roster(out_dir: Path) -> Roster | None:
    """The roster kept in ``out_dir``, or ``None``."""
    path = out_dir / ROSTER_FILE
    if not path.is_file():
        return None
    return parse_roster(path.read_text(encoding="utf-8"), where=str(path))


def read_overrides(out_dir: Path) -> tuple[Override, ...]:
    """The overrides kept in ``out_dir`` (none when there is no file)."""
    path = out_dir / OVERRIDES_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return ()
    return parse_overrides(text, where=str(path))


# ----------------------------------------------------------------------------- the merged gradebook

def refresh(out_dir: Path, state: GradebookState) -> tuple[Row, ...]:
    """Rebuild ``grades.csv`` from every results file in ``out_dir`` and render every
    student's feedback page and Gradescope file again (unchanged files stay as they are);
    return the gradebook's rows, by student id.

    Raises
    ------
    OSError
        When a file cannot be written.
    """
    results, unreadable = read_results(out_dir)
    for problem in unreadable:
        log_problem(out_dir, f"a results file could not be read and is left out of the "
                             f"gradebook: {problem}")
    rows = gradebook_rows(sorted(results, key=lambda r: (r.student_id, r.name)),
                          read_overrides(out_dir), state.policy)
    for row in rows:
        render_pages(out_dir, row, title=state.title)
    write_atomic(out_dir / GRADES_FILE, gradebook_csv(rows, state.question_ids))
    return rows
