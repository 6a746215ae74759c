"""Grade a class: a resumable batch that survives the grader being killed and a full disk.

A batch is planned before any kernel starts. Each submission gets a *grading key*, the
SHA-256 of its bytes and of the batch's *fingerprint* (the lesson notebook, its check spec, the
kit's version, the source code of the ``rootlocus`` and ``rootlocus_grader`` packages, and the
options that can change a grade: sandbox and limits). A submission whose
``results/<name>.json`` carries its key, with its feedback and Gradescope files beside it, was
finished by an earlier run and is reused as it is; every other one is graded.

As each submission finishes, its reports are written at once, each atomically, and
``results/<name>.json`` last: that file is the mark that the submission is done. So a run
killed at any moment (even SIGKILL) and started again with the same command grades only what is
left, and a changed submission is graded again. ``grades.csv`` is rebuilt from the results
files of the batch's submissions once every one is done: one row each, never lost, never twice.

The grader's own machine failing is not a submission's fault, so it stops the batch with a clear
error instead of being recorded: the output directory is checked before any work (created, a
probe file written and removed, its free space compared with an estimate of what the batch will
write, and locked against a second run writing to it); a result that cannot be written later
(``ENOSPC``, ``EACCES``, ...) stops the batch naming the directory, with every finished result
intact for the next run. A kernel that cannot even be started stops it too
(:class:`~rootlocus_grader.errors.KernelStartError`).

Submissions run on a *runner*: :func:`local_runner` (threads on this machine) or
:func:`rootlocus_grader.run.cluster.dask_runner` (a Dask cluster). Either way the same two halves
run, :func:`~rootlocus_grader.run.pipeline.execute_submission` where the work is done and
:func:`~rootlocus_grader.run.pipeline.judge_submission` wherever reference values may be.

Examples
--------
>>> submission_key(b"{}", "f00d") == submission_key(b"{}", "f00d") != submission_key(b"{ }", "f00d")
True
>>> estimate_bytes([10_000, 20_000]) > 2 * ESTIMATE_PER_SUBMISSION
True
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import errno
import fcntl
import functools
import hashlib
import json
import os
import shutil
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Protocol

from rootlocus_grader.errors import (
    CgroupUnavailableError,
    ClusterError,
    KernelStartError,
    LimitedServerError,
    OutputDirectoryError,
    SandboxSetupError,
    SandboxUnavailableError,
)
from rootlocus_grader.run.pipeline import (
    CACHE_DIR,
    Batch,
    Executed,
    GradeOptions,
    Lesson,
    execute_submission,
    judge_submission,
    prepare_batch,
    report_names,
)
from rootlocus_grader.sandbox.limits import sweep_stale_cgroups
from rootlocus_grader.report.writers import REPORT_DIRS, result_from_json, write_gradebook, write_submission_reports
from rootlocus_grader.report.records import SubmissionResult
from rootlocus_grader.sandbox.workdirs import sweep_stale_work_directories

ESTIMATE_PER_SUBMISSION = 256 * 1024
ESTIMATE_FIXED = 1024 * 1024
LOCK_FILE = "batch.lock"
HOST_FAULTS = (KernelStartError, SandboxUnavailableError, SandboxSetupError,
               CgroupUnavailableError, OutputDirectoryError, ClusterError, LimitedServerError)
HOST_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM,
                         errno.EMFILE, errno.ENFILE, errno.ENOMEM})


# ----------------------------------------------------------------------------- keys

def code_digest() -> str:
    """SHA-256 of the source files of the ``rootlocus`` and ``rootlocus_grader`` packages (a
    changed check, sanitizer or library function may change grades)."""
    import rootlocus
    import rootlocus_grader

    digest = hashlib.sha256()
    for package in (rootlocus, rootlocus_grader):
        root = Path(package.__file__).resolve().parent
        for path in sorted(root.rglob("*.py")):
            relative = f"{package.__name__}/{path.relative_to(root).as_posix()}".encode()
            content = path.read_bytes()
            for part in (relative, content):
                digest.update(len(part).to_bytes(8, "big"))
                digest.update(part)
    return digest.hexdigest()


def grading_fingerprint(lesson: Lesson, options: GradeOptions) -> str:
    """Hash of everything besides the submission that decides its grade: the lesson and its
    check spec with the kit's version (:meth:`Lesson.fingerprint`), the packages' code
    (:func:`code_digest`) and the grading options (sandbox and every limit)."""
    settings = json.dumps(dataclasses.asdict(options), sort_keys=True, default=str)
    digest = hashlib.sha256()
    for part in (lesson.fingerprint(), code_digest(), settings):
        data = part.encode()
        digest.update(len(data).to_bytes(8, "big"))
        digest.update(data)
    return digest.hexdigest()


def submission_key(raw: bytes, fingerprint: str) -> str:
    """The grading key of one submission: SHA-256 of the batch fingerprint and its bytes.

    Examples
    --------
    >>> len(submission_key(b"", "0" * 64))
    64
    """
    digest = hashlib.sha256()
    digest.update(fingerprint.encode() + b"\0")
    digest.update(raw)
    return digest.hexdigest()


# ----------------------------------------------------------------------------- the output directory

def estimate_bytes(sizes: Sequence[int]) -> int:
    """A generous estimate of what grading submissions of these sizes writes: per submission
    the executed notebook and the feedback page (twice its size plus room for outputs and locus
    pictures), plus the gradebook and the reference cache.

    Examples
    --------
    >>> estimate_bytes([]) == ESTIMATE_FIXED
    True
    """
    return ESTIMATE_FIXED + sum(2 * size + ESTIMATE_PER_SUBMISSION for size in sizes)


def _mib(count: int) -> str:
    return f"{count / (1024 * 1024):.1f} MiB"


def _unusable(directory: Path, what: str, error: OSError) -> OutputDirectoryError:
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
        raise _unusable(directory, "writing a probe file", error) from None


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
    for directory in (out_dir, private, *(out_dir / name for name in REPORT_DIRS)):
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise _unusable(directory, "creating it", error) from None
    try:
        os.chmod(private, 0o700)
    except OSError as error:
        raise _unusable(private, "making it private", error) from None
    for directory in (out_dir, private, *(out_dir / name for name in REPORT_DIRS)):
        _probe_writable(directory)
    lock_path = private / LOCK_FILE
    try:
        handle: IO[str] = lock_path.open("a+")
    except OSError as error:
        raise _unusable(private, "opening the lock file", error) from None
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
        for path in directory.glob(".*.tmp"):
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


# ----------------------------------------------------------------------------- planning

@dataclass(frozen=True)
class Job:
    """One submission of the batch.

    Attributes
    ----------
    index
        Its position in the batch (and the gradebook).
    path
        Where it is read from.
    name
        Its report name.
    """

    index: int
    path: Path
    name: str


@dataclass(frozen=True)
class Done:
    """A graded submission: its job, the key it was graded under, its result."""

    job: Job
    key: str
    result: SubmissionResult


@dataclass(frozen=True)
class BatchOutcome:
    """What a batch run ended with.

    Attributes
    ----------
    results
        One result per submission, in the batch's order, as read back from ``results/``.
    graded
        How many were graded in this run.
    reused
        How many were finished by an earlier run and reused unchanged.
    """

    results: tuple[SubmissionResult, ...]
    graded: int
    reused: int


def _read_key(path: Path, fingerprint: str) -> str | None:
    try:
        return submission_key(path.read_bytes(), fingerprint)
    except OSError:
        return None


def finished_result(out_dir: Path, name: str, key: str | None) -> SubmissionResult | None:
    """The result an earlier run wrote for ``name`` under ``key``, or ``None`` when there is
    none, it was graded under another key, or one of its reports is missing."""
    if key is None:
        return None
    record = out_dir / "results" / f"{name}.json"
    try:
        data = json.loads(record.read_text())
        if not isinstance(data, dict) or data.get("key") != key or data.get("name") != name:
            return None
        result = result_from_json(data)
    except (OSError, ValueError):
        return None
    others = (out_dir / "feedback" / f"{name}.html", out_dir / "gradescope" / f"{name}.json")
    return result if all(path.is_file() for path in others) else None


def plan_jobs(paths: Sequence[Path]) -> tuple[Job, ...]:
    """One job per submission path, named by :func:`~rootlocus_grader.run.pipeline.report_names`."""
    return tuple(Job(index=i, path=path, name=name)
                 for i, (path, name) in enumerate(zip(paths, report_names(paths), strict=True)))


# ----------------------------------------------------------------------------- runners

class Runner(Protocol):
    """Runs the batch's pending jobs and yields each as it is done, in any order.

    A runner stops its work when the iterator is closed (the batch closes it when it must stop).
    """

    def __call__(self, batch: Batch, jobs: Sequence[Job], fingerprint: str) -> Iterator[Done]:
        ...


def is_host_fault(error: BaseException) -> bool:
    """True for errors of the grader's machine or cluster (no kernel, no sandbox, no check
    server, a full or read-only disk, no file descriptors, no memory, dead workers): they stop
    the batch rather than being recorded.

    Examples
    --------
    >>> full = OSError(errno.ENOSPC, "No space left on device")
    >>> is_host_fault(full), is_host_fault(LimitedServerError("x")), is_host_fault(KeyError("x"))
    (True, True, False)
    """
    if isinstance(error, HOST_FAULTS):
        return True
    return isinstance(error, OSError) and error.errno in HOST_ERRNOS


def unprocessable(batch: Batch, job: Job, error: Exception) -> SubmissionResult:
    """The result of a submission the grader failed on for a reason of its own making (a bug):
    recorded so that the batch goes on, with a message that sends the student to the instructor."""
    return SubmissionResult(
        name=job.name, source=str(job.path), status="malformed",
        message=f"the grader could not process this notebook ({type(error).__name__}: "
                f"{error}); ask your instructor to look at it",
        questions=(), notes=(), seconds=0.0, max_points=batch.lesson.max_points, attempts=0)


def unreadable(batch: Batch, job: Job, error: OSError) -> SubmissionResult:
    """The result of a submission whose file cannot be read."""
    return SubmissionResult(name=job.name, source=str(job.path), status="malformed",
                            message=f"the file could not be read ({error.strerror})",
                            questions=(), notes=(), seconds=0.0,
                            max_points=batch.lesson.max_points, attempts=0)


def settle(batch: Batch, job: Job, key: str, executed: Callable[[], Executed]) -> Done:
    """Judge what ``executed()`` returns (the running half's result, wherever it ran); an
    error of the grader's own making becomes the submission's result, a host fault
    (:func:`is_host_fault`) is raised."""
    try:
        result = judge_submission(batch, executed(), source=str(job.path))
    except Exception as error:  # noqa: BLE001 - one submission must never stop the batch
        if is_host_fault(error):
            raise
        result = unprocessable(batch, job, error)
    return Done(job=job, key=key, result=result)


def grade_job(batch: Batch, job: Job, fingerprint: str,
              execute: Callable[[bytes], Executed]) -> Done:
    """Read one job's file and grade it with ``execute`` (the running half) and
    :func:`settle`; the key is that of the bytes graded.

    Raises
    ------
    KernelStartError, SandboxUnavailableError, OSError
        For faults of the grader's machine (see :func:`is_host_fault`).
    """
    try:
        raw = job.path.read_bytes()
    except OSError as error:
        return Done(job=job, key="", result=unreadable(batch, job, error))
    return settle(batch, job, submission_key(raw, fingerprint), functools.partial(execute, raw))


def local_runner(jobs: int) -> Runner:
    """A runner grading ``jobs`` submissions at a time on this machine (threads, each driving
    one kernel)."""

    def run(batch: Batch, pending: Sequence[Job], fingerprint: str) -> Iterator[Done]:
        plan = batch.plan
        pool = concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs))
        try:
            futures = [pool.submit(grade_job, batch, job, fingerprint,
                                   functools.partial(execute_submission, plan, name=job.name))
                       for job in pending]
            for future in concurrent.futures.as_completed(futures):
                yield future.result()
        finally:
            # submissions not started are dropped; those running are let finish (each within
            # its notebook time limit) and then dropped as well
            pool.shutdown(wait=True, cancel_futures=True)

    return run


# ----------------------------------------------------------------------------- the batch

def _write(out_dir: Path, done: Done, title: str, finished: int, total: int) -> None:
    try:
        write_submission_reports(out_dir, done.result, title=title, key=done.key)
    except OSError as error:
        where = Path(error.filename).parent if isinstance(error.filename, str) else out_dir
        raise OutputDirectoryError(
            f"cannot write the reports of {done.job.name!r} in {str(where)!r}: "
            f"{error.strerror or error}. The batch stopped; {finished} of {total} submissions "
            f"are finished and kept in {str(out_dir)!r}. Free space or fix the permissions, then "
            "run the same command again: finished submissions are not graded again") from None


def run_batch(lesson: Lesson, paths: Sequence[Path], out_dir: Path, options: GradeOptions, *,
              runner: Runner,
              on_done: Callable[[SubmissionResult], None] | None = None,
              on_plan: Callable[[int, int], None] | None = None) -> BatchOutcome:
    """Grade the submissions ``paths`` of ``lesson`` into ``out_dir``, resuming an earlier run.

    Parameters
    ----------
    lesson
        The lesson.
    paths
        The submission files, in gradebook order.
    out_dir
        The output directory (reports, gradebook, private reference cache).
    options
        How to run notebooks.
    runner
        Where submissions run (:func:`local_runner` or a Dask runner).
    on_done
        Called with each result graded in this run, once its reports are written.
    on_plan
        Called once before grading with (submissions to grade, submissions reused).

    Returns
    -------
    BatchOutcome

    Raises
    ------
    OutputDirectoryError
        When ``out_dir`` is unusable, too full, locked by another run, or a report cannot be
        written (finished results stay; the same call resumes).
    KernelStartError, SandboxUnavailableError, ClusterError
        When the machine or cluster cannot run kernels (finished results stay).
    """
    fingerprint = grading_fingerprint(lesson, options)
    jobs = plan_jobs(paths)
    with output_directory(out_dir):
        remove_stale_temporaries(out_dir)
        sweep_stale_cgroups()             # first: it ends what may still use the directories
        sweep_stale_work_directories()
        keys = {job.index: _read_key(job.path, fingerprint) for job in jobs}
        reused = {job.index: finished_result(out_dir, job.name, keys[job.index]) for job in jobs}
        pending = [job for job in jobs if reused[job.index] is None]
        sizes = []
        for job in pending:
            try:
                sizes.append(job.path.stat().st_size)
            except OSError:
                sizes.append(0)
        check_free_space(out_dir, sizes)
        if on_plan is not None:
            on_plan(len(pending), len(jobs) - len(pending))
        if pending:
            try:
                batch = prepare_batch(lesson, options, out_dir)
            except OSError as error:
                if not is_host_fault(error):
                    raise
                if str(error.filename or "").startswith(str(out_dir)):
                    raise _unusable(out_dir / CACHE_DIR, "writing the reference cache",
                                    error) from None
                raise KernelStartError(f"the lesson's solution notebook could not be run to get "
                                       f"its reference answers ({error}); check the machine's "
                                       "temporary directory and memory") from None
            finished = len(jobs) - len(pending)
            with contextlib.closing(runner(batch, pending, fingerprint)) as done_jobs:
                for done in done_jobs:
                    _write(out_dir, done, lesson.title, finished, len(jobs))
                    finished += 1
                    if on_done is not None:
                        on_done(done.result)
        results = tuple(_read_back(out_dir, job, reused[job.index]) for job in jobs)
        try:
            write_gradebook(out_dir, results, lesson.question_ids)
        except OSError as error:
            raise OutputDirectoryError(
                f"every submission is graded, but the gradebook {str(out_dir / 'grades.csv')!r} "
                f"cannot be written ({error.strerror or error}); free space or fix the "
                "permissions, then run the same command again (nothing will be graded again)"
            ) from None
    return BatchOutcome(results=results, graded=len(pending), reused=len(jobs) - len(pending))


def _read_back(out_dir: Path, job: Job, reused: SubmissionResult | None) -> SubmissionResult:
    """The submission's result as its results file holds it (the gradebook is rebuilt from
    these files, so it always agrees with them)."""
    if reused is not None:
        return reused
    record = out_dir / "results" / f"{job.name}.json"
    try:
        return result_from_json(json.loads(record.read_text()))
    except (OSError, ValueError) as error:
        raise OutputDirectoryError(
            f"the result {str(record)!r} written by this run cannot be read back ({error}); "
            "something else changed the output directory: run the same command again") from None
