"""The ``rootlocus-grader`` command: release, questions, grade, demo.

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
from typing import TextIO

from rootlocus_grader.errors import (
    ClusterError,
    GraderError,
    KernelStartError,
    OutputDirectoryError,
    SandboxUnavailableError,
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``rootlocus-grader``."""
    parser = argparse.ArgumentParser(
        prog="rootlocus-grader",
        description="Release, run and grade rootlocus-kit lesson notebooks.")
    commands = parser.add_subparsers(dest="command", required=True)

    release = commands.add_parser("release", help="write the student notebook of a lesson")
    release.add_argument("lesson", type=Path, help="the instructor's LESSON.ipynb")
    release.add_argument("--out", type=Path, required=True, help="directory for the student copy")
    _add_run_options(release, cell=_DEFAULT_LIMITS["cell_timeout"],
                     notebook=_DEFAULT_LIMITS["notebook_timeout"])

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

    commands.add_parser("doctor", help="say what this host offers the sandbox and what to "
                                       "do to get the rest")
    demo = commands.add_parser("demo", help="release a lesson and grade sample submissions")
    demo.add_argument("--out", type=Path, default=None,
                      help="directory for everything the demo writes (default: a new temporary one)")
    demo.add_argument("--lesson", type=Path, default=None,
                      help="lesson to demonstrate (default: the kit's demo lesson)")
    demo.add_argument("--jobs", type=_positive_int, default=2, metavar="N")
    _add_run_options(demo, cell=5.0, notebook=60.0)
    return parser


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
    """A progress bar on stderr, drawn only when stderr is a terminal."""

    def __init__(self, stream: TextIO) -> None:
        self.total, self.done, self.stream = 0, 0, stream
        self.active = False
        self.lock = threading.Lock()

    def start(self, total: int) -> None:
        with self.lock:
            self.total, self.done = total, 0
            self.active = self.stream.isatty() and total > 0

    def step(self, name: str) -> None:
        with self.lock:
            self.done += 1
            if self.active:
                width = 30
                filled = width * self.done // self.total
                self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] "
                                  f"{self.done}/{self.total} {name[:30]:<30}")
                self.stream.flush()

    def close(self) -> None:
        if self.active:
            self.stream.write("\n")
            self.stream.flush()


def _grade(lesson_path: Path, submissions: Sequence[Path], out: Path,  # type: ignore[no-untyped-def]
           options, stdout: TextIO, stderr: TextIO, *, jobs: int = 1, dask: str | None = None):
    from rootlocus_grader.run.batch import local_runner, run_batch
    from rootlocus_grader.run.pipeline import load_lesson, submission_paths
    from rootlocus_grader.report.writers import summary_line

    lesson = load_lesson(lesson_path)
    paths = submission_paths(submissions)
    if dask is not None:
        from rootlocus_grader.run.cluster import dask_runner

        runner = dask_runner(dask)
    else:
        runner = local_runner(jobs)
    progress = _Progress(stderr)
    try:
        outcome = run_batch(lesson, paths, out, options, runner=runner,
                            on_done=lambda result: progress.step(result.name),
                            on_plan=lambda pending, _reused: progress.start(pending))
    finally:
        progress.close()
    print(f"{summary_line(outcome.results, reused=outcome.reused)}; reports in {out}",
          file=stdout)
    return lesson, list(outcome.results)


def _demo(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    import nbformat

    from rootlocus_grader.run.pipeline import load_lesson, release_lesson
    from rootlocus_grader.report.writers import gradebook_table, write_atomic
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
    lesson, results = _grade(lesson.path, paths, grading, options, stdout, stderr,
                             jobs=args.jobs)
    print(gradebook_table(results, lesson.question_ids), file=stdout)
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
            from rootlocus_grader.run.pipeline import load_lesson, release_lesson

            lesson = load_lesson(args.lesson)
            path = release_lesson(lesson, args.out, _options(args))
            print(f"released {path}", file=stdout)
            return 0
        if args.command == "doctor":
            return _doctor(stdout)
        if args.command == "grade":
            _grade(args.lesson, args.submissions, args.out, _options(args), stdout, stderr,
                   jobs=args.jobs, dask=args.dask)
            return 0
        return _demo(args, stdout, stderr)
    except (GraderError, SandboxUnavailableError, KernelStartError, OutputDirectoryError,
            ClusterError) as error:
        print(f"rootlocus-grader: error: {error}", file=stderr)
        return 1
    except KeyboardInterrupt:
        print("rootlocus-grader: interrupted; the finished submissions are kept, and running "
              "the same command again grades the rest", file=stderr)
        return 130
