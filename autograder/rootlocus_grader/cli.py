"""The ``rootlocus-grader`` command: release, secret, validate, questions, grade, override,
export, gradescope, similarity, demo.

Exit status 0 when the job ran (whatever the submissions did), 1 for an instructor's mistake
(unknown lesson, missing submission path, no sandbox, a solution that does not score full
marks) or a fault of the machine (an output directory that cannot be written or is full, a
kernel that cannot be started, an unreachable Dask cluster: finished results are kept and the
same command resumes), 2 for bad flags.

Examples
--------
>>> parser = build_parser()
>>> args = parser.parse_args(["grade", "m.ipynb", "a.ipynb", "--out", "o", "--jobs", "2"])
>>> args.jobs, args.sandbox, args.cell_timeout, args.dask, args.figures
(2, 'bwrap', 60.0, None, False)
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from rootlocus_grader.errors import (
    ClusterError,
    GraderError,
    KernelStartError,
    OutputDirectoryError,
    OverrideError,
    SandboxUnavailableError,
    SubmissionPathError,
)

_DEFAULT_LIMITS = {"cell_timeout": 60.0, "notebook_timeout": 300.0, "memory": 2048}


def _positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, not {text}")
    return value


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive whole number, not {text}")
    return value


def _add_run_options(parser: argparse.ArgumentParser, *, cell: float, notebook: float) -> None:
    parser.add_argument("--cell-timeout", type=_positive_float, default=cell, metavar="S",
                        help=f"seconds one cell may run (default {cell:g})")
    parser.add_argument("--notebook-timeout", type=_positive_float, default=notebook,
                        metavar="S", help=f"seconds a whole notebook may run (default {notebook:g})")
    parser.add_argument("--memory", type=_positive_int, default=_DEFAULT_LIMITS["memory"],
                        metavar="MB", help="address-space limit of each kernel process, MiB "
                                           f"(default {_DEFAULT_LIMITS['memory']})")
    parser.add_argument("--sandbox", choices=("bwrap", "container", "none"), default="bwrap",
                        help="run kernels sandboxed (default); 'container': inside a container "
                             "that grades one submission (Gradescope), no namespaces, rlimits "
                             "only, as uid 65534 when run as root; or unconfined ('none': only "
                             "for submissions you trust)")
    parser.add_argument("--backend", choices=("fork", "fresh"), default="fork",
                        help="'fork' (default): kernels forked from a process that has imported "
                             "the course stack, each in a sandbox of its own; 'fresh': a new "
                             "kernel process each, sandboxed by bubblewrap")
    parser.add_argument("--figures", action="store_true",
                        help="draw the figures notebooks display as PNG images in the executed "
                             "notebooks (off by default: nothing is graded from a picture, locus "
                             "figures are graded from their plotted data, and drawing costs about "
                             "a second or two per notebook; without it a figure shows as its text, "
                             "such as '<Figure size 640x480 with 1 Axes>')")


def _percent(text: str) -> float:
    value = float(text)
    if not 0 <= value <= 100:
        raise argparse.ArgumentTypeError(f"must be a percentage between 0 and 100, not {text}")
    return value


def _add_secret_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--secret", type=Path, default=None, metavar="FILE",
                        help="the course secret file (made by rootlocus-grader secret), for "
                             "lessons whose airplane differs from student to student")


def _add_class_options(grade: argparse.ArgumentParser) -> None:
    grade.add_argument("--roster", type=Path, default=None, metavar="ROSTER.csv",
                       help="the class roster (CSV with columns student_id, name, email, "
                            "section, optionally canvas_id): submissions are matched to its "
                            "students, and files of anyone else are skipped")
    grade.add_argument("--due", default=None, metavar="ISO-DATETIME",
                       help="when the lesson was due (e.g. 2026-03-01T23:59+01:00); with "
                            "--late-penalty, later submissions lose points (file times, and "
                            "Canvas's LATE marker, tell when they were handed in)")
    grade.add_argument("--late-penalty", type=_percent, default=None, metavar="PERCENT",
                       help="percent of the points lost per started day late (needs --due)")
    _add_secret_option(grade)


def _add_override_command(commands: Any) -> None:
    override = commands.add_parser(
        "override", help="set the points of one question of one student by hand")
    override.add_argument("out", type=Path, help="the --out directory of grade")
    override.add_argument("student", help="the student id (as in grades.csv)")
    override.add_argument("question", help="the question id (as in grades.csv)")
    override.add_argument("--points", type=float, required=True, metavar="P",
                          help="the points given for the question")
    override.add_argument("--comment", default="", metavar="TEXT",
                          help="why, shown to the student")


def _add_export_command(commands: Any) -> None:
    export = commands.add_parser(
        "export", help="hand back feedback per student, and write a Canvas gradebook")
    export.add_argument("out", type=Path, help="the --out directory of grade")
    export.add_argument("--canvas", type=Path, default=None, metavar="CANVAS.csv",
                        help="write a gradebook file Canvas can import (Grades > Import)")
    export.add_argument("--assignment", default=None, metavar="NAME",
                        help="the Canvas assignment column, e.g. 'Lesson 2 (1234)' to update "
                             "the assignment with Canvas id 1234 (default: the lesson's title)")
def _add_validate_parser(commands: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    validate = commands.add_parser(
        "validate", help="find a lesson's metadata, marker and spec mistakes without running it")
    validate.add_argument("lessons", type=Path, nargs="+", help="the instructor's LESSON.ipynb")


def _add_gradescope_parser(commands: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    gradescope = commands.add_parser(
        "gradescope", help="write a Gradescope autograder bundle (setup.sh, run_autograder)")
    gradescope.add_argument("lesson", type=Path, help="the instructor's LESSON.ipynb")
    gradescope.add_argument("--out", type=Path, required=True, metavar="ZIP",
                            help="the bundle to write, e.g. autograder.zip")
    gradescope.add_argument("--roster", type=Path, default=None, metavar="ROSTER.csv",
                            help="for a lesson whose airplane differs from student to student "
                                 "([variants] in its check spec): the class roster the "
                                 "notebooks were released to (needs --secret); the bundle "
                                 "holds every student's airplane, never the secret")
    _add_secret_option(gradescope)
    gradescope.add_argument("--cache", type=Path, default=None, metavar="GRADE_OUT",
                            help="a grade --out directory whose private reference cache is "
                                 "used and filled (as release --cache)")
    gradescope.add_argument("--jobs", type=_positive_int, default=1, metavar="N",
                            help="solutions run at a time, one per airplane (default 1)")
    _add_run_options(gradescope, cell=_DEFAULT_LIMITS["cell_timeout"],
                     notebook=_DEFAULT_LIMITS["notebook_timeout"])


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``rootlocus-grader``."""
    parser = argparse.ArgumentParser(
        prog="rootlocus-grader",
        description="Release, run and grade rootlocus-kit lesson notebooks.")
    commands = parser.add_subparsers(dest="command", required=True)

    release = commands.add_parser("release", help="write the student notebook of lessons")
    release.add_argument("lessons", type=Path, nargs="+", help="the instructor's LESSON.ipynb")
    release.add_argument("--out", type=Path, required=True, help="directory for the student copy")
    release.add_argument("--roster", type=Path, default=None, metavar="ROSTER.csv",
                         help="for a lesson whose airplane differs from student to student "
                              "([variants] in its check spec): write one notebook per roster "
                              "student, OUT/LESSON/STUDENT.ipynb (needs --secret)")
    _add_secret_option(release)
    release.add_argument("--cache", type=Path, default=None, metavar="GRADE_OUT",
                         help="the --out directory grade will use: the references computed "
                              "for each airplane are kept in its private cache, so grading "
                              "does not compute them again (never the release directory)")
    release.add_argument("--jobs", type=_positive_int, default=1, metavar="N",
                         help="solutions run at a time, one per airplane (default 1)")
    _add_run_options(release, cell=_DEFAULT_LIMITS["cell_timeout"],
                     notebook=_DEFAULT_LIMITS["notebook_timeout"])
    secret = commands.add_parser("secret", help="make a new course secret (the key every "
                                                "student's airplane is drawn from)")
    secret.add_argument("--out", type=Path, required=True, metavar="FILE",
                        help="the file to write (mode 0600; an existing file is never "
                             "overwritten), e.g. course.secret; keep it from students")

    _add_validate_parser(commands)
    _add_gradescope_parser(commands)
    questions = commands.add_parser("questions", help="list a lesson's questions")
    questions.add_argument("lesson", type=Path)
    questions.add_argument("--json", action="store_true", help="print JSON")

    grade = commands.add_parser("grade", help="grade submissions of a lesson")
    grade.add_argument("lesson", type=Path)
    grade.add_argument("submissions", type=Path, nargs="+",
                       help="submitted notebooks, or directories of them")
    grade.add_argument("--out", type=Path, required=True,
                       help="directory for the reports; running the same command again resumes "
                            "an interrupted batch there, grading only new or changed submissions")
    where = grade.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=_positive_int, default=1, metavar="N",
                       help="submissions graded at a time on this machine (default 1)")
    where.add_argument("--dask", default=None, metavar="SCHEDULER_ADDRESS",
                       help="run the submissions on the Dask cluster of this scheduler "
                            "(needs the 'dask' extra); reports are written here")
    _add_run_options(grade, cell=_DEFAULT_LIMITS["cell_timeout"],
                     notebook=_DEFAULT_LIMITS["notebook_timeout"])
    _add_class_options(grade)
    _add_override_command(commands)
    _add_export_command(commands)

    commands.add_parser("doctor", help="say what this host offers the sandbox and what to "
                                       "do to get the rest")
    demo = commands.add_parser("demo", help="release a lesson and grade sample submissions")
    demo.add_argument("--out", type=Path, default=None,
                      help="directory for everything the demo writes (default: a new temporary one)")
    demo.add_argument("--lesson", type=Path, default=None,
                      help="lesson to demonstrate (default: the kit's demo lesson)")
    demo.add_argument("--jobs", type=_positive_int, default=2, metavar="N")
    _add_run_options(demo, cell=5.0, notebook=60.0)
    _add_similarity(commands)
    return parser


def _share(text: str) -> float:
    value = float(text)
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be a share in (0, 1], not {text}")
    return value


def _add_similarity(commands) -> None:  # type: ignore[no-untyped-def]
    from rootlocus_grader.integrity.similarity import THRESHOLD

    similarity = commands.add_parser(
        "similarity", help="rank pairs of a class's submissions by similar answer code "
                           "(a report for the instructor)")
    similarity.add_argument("lesson", type=Path, help="the instructor's LESSON.ipynb")
    similarity.add_argument("submissions", type=Path, help="the folder of submitted notebooks")
    similarity.add_argument("--out", type=Path, required=True,
                            help="directory for similarity.html and similarity.json")
    similarity.add_argument("--threshold", type=_share, default=THRESHOLD, metavar="SCORE",
                            help=f"flag pairs scoring at least this (default {THRESHOLD:g})")
    similarity.add_argument("--roster", type=Path, default=None, metavar="ROSTER.csv",
                            help="name students by the class roster, as grade finds them "
                                 "(files of anyone not on it are skipped)")


def _similarity(args: argparse.Namespace, stdout: TextIO) -> int:
    from rootlocus_grader.integrity.classroom import similarity_job

    from rootlocus_grader.run.roster import read_roster

    roster = read_roster(args.roster) if args.roster is not None else None
    job = similarity_job(args.lesson, args.submissions, args.out, threshold=args.threshold,
                         roster=roster)
    flagged = job.report.flagged
    print(f"compared {len(job.report.documents)} submissions ({len(job.skipped)} skipped); "
          f"{len(flagged)} of {len(job.report.pairs)} pairs score {args.threshold:g} or more",
          file=stdout)
    for pair in flagged[:20]:
        print(f"  {pair.score:.2f}  {pair.first}  {pair.second}", file=stdout)
    print(f"report: {job.html}", file=stdout)
    return 0


def _options(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from rootlocus_grader.run.pipeline import GradeOptions
    from rootlocus_grader.sandbox.plan import (
        CONTAINER_UID,
        ResourceLimits,
        container_user,
        find_bwrap,
        python_roots,
        require_reachable,
    )

    if args.sandbox == "container" and container_user() is not None:
        require_reachable(python_roots(), CONTAINER_UID)
    if args.sandbox == "bwrap":
        _require_user_namespaces()
        if args.backend == "fresh":
            find_bwrap()
    limits = ResourceLimits(cell_timeout=args.cell_timeout,
                            notebook_timeout=args.notebook_timeout, memory_mb=args.memory)
    return GradeOptions(sandbox=args.sandbox, limits=limits, backend=args.backend,
                        figures=args.figures)


def _require_user_namespaces() -> None:
    """Raise a clear error when this host refuses the user namespaces the sandbox is built of."""
    from rootlocus_grader.sandbox import linux
    from rootlocus_grader.sandbox.host import CONTAINER_ADVICE, user_namespace_errno

    number = user_namespace_errno()
    if number:
        raise SandboxUnavailableError(f"the sandbox cannot be built: {linux.refusal_words(number)}"
                                      f"; {CONTAINER_ADVICE}")


def _doctor(stdout: TextIO) -> int:
    """Print what this host offers the sandbox (``rootlocus-grader doctor``)."""
    from rootlocus_grader.sandbox.host import report

    findings = report()
    for finding in findings:
        print(finding.line(), file=stdout)
    by = {finding.topic: finding.ok for finding in findings}
    if by["per-submission cgroups"]:
        verdict = "memory, processes (and on cgroup v2 CPU) capped per submission by a cgroup"
    elif by["rlimits"]:
        verdict = ("no cgroup: memory capped per process and processes by rlimit only, files by "
                   "the sandbox's size-capped tmpfs")
    else:
        verdict = "no cgroup and no process cap: memory capped per process by rlimit only"
    if not by["user namespaces"]:
        verdict += "; no sandbox can be built here (see user namespaces above)"
    print(f"grading here: {verdict}", file=stdout)
    return 0


class _Progress:
    """A tqdm progress bar on ``stream`` (counts, rate and ETA), silent unless it is a terminal."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.bar: Any = None

    def start(self, total: int, reused: int) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=total, file=self.stream, unit="notebook", desc="grading",
                        disable=not self.stream.isatty() or total == 0, dynamic_ncols=True,
                        postfix=f"{reused} reused" if reused else None)

    def step(self, name: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(name[:30], refresh=False)
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _policy(due: str | None, penalty: float | None):  # type: ignore[no-untyped-def]
    from rootlocus_grader.report.late import LatePolicy, parse_due

    if due is None and penalty is None:
        return None
    if due is None or penalty is None:
        raise GraderError("--due and --late-penalty go together: give both (or neither)")
    return LatePolicy(parse_due(due), penalty)


def _grade(lesson_path: Path, submissions: Sequence[Path], out: Path,  # type: ignore[no-untyped-def]
           options, stdout: TextIO, stderr: TextIO, *, jobs: int = 1, dask: str | None = None,
           roster_path: Path | None = None, due: str | None = None,
           late_penalty: float | None = None, secret_path: Path | None = None):
    from rootlocus_grader.report.gradebook import summary_line
    from rootlocus_grader.run.batch import local_runner, run_batch
    from rootlocus_grader.run.layouts import collect
    from rootlocus_grader.run.manifest import assign, files_line
    from rootlocus_grader.run.pipeline import load_lesson
    from rootlocus_grader.run.roster import read_roster

    from rootlocus_grader.author.secret import read_secret

    lesson = load_lesson(lesson_path)
    roster = read_roster(roster_path) if roster_path is not None else None
    secret = read_secret(secret_path) if secret_path is not None else None
    policy = _policy(due, late_penalty)
    found = collect(submissions)
    if not found:
        raise SubmissionPathError(f"no file found under {', '.join(map(str, submissions))}; "
                                  "give submission notebooks or directories of them")
    entries = assign(found, roster, lesson.path.name)
    if dask is not None:
        from rootlocus_grader.run.cluster import dask_runner

        runner = dask_runner(dask)
    else:
        runner = local_runner(jobs)
    progress = _Progress(stderr)
    try:
        outcome = run_batch(lesson, entries, out, options, runner=runner, policy=policy,
                            roster=roster, on_done=lambda result: progress.step(result.name),
                            on_plan=progress.start, secret=secret,
                            reference_jobs=jobs if dask is None else 1,
                            local_kernels=dask is None)
    finally:
        progress.close()
    print(f"{summary_line(outcome.rows, reused=outcome.reused)}; reports in {out}", file=stdout)
    print(files_line(entries, outcome.statuses) + f" (every file in {out / 'manifest.csv'})",
          file=stdout)
    if roster is not None:
        graded = {row.result.student_id for row in outcome.rows}
        absent = [s.student_id for s in roster.students if s.student_id not in graded]
        line = (f"roster: {len(roster.students)} students, {len(roster.students) - len(absent)} "
                "in the gradebook")
        if absent:
            line += (f"; nothing handed in by {', '.join(absent[:5])}"
                     + (f" and {len(absent) - 5} more" if len(absent) > 5 else ""))
        print(line, file=stdout)
    if secret is None and roster is None:
        from rootlocus_grader.author.variants import load_variants

        if load_variants(lesson.spec_path) is not None:
            print(f"{lesson.name} has a [variants] table, but no --roster and --secret were "
                  "given: graded for the nominal airplane, as released without a roster",
                  file=stdout)
    if secret is not None and (out / "integrity.html").is_file():
        from rootlocus_grader.run.variants import INTEGRITY_PAGE

        print(f"copied values: {len(outcome.copied)} submission"
              f"{'s' if len(outcome.copied) != 1 else ''} fit another student's airplane better "
              f"than their own (for the instructor only: {out / INTEGRITY_PAGE})", file=stdout)
        for finding in outcome.copied[:5]:
            print(f"  {finding.student} fits the airplane of {', '.join(finding.source_ids)} "
                  f"({finding.fits_source} of {finding.compared} answers)", file=stdout)
    for path, other in outcome.other_lessons[:5]:
        print(f"another lesson's notebook: {path} is lesson {other!r}, not {lesson.name!r}; "
              "not graded", file=stdout)
    if len(outcome.other_lessons) > 5:
        print(f"... and {len(outcome.other_lessons) - 5} more notebooks of other lessons "
              "(see manifest.csv)", file=stdout)
    return lesson, outcome


def _override(args: argparse.Namespace, stdout: TextIO) -> int:
    import datetime as dt
    import math

    from rootlocus_grader.report.files import write_atomic
    from rootlocus_grader.report.gradebook import number
    from rootlocus_grader.report.outputs import read_results
    from rootlocus_grader.report.overrides import (OVERRIDES_FILE, Override, overrides_csv,
                                                   with_override)
    from rootlocus_grader.run.outdir import output_directory, read_overrides, refresh, require_state

    state = require_state(args.out)
    points = dict(state.questions)
    if args.question not in points:
        raise OverrideError(f"lesson {state.lesson!r} has no question {args.question!r}; its "
                            f"questions are {', '.join(state.question_ids)}")
    if not (math.isfinite(args.points) and 0 <= args.points <= points[args.question]):
        raise OverrideError(f"--points must be between 0 and {number(points[args.question])} "
                            f"(the points of {args.question}), not {args.points:g}")
    results, _ = read_results(args.out)
    match = [r for r in results if args.student in (r.student_id, r.name)]
    if not match:
        known = ", ".join(sorted(r.student_id for r in results)[:10])
        raise OverrideError(f"no student {args.student!r} is graded in {str(args.out)!r} "
                            f"({len(results)} are{': ' + known if known else ''}"
                            f"{', ...' if len(results) > 10 else ''}); give a student id as "
                            "in grades.csv")
    student = match[0]
    was = next((q.points for q in student.questions if q.question_id == args.question), 0.0)
    new = Override(student.student_id, args.question, float(args.points), args.comment,
                   dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"))
    with output_directory(args.out):
        write_atomic(args.out / OVERRIDES_FILE,
                     overrides_csv(with_override(read_overrides(args.out), new)))
        refresh(args.out, state)
    print(f"override: {args.question} of {student.student_id} is {number(new.points)} points "
          f"(the grader gave {number(was)}); grades.csv, the feedback page and the Gradescope "
          f"file are updated (kept in {args.out / OVERRIDES_FILE})", file=stdout)
    return 0


def _export(args: argparse.Namespace, stdout: TextIO) -> int:
    from rootlocus_grader.run.export import HANDBACK_DIR, write_canvas, write_handback
    from rootlocus_grader.run.outdir import output_directory, refresh, require_state

    state = require_state(args.out)
    with output_directory(args.out):
        rows = refresh(args.out, state)
        count = write_handback(args.out, rows, state)
        print(f"handback: {count} student folder{'s' if count != 1 else ''} in "
              f"{args.out / HANDBACK_DIR} (feedback.html and the executed notebook, scrubbed)",
              file=stdout)
        if args.canvas is not None:
            write_canvas(args.out, rows, state, args.canvas, assignment=args.assignment)
            print(f"canvas: {len(rows)} students in {args.canvas} (Grades > Import in Canvas)",
                  file=stdout)
    return 0


def _demo(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    import nbformat

    from rootlocus_grader.run.pipeline import load_lesson, release_lesson
    from rootlocus_grader.report.files import write_atomic
    from rootlocus_grader.report.gradebook import gradebook_table
    from rootlocus_grader.author.samples import build_samples

    options = _options(args)
    lesson_path = args.lesson if args.lesson is not None else demo_lesson()
    out = args.out if args.out is not None else Path(tempfile.mkdtemp(prefix="rootlocus-demo-"))
    grading = out / "grading"
    lesson = load_lesson(lesson_path)
    released_path = release_lesson(lesson, out / "release", options, cache_dir=grading)
    print(f"released {released_path}", file=stdout)
    released = nbformat.read(str(released_path), as_version=4)
    samples = build_samples(lesson.notebook, released, lesson.answers, lesson_path=lesson.path,
                            spec_path=lesson.spec_path)
    paths = []
    for name, notebook in samples.items():
        path = out / "submissions" / f"{name}.ipynb"
        write_atomic(path, nbformat.writes(notebook))
        paths.append(path)
    lesson, outcome = _grade(lesson.path, paths, grading, options, stdout, stderr,
                             jobs=args.jobs)
    print(gradebook_table(outcome.rows, lesson.question_ids), file=stdout)
    return 0


def _validate(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    """``validate``: print every problem of each lesson; exit 1 when there is any."""
    from rootlocus_grader.author.validate import validate

    found = 0
    for lesson in args.lessons:
        problems = validate(lesson)
        found += len(problems)
        for problem in problems:
            print(f"{problem}", file=stderr)
        if not problems:
            print(f"{lesson}: no problems found", file=stdout)
    if found:
        print(f"rootlocus-grader: {found} problem{'s' if found != 1 else ''} found; fix "
              "them and run validate again (docs/authoring.md explains each part)", file=stderr)
        return 1
    return 0


def _release(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    """``release``: validate each lesson, prove its solution scores 100 %, write the student
    notebook; a progress bar on stderr when it is a terminal."""
    from tqdm import tqdm

    from rootlocus_grader.author.validate import require_valid
    from rootlocus_grader.run.pipeline import load_lesson, release_lesson

    for path in args.lessons:
        require_valid(path)
    options = _options(args)
    if args.roster is not None or args.secret is not None:
        return _release_class(args, options, stdout, stderr)
    from rootlocus_grader.author.variants import load_variants

    for path in args.lessons:
        lesson = load_lesson(path)
        if load_variants(lesson.spec_path) is not None:
            print(f"{lesson.name}: its check spec has a [variants] table, but no --roster and "
                  "--secret were given, so this is one notebook of the nominal airplane (for "
                  "practice); release with --roster ROSTER.csv --secret FILE to give every "
                  "student an airplane of their own", file=stdout)
    bar = tqdm(total=len(args.lessons), desc="release", unit="lesson", file=stderr,
               disable=not stderr.isatty(), bar_format="{desc}: {n}/{total} lessons |{bar}| "
               "{elapsed}<{remaining} {postfix}")
    ticking = threading.Event()

    def tick() -> None:          # keep the elapsed time moving while a solution runs
        while not ticking.wait(1.0):
            bar.refresh()

    if not bar.disable:
        threading.Thread(target=tick, name="release-progress", daemon=True).start()
    try:
        for path in args.lessons:
            bar.set_postfix_str(f"{path.name}: running the solution")
            written = release_lesson(load_lesson(path), args.out, options)
            bar.set_postfix_str(f"{path.name}: released", refresh=False)
            bar.update(1)
            bar.write(f"released {written}", file=stdout)
    finally:
        ticking.set()
        bar.close()
    return 0


def _release_class(args: argparse.Namespace, options: Any, stdout: TextIO,
                   stderr: TextIO) -> int:
    """``release --roster --secret``: one notebook per student for lessons with variants, one
    notebook (with a line saying so) for the others."""
    from tqdm import tqdm

    from rootlocus_grader.author.secret import read_secret
    from rootlocus_grader.author.variants import load_variants
    from rootlocus_grader.run.pipeline import load_lesson, release_class, release_lesson
    from rootlocus_grader.run.roster import read_roster

    if args.roster is None or args.secret is None:
        raise GraderError("--roster and --secret go together: give both (a release per student "
                          "draws each roster student's airplane from the course secret)")
    roster = read_roster(args.roster)
    secret = read_secret(args.secret)
    for path in args.lessons:
        lesson = load_lesson(path)
        if load_variants(lesson.spec_path) is None:
            written = release_lesson(lesson, args.out, options, cache_dir=args.cache)
            print(f"{lesson.name}: no [variants] table in its check spec, so every student gets "
                  f"the same notebook; released one notebook {written} (the roster is not "
                  "needed for it)", file=stdout)
            continue
        bar = tqdm(desc=f"{lesson.name}: airplanes", unit="airplane", file=stderr,
                   disable=not stderr.isatty())
        try:
            done = release_class(lesson, roster, secret, args.out, options,
                                 cache_dir=args.cache, jobs=args.jobs,
                                 on_airplane=lambda: bar.update(1))
        finally:
            bar.close()
        folder = args.out / lesson.name
        print(f"{lesson.name}: released {len(done.notebooks)} notebooks, one per roster student, "
              f"in {folder} ({done.variants} distinct airplanes, for each the solution scoring "
              "full marks and the blank notebook running clean); each student's airplane "
              "(the label grades.csv shows):", file=stdout)
        for student, label in done.airplanes.items():
            print(f"  {student}  {label}", file=stdout)
    return 0


def _gradescope(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    """``gradescope``: write the Gradescope autograder bundle of a lesson; for a lesson with an
    airplane per student, with every roster student's airplane and its references."""
    from rootlocus_grader.author.bundle import write_bundle
    from rootlocus_grader.author.secret import read_secret
    from rootlocus_grader.author.validate import require_valid
    from rootlocus_grader.author.variants import load_variants
    from rootlocus_grader.run.pipeline import load_lesson
    from rootlocus_grader.run.roster import read_roster

    require_valid(args.lesson)
    lesson = load_lesson(args.lesson)
    per_student = load_variants(lesson.spec_path) is not None
    if per_student and (args.roster is None or args.secret is None):
        raise GraderError(f"lesson {lesson.name!r} gives every student an airplane of their own "
                          "([variants] in its check spec), so its autograder grades each "
                          "submission for its student's airplane: give --roster ROSTER.csv and "
                          "--secret FILE (those the notebooks were released with)")
    if not per_student and (args.roster is not None or args.secret is not None):
        print(f"{lesson.name}: no [variants] table in its check spec, so every student has the "
              "same notebook and one set of references; --roster and --secret are not needed "
              "and are not used", file=stdout)
    roster = read_roster(args.roster) if per_student else None
    secret = read_secret(args.secret) if per_student else None
    written = write_bundle(lesson, args.out, _options(args), roster=roster, secret=secret,
                           jobs=args.jobs, cache_dir=args.cache, progress=stderr)
    if roster is not None:
        print(f"{lesson.name}: the bundle grades each of the {len(roster.students)} roster "
              "students for their own airplane (a submitter not on the roster gets 0 points and "
              "a message saying so)", file=stdout)
    print(f"wrote {written}: upload it as the assignment's autograder on Gradescope",
          file=stdout)
    return 0


def demo_lesson() -> Path:
    """The lesson the demo uses unless ``--lesson`` is given: the kit's lesson on Evans' rules."""
    import rootlocus_grader

    root = Path(rootlocus_grader.__file__).resolve().parents[2]
    return root / "lessons" / "02_evans_rules.ipynb"


def main(argv: Sequence[str] | None = None, *, stdout: TextIO | None = None,
         stderr: TextIO | None = None) -> int:
    """Run ``rootlocus-grader`` with ``argv``; return the exit status."""
    stdout = stdout if stdout is not None else sys.stdout
    stderr = stderr if stderr is not None else sys.stderr
    args = build_parser().parse_args(list(argv) if argv is not None else None)
    try:
        if args.command == "questions":
            from rootlocus_grader.run.pipeline import load_lesson

            lesson = load_lesson(args.lesson)
            rows = [{"id": q.id, "points": q.points, "kind": q.kind, "answers": list(q.answers)}
                    for q in lesson.questions]
            if args.json:
                print(json.dumps(rows, indent=2), file=stdout)
            else:
                for row in rows:
                    print(f"{row['id']}  {row['points']:>4} pt  {row['kind']:<11} "
                          f"{', '.join(row['answers'])}", file=stdout)
            return 0
        if args.command == "release":
            return _release(args, stdout, stderr)
        if args.command == "secret":
            from rootlocus_grader.author.secret import make_secret

            written = make_secret(args.out)
            print(f"wrote the course secret {written} (mode 0600): give it to release and grade "
                  "with --secret, keep it from students, and keep it for the whole course (every "
                  "student's airplane is drawn from it)", file=stdout)
            return 0
        if args.command == "validate":
            return _validate(args, stdout, stderr)
        if args.command == "gradescope":
            return _gradescope(args, stdout, stderr)
        if args.command == "similarity":
            return _similarity(args, stdout)
        if args.command == "doctor":
            return _doctor(stdout)
        if args.command == "grade":
            _grade(args.lesson, args.submissions, args.out, _options(args), stdout, stderr,
                   jobs=args.jobs, dask=args.dask, roster_path=args.roster, due=args.due,
                   late_penalty=args.late_penalty, secret_path=args.secret)
            return 0
        if args.command == "override":
            return _override(args, stdout)
        if args.command == "export":
            return _export(args, stdout)
        return _demo(args, stdout, stderr)
    except (GraderError, SandboxUnavailableError, KernelStartError, OutputDirectoryError,
            ClusterError) as error:
        print(f"rootlocus-grader: error: {error}", file=stderr)
        return 1
    except KeyboardInterrupt:
        print("rootlocus-grader: interrupted; the finished submissions are kept, and running "
              "the same command again grades the rest", file=stderr)
        return 130
