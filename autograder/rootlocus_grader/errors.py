"""Exception types of ``rootlocus_grader``, all narrow subclasses of ValueError or RuntimeError.

Each message names what was wrong and what to do instead. Modules of the grader add their
own types here (append below the last class), so every error of the grader is in one place.

Examples
--------
>>> issubclass(PayloadError, GraderError) and issubclass(GraderError, ValueError)
True
"""

from __future__ import annotations


class GraderError(ValueError):
    """Base class of the grader's input errors (bad payloads, bad check specs, bad notebooks)."""


class PayloadError(GraderError):
    """A payload that came out of a student kernel is off the codec's whitelist or over a limit.

    Decoding never runs code, so this only ever means "this answer cannot be read"; the grader
    records it on the question's result and goes on.
    """


class SpecError(GraderError):
    """A lesson's check spec (``NAME.checks.toml``) is invalid; the message names file, question and key."""


class NotInKernelError(RuntimeError):
    """A function meant to run inside an IPython kernel (``kernel.snapshot``) was called outside one."""


# Further error types of the grader are appended below this line.


class ReferenceValueError(GraderError):
    """A reference value (from the solution notebook) does not fit its question's check."""


class LessonError(GraderError):
    """A lesson notebook is unusable for release or grading (missing file, bad solution regions,
    answer cells that do not match the check spec); the message names the cell and the fix."""


class ReleaseError(GraderError):
    """The solution notebook does not score full marks through the grading path, so no student
    version was written; the message lists the questions that fell short and why."""


class MalformedSubmissionError(GraderError):
    """A submission is not a readable Jupyter notebook for a Python kernel (the message is meant
    for the student: what is wrong with the file and how to hand in a good one)."""


class SubmissionPathError(GraderError):
    """A submission path given on the command line does not exist or holds no notebook."""


class RosterError(GraderError):
    """A class roster given with ``--roster`` cannot be used (missing file, missing columns, an
    empty or repeated student id ...); the message names the line and the column to fix."""


class GradebookLessonError(GraderError):
    """An output directory holds the gradebook of another lesson than the one being graded or
    exported; the message names both lessons."""


class OverrideError(GraderError):
    """An instructor's override names an unknown output directory, student or question, or
    points out of range; the message says what is known."""


class SandboxUnavailableError(RuntimeError):
    """Bubblewrap is missing, so student code cannot be run sandboxed; the message says how to
    install it or how to opt out explicitly with ``--sandbox none``."""


class KernelStartError(RuntimeError):
    """The grader could not start a kernel at all (for the reference run of a solution notebook,
    where no submission is to blame); the message carries the kernel's own last words."""


class OutputDirectoryError(RuntimeError):
    """The grading output directory cannot take the batch's reports (it cannot be created, is
    not writable, is full, or another grading run is writing to it); the message names the
    directory and says what to do. Finished results are kept and the same command resumes."""


class ClusterError(RuntimeError):
    """The Dask cluster given with ``--dask`` cannot be used (``distributed`` is not installed,
    the scheduler does not answer, or its workers failed); the message says what to do."""


class CgroupUnavailableError(RuntimeError):
    """Per-submission cgroups (v2, or v1 ``pids`` and ``memory``) cannot be used, so the grader
    cannot cap a submission's processes and memory as a whole; raised where that is required (in
    CI), elsewhere a warning is given. The message says what is missing and how to provide it."""


class SandboxSetupError(SandboxUnavailableError):
    """The fork server could not build a submission's sandbox (a namespace, mount or privilege
    call failed, or its zygote process is gone); the message names the call and the reason and
    says how to fall back to the fresh-kernel backend (``--backend fresh``)."""


class LimitedServerError(RuntimeError):
    """The check server that runs the grader's time-limited sympy work
    (:mod:`rootlocus_grader.judge.limited`) could not be started or stopped answering; the message
    carries its last words and says what to do."""


class UnknownTaskError(ValueError):
    """A request to the check server named a task that its registry
    (:data:`rootlocus_grader.judge.tasks.LIMITED_TASKS`) does not hold; the message lists the tasks."""


class BundleError(GraderError):
    """A Gradescope autograder bundle cannot be built here (not a checkout of the kit, or pip
    could not build its wheel) or read (a ``bundle.json`` of another format); the message says
    what to do."""


class VariantSpecError(SpecError):
    """The ``[variants]`` table of a lesson's check spec is invalid (an unknown symbol, a range
    that is empty or not a whole number of steps, a bound that is not a number); the message
    names the file and the key."""


class IntegrityError(GraderError):
    """The inputs of an integrity report (copied values, similarity of answer cells) are
    unusable: a lesson without answer cells, a submissions folder without notebooks, a student
    without references; the message says what is missing and what to give instead."""


class SecretError(GraderError):
    """The course secret cannot be used: its file is missing, empty, too short, readable by
    other users, or would be overwritten; the message says what to do."""


class LimitError(PayloadError):
    """An answer is over one of the codec's size limits (elements, depth, a string's length, an
    integer's digits): raised by the one bounded count that the encoder (in the student kernel,
    which sends ``{"$too_large": message}`` instead) and the decoder share
    (:class:`rootlocus_grader.codec.bounds.Tally`); the message names the limit."""


class SubmitterError(GraderError):
    """A Gradescope submission of a lesson with an airplane per student cannot be given an
    airplane: its submitter is not on the roster the autograder was built with, or the members
    of a group have different airplanes, or Gradescope's submission metadata names nobody; the
    message is meant for the student and the instructor alike (it names nobody's airplane)."""
