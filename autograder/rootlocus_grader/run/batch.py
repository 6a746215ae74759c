"""Grade a class: a resumable batch that survives the grader being killed and a full disk.

A batch is planned before any kernel starts. Each submission (one per student, see
:mod:`rootlocus_grader.run.manifest`) gets a *grading key*, the SHA-256 of its bytes and of the
batch's *fingerprint* (the lesson notebook, its check spec, the kit's version, the source code
of the ``rootlocus`` and ``rootlocus_grader`` packages, and the options that can change a grade:
sandbox and limits). A student whose ``results/<name>.json`` carries the key of their
submission was finished by an earlier run and is reused as it is; every other one is graded.
A notebook of another lesson is reported as such without being run
(:mod:`rootlocus_grader.prepare.identify`).

As each submission finishes, its reports are written at once, each atomically, and
``results/<name>.json`` last: that file is the mark that the submission is done
(:mod:`rootlocus_grader.report.outputs`; a failure of ours while drawing or rendering becomes an
error note on the row, never a lost row). So a run killed at any moment (even SIGKILL) and
started again with the same command grades only what is left, and a changed submission is graded
again. ``grades.csv`` is rebuilt from every results file in the directory once the batch is done
(:func:`rootlocus_grader.run.outdir.refresh`): one row per student, never lost, never twice,
kept across runs.

The grader's own machine failing is not a submission's fault, so it stops the batch with a clear
error instead of being recorded: the output directory is checked before any work and locked
against a second run (:mod:`rootlocus_grader.run.outdir`); a result that cannot be written later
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
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import datetime as dt
import errno
import functools
import hashlib
import json
import queue
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from rootlocus_grader.errors import (
    CgroupUnavailableError,
    ClusterError,
    KernelStartError,
    LimitedServerError,
    OutputDirectoryError,
    SandboxSetupError,
    SandboxUnavailableError,
)
from rootlocus_grader.report.gradebook import Row
from rootlocus_grader.report.late import LatePolicy
from rootlocus_grader.report.outputs import write_submission_reports
from rootlocus_grader.report.records import SubmissionResult
from rootlocus_grader.report.resultfile import result_from_json, result_text
from rootlocus_grader.report.files import write_atomic
from rootlocus_grader.run.layouts import read_submission_file
from rootlocus_grader.prepare.identify import (
    notebook_json,
    other_lesson,
    sibling_headings,
    wrong_lesson_message,
)
from rootlocus_grader.run.manifest import TO_GRADE, Entry, manifest_csv
from rootlocus_grader.run.outdir import (
    CACHE_DIR,
    MANIFEST_FILE,
    GradebookState,
    check_free_space,
    claim_for_lesson,
    keep_roster,
    output_directory,
    read_overrides,
    refresh,
    remove_stale_temporaries,
    unusable,
)
from rootlocus_grader.run.pipeline import (
    Batch,
    Executed,
    GradeOptions,
    Lesson,
    encoded_answers,
    execute_submission,
    judge_submission,
    prepare_batch,
    prepare_variant_batch,
)
from rootlocus_grader.run.roster import Roster
from rootlocus_grader.run.variants import (
    class_variants_of,
    copied_values_report,
    keep_answers,
)
from rootlocus_grader.integrity.copied_values import CopiedValues
from rootlocus_grader.sandbox.limits import sweep_stale_cgroups
from rootlocus_grader.sandbox.workdirs import sweep_stale_work_directories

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


def student_fingerprint(fingerprint: str, variant: str) -> str:
    """The fingerprint of one student's grading: the batch's, and the key of the student's
    airplane for a lesson with variants (``variant`` is ``""`` for every other lesson, and the
    batch's fingerprint is kept as it is).

    Examples
    --------
    >>> student_fingerprint("f00d", "") == "f00d" != student_fingerprint("f00d", '[["V_N", "97"]]')
    True
    """
    if not variant:
        return fingerprint
    digest = hashlib.sha256()
    for part in (fingerprint, variant):
        digest.update(part.encode() + b"\0")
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


# ----------------------------------------------------------------------------- planning

@dataclass(frozen=True)
class Job:
    """One student's submission in the batch.

    Attributes
    ----------
    index
        Its position in the batch.
    path
        Where it is read from.
    name
        Its report name (from the student id).
    student_id, student_name
        Whose it is.
    submitted
        When it was handed in (ISO 8601, UTC), or ``""``.
    marked_late
        The LMS marked it late.
    airplane
        The label of the student's airplane in a lesson with variants
        (:func:`~rootlocus_grader.author.variants.variant_label`), else ``""``.
    """

    index: int
    path: Path
    name: str
    student_id: str = ""
    student_name: str = ""
    submitted: str = ""
    marked_late: bool = False
    airplane: str = ""

    def stamp(self, result: SubmissionResult) -> SubmissionResult:
        """``result`` with this job's report name, student, hand-in time and airplane."""
        return dataclasses.replace(result, name=self.name, student_id=self.student_id,
                                   student_name=self.student_name, submitted=self.submitted,
                                   marked_late=self.marked_late, airplane=self.airplane)


@dataclass(frozen=True)
class Done:
    """A graded submission: its job, the key it was graded under, its result, and its answers
    as the kernel encoded them (question id -> variable -> payload; empty when none were
    read), kept privately for the copied-values report."""

    job: Job
    key: str
    result: SubmissionResult
    answers: Mapping[str, Mapping[str, object]] = dataclasses.field(default_factory=dict)


@dataclass(frozen=True)
class BatchOutcome:
    """What a batch run ended with.

    Attributes
    ----------
    results
        One result per submission of this batch, in the batch's order, as read back from
        ``results/``.
    rows
        The whole gradebook of the directory (every student graded there, this run or before).
    graded
        How many were graded in this run.
    reused
        How many were finished by an earlier run and reused unchanged.
    state
        The lesson and late policy recorded in the directory.
    statuses
        Report name -> status, for this batch's submissions (see
        :func:`rootlocus_grader.run.manifest.files_line`).
    other_lessons
        (path, lesson) of each submission that is another lesson's notebook.
    """

    results: tuple[SubmissionResult, ...]
    rows: tuple[Row, ...]
    graded: int
    reused: int
    state: GradebookState
    statuses: Mapping[str, str]
    other_lessons: tuple[tuple[str, str], ...] = ()
    copied: tuple[CopiedValues, ...] = ()
    """Copied-values findings over the class (lessons with variants; for the instructor)."""


def _iso(mtime: float) -> str:
    if not mtime:
        return ""
    return dt.datetime.fromtimestamp(mtime, dt.timezone.utc).isoformat(timespec="seconds")


def jobs_of(entries: Sequence[Entry]) -> tuple[Job, ...]:
    """One job per entry to grade, in report-name order.

    Examples
    --------
    >>> from rootlocus_grader.run.layouts import Found, claim_of
    >>> entry = Entry(Found(Path("s/b.ipynb"), claim=claim_of(("b.ipynb",))), TO_GRADE, "",
    ...               "b", "", "b")
    >>> [job.name for job in jobs_of([entry])]
    ['b']
    """
    chosen = sorted((e for e in entries if e.status == TO_GRADE), key=lambda e: e.name)
    return tuple(Job(index=i, path=e.found.path, name=e.name, student_id=e.student_id,
                     student_name=e.student_name, submitted=_iso(e.found.mtime),
                     marked_late=bool(e.found.claim and e.found.claim.marked_late))
                 for i, e in enumerate(chosen))


def _read_key(path: Path, fingerprint: str) -> str | None:
    try:
        return submission_key(read_submission_file(path), fingerprint)
    except OSError:
        return None


def finished_result(out_dir: Path, name: str, key: str | None) -> SubmissionResult | None:
    """The result an earlier run wrote for ``name`` under ``key``, or ``None`` when there is
    none or it was graded under another key."""
    if key is None:
        return None
    record = out_dir / "results" / f"{name}.json"
    try:
        data = json.loads(record.read_text(encoding="utf-8"))
        if not isinstance(data, dict) or data.get("key") != key or data.get("name") != name:
            return None
        return result_from_json(data)
    except (OSError, ValueError):
        return None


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
    answers: Mapping[str, Mapping[str, object]] = {}
    try:
        run = executed()
        result = judge_submission(batch, run, source=str(job.path))
        answers = encoded_answers(run)
    except Exception as error:  # noqa: BLE001 - one submission must never stop the batch
        if is_host_fault(error):
            raise
        result = unprocessable(batch, job, error)
    return Done(job=job, key=key, result=result, answers=answers)


def read_job(batch: Batch, job: Job, fingerprint: str) -> tuple[bytes, str] | Done:
    """The bytes of one job's file and their key (that of the bytes graded); or, when the
    file cannot be read, the job's finished result saying so."""
    try:
        raw = read_submission_file(job.path)
    except OSError as error:
        return Done(job=job, key="", result=unreadable(batch, job, error))
    return raw, submission_key(raw, student_fingerprint(fingerprint, batch.variant))


def local_runner(jobs: int) -> Runner:
    """A runner grading ``jobs`` submissions at a time on this machine.

    At most ``jobs`` kernels run cells at a time (the slots of
    :func:`~rootlocus_grader.execute.notebook.execute_notebook`'s ``cell_slots``), but
    ``jobs + 1`` threads each drive one kernel: while the slots run cells, the next kernel's
    sandbox is built and its kernel started, and the last one's torn down, work that would
    otherwise leave a core idle. One more thread judges what they ran (:func:`settle`), so that
    a kernel starts its next submission while the last one is judged (judging holds no kernel,
    and the check server answers one request at a time anyway)."""

    def run(batch: Batch, pending: Sequence[Job], fingerprint: str) -> Iterator[Done]:
        slots = threading.BoundedSemaphore(max(1, jobs))
        kernels = concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs) + 1,
                                                        thread_name_prefix="grade-kernel")
        judge = concurrent.futures.ThreadPoolExecutor(max_workers=1,
                                                      thread_name_prefix="grade-judge")
        finished: queue.SimpleQueue[Done | BaseException] = queue.SimpleQueue()

        def judged(own: Batch, job: Job, key: str, executed: Callable[[], Executed]) -> None:
            try:
                finished.put(settle(own, job, key, executed))
            except BaseException as error:  # noqa: BLE001 - raised in the batch's thread
                finished.put(error)

        def executed(own: Batch, job: Job) -> None:
            try:
                read = read_job(own, job, fingerprint)
                if isinstance(read, Done):
                    finished.put(read)
                    return
                raw, key = read
                outcome = _ran(functools.partial(execute_submission, own.plan, raw,
                                                 name=job.name, cell_slots=slots))
                judge.submit(judged, own, job, key, outcome)
            except BaseException as error:  # noqa: BLE001 - raised in the batch's thread
                finished.put(error)

        try:
            for job in pending:
                kernels.submit(executed, batch.for_student(job.student_id), job)
            for _ in pending:
                done = finished.get()
                if isinstance(done, BaseException):
                    raise done
                yield done
        finally:
            # submissions not started are dropped; those running are let finish (each within
            # its notebook time limit) and then dropped as well
            kernels.shutdown(wait=True, cancel_futures=True)
            judge.shutdown(wait=True, cancel_futures=True)

    return run


def _ran(execute: Callable[[], Executed]) -> Callable[[], Executed]:
    """Run ``execute`` now; a function that returns what it returned or raises what it
    raised (for :func:`settle`, called later on another thread)."""
    try:
        value = execute()
    except Exception as error:  # noqa: BLE001 - settle decides what becomes of it
        raised = error           # ``error`` itself is unbound when the except clause ends

        def raising() -> Executed:
            raise raised
        return raising
    return lambda: value


def _host_stop(out_dir: Path, job: Job, error: OSError, finished: int,
               total: int) -> OutputDirectoryError:
    where = Path(error.filename).parent if isinstance(error.filename, str) else out_dir
    return OutputDirectoryError(
        f"cannot write the reports of {job.name!r} in {str(where)!r}: "
        f"{error.strerror or error}. The batch stopped; {finished} of {total} submissions "
        f"are finished and kept in {str(out_dir)!r}. Free space or fix the permissions, then "
        "run the same command again: finished submissions are not graded again")


def _restamp(out_dir: Path, job: Job, result: SubmissionResult, key: str) -> SubmissionResult:
    """A reused result with this run's student fields (a roster may have changed a name)."""
    stamped = job.stamp(result)
    if stamped != result:
        write_atomic(out_dir / "results" / f"{job.name}.json", result_text(stamped, key=key))
    return stamped


def _wrong_lesson(batch_lesson: Lesson, job: Job, other: str, key: str) -> Done:
    result = SubmissionResult(name=job.name, source=str(job.path), status="malformed",
                              message=wrong_lesson_message(other, batch_lesson.name),
                              questions=(), notes=(), seconds=0.0,
                              max_points=batch_lesson.max_points, attempts=0)
    return Done(job=job, key=key, result=result)


def start_servers(options: GradeOptions, *, kernels: bool) -> None:
    """Start the check server, and with ``kernels`` (and the fork backend) the fork server's
    zygote, each on a thread of its own, and return at once: both import their libraries
    for seconds, side by side and while the batch is prepared, instead of one after the
    other when first used. A server that fails to start here is started again where it is
    first used, which raises the error with its words (so none is lost by starting early).
    """
    from rootlocus_grader.judge import limited
    from rootlocus_grader.sandbox import forkserver

    starts: list[Callable[[], object]] = [limited.shared_server]
    if kernels and options.backend == "fork" and options.sandbox != "container":
        starts.append(forkserver.shared_server)
    for start in starts:
        threading.Thread(target=_quietly, args=(start,), name="grade-server-start",
                         daemon=True).start()


def _quietly(start: Callable[[], object]) -> None:
    with contextlib.suppress(SandboxSetupError, LimitedServerError, OSError):
        start()


def lesson_state(lesson: Lesson, policy: LatePolicy | None) -> GradebookState:
    """What ``OUT/lesson.json`` records for ``lesson``."""
    return GradebookState(lesson.name, lesson.title,
                          tuple((q.id, float(q.points)) for q in lesson.questions), policy)


def run_batch(lesson: Lesson, entries: Sequence[Entry], out_dir: Path, options: GradeOptions, *,
              runner: Runner, policy: LatePolicy | None = None, roster: Roster | None = None,
              on_done: Callable[[SubmissionResult], None] | None = None,
              on_plan: Callable[[int, int], None] | None = None, secret: str | None = None,
              reference_jobs: int = 1, local_kernels: bool = False) -> BatchOutcome:
    """Grade the submissions among ``entries`` into ``out_dir``, resuming an earlier run and
    merging into the gradebook there; write ``manifest.csv`` accounting for every entry.

    Parameters
    ----------
    lesson
        The lesson.
    entries
        Every file found, with whose it is and whether it is graded
        (:func:`rootlocus_grader.run.manifest.assign`).
    out_dir
        The output directory (reports, gradebook, private reference cache).
    options
        How to run notebooks.
    runner
        Where submissions run (:func:`local_runner` or a Dask runner).
    policy
        A late policy to record (``None`` keeps the one recorded, if any).
    roster
        The class roster, kept in ``out_dir`` for exports.
    on_done
        Called with each result finished in this run, once its reports are written.
    on_plan
        Called once before grading with (submissions to grade, submissions reused).
    secret
        The course secret (:mod:`rootlocus_grader.author.secret`), needed with ``roster`` for
        a lesson whose spec has a ``[variants]`` table: each submission is then graded for its
        student's own airplane, and copied values are looked for over the class.
    reference_jobs
        Variants whose references are computed at a time.
    local_kernels
        True when ``runner`` runs the kernels in this process (:func:`local_runner`): the
        fork server then starts alongside the check server as soon as there is something to
        grade (:func:`start_servers`).

    Returns
    -------
    BatchOutcome

    Raises
    ------
    GradebookLessonError
        When ``out_dir`` holds another lesson's gradebook (nothing is done).
    OutputDirectoryError
        When ``out_dir`` is unusable, too full, locked by another run, or a report cannot be
        written (finished results stay; the same call resumes).
    KernelStartError, SandboxUnavailableError, ClusterError
        When the machine or cluster cannot run kernels (finished results stay).
    """
    fingerprint = grading_fingerprint(lesson, options)
    jobs = jobs_of(entries)
    variants = class_variants_of(lesson, roster, secret, [job.student_id for job in jobs])
    if variants is not None:
        jobs = tuple(dataclasses.replace(job, airplane=variants.labels[job.student_id])
                     for job in jobs)
    fingerprints = {job.index: student_fingerprint(
        fingerprint, variants.keys[job.student_id] if variants is not None else "")
        for job in jobs}
    with output_directory(out_dir):
        state = claim_for_lesson(out_dir, lesson_state(lesson, policy),
                                 policy_given=policy is not None)
        if roster is not None:
            keep_roster(out_dir, roster)
        remove_stale_temporaries(out_dir)
        sweep_stale_cgroups()             # first: it ends what may still use the directories
        sweep_stale_work_directories()
        overrides = read_overrides(out_dir)
        headings = sibling_headings(lesson.path)
        others = {}
        for job in jobs:
            try:
                other = other_lesson(notebook_json(read_submission_file(job.path)), lesson.name,
                                     headings)
            except OSError:
                other = None
            if other is not None:
                others[job.index] = other
        keys = {job.index: _read_key(job.path, fingerprints[job.index]) for job in jobs}
        kept: dict[int, SubmissionResult] = {}
        for job in jobs:
            earlier = finished_result(out_dir, job.name, keys[job.index])
            if earlier is not None:
                kept[job.index] = _restamp(out_dir, job, earlier, keys[job.index] or "")
        pending = [job for job in jobs if job.index not in kept]
        sizes = []
        for job in pending:
            try:
                sizes.append(job.path.stat().st_size)
            except OSError:
                sizes.append(0)
        check_free_space(out_dir, sizes)
        if on_plan is not None:
            on_plan(len(pending), len(jobs) - len(pending))
        finished = len(jobs) - len(pending)

        def write(done: Done) -> None:
            nonlocal finished
            try:
                written = write_submission_reports(out_dir, done.job.stamp(done.result),
                                                   title=lesson.title, key=done.key,
                                                   overrides=overrides, policy=state.policy)
            except OSError as error:
                raise _host_stop(out_dir, done.job, error, finished, len(jobs)) from None
            kept[done.job.index] = written
            if variants is not None:
                keep_answers(out_dir, done.job.name, done.answers)
            finished += 1
            if on_done is not None:
                on_done(written)

        to_run = []
        for job in pending:
            if job.index in others:
                write(_wrong_lesson(lesson, job, others[job.index], keys[job.index] or ""))
            else:
                to_run.append(job)
        batch = None
        if to_run:
            start_servers(options, kernels=local_kernels)
        if to_run or variants is not None:
            try:
                if variants is not None:
                    batch = prepare_variant_batch(lesson, options, out_dir, variants.by_student,
                                                  jobs=reference_jobs)
                else:
                    batch = prepare_batch(lesson, options, out_dir)
            except OSError as error:
                if not is_host_fault(error):
                    raise
                if str(error.filename or "").startswith(str(out_dir)):
                    raise unusable(out_dir / CACHE_DIR, "writing the reference cache",
                                   error) from None
                raise KernelStartError(f"the lesson's solution notebook could not be run to get "
                                       f"its reference answers ({error}); check the machine's "
                                       "temporary directory and memory") from None
        if to_run:
            with contextlib.closing(runner(batch, to_run, fingerprint)) as done_jobs:
                for done in done_jobs:
                    write(done)
        statuses = {job.name: kept[job.index].status for job in jobs}
        copied: tuple[CopiedValues, ...] = ()
        try:
            if variants is not None and batch is not None:
                copied = copied_values_report(out_dir, lesson, batch, roster, jobs, statuses)
            rows = refresh(out_dir, state)
            write_atomic(out_dir / MANIFEST_FILE, manifest_csv(entries, statuses))
        except OSError as error:
            raise OutputDirectoryError(
                f"every submission is graded, but the gradebook in {str(out_dir)!r} cannot be "
                f"written ({error.strerror or error}); free space or fix the permissions, then "
                "run the same command again (nothing will be graded again)") from None
    results = tuple(kept[job.index] for job in jobs)
    return BatchOutcome(results=results, rows=rows, graded=len(pending),
                        reused=len(jobs) - len(pending), state=state, statuses=statuses,
                        other_lessons=tuple((str(job.path), others[job.index]) for job in jobs
                                            if job.index in others), copied=copied)
