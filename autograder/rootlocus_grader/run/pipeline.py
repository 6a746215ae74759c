"""Grade notebooks: the pipeline sanitize -> execute -> extract -> checks -> results.

The same path serves three purposes:

- the reference answers come from running the lesson (solution) notebook through it; they
  are cached privately in the output directory, keyed by a hash of the lesson notebook, its
  check spec and the kit's version, and never written anywhere a student kernel can see;
- :func:`release_lesson` writes the student notebook only when the solution notebook scores
  full marks through it;
- :func:`grade_notebook` grades one submission in a fresh (sandboxed) kernel, in two halves
  that may run in different processes: :func:`execute_submission` (no reference value
  needed) and :func:`judge_submission` (on the instructor's side); batches are run by
  :mod:`rootlocus_grader.run.batch`.

Every failure of a submission becomes data on its :class:`~rootlocus_grader.report.records.SubmissionResult`;
only the instructor's mistakes (unknown lesson, missing paths, no sandbox) and faults of the
machine (a kernel that cannot be started at all) raise.

Examples
--------
>>> question_status([1.0, 1.0]), question_status([1.0, 0.0]), question_status([0.0])
('passed', 'partial', 'failed')
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
import secrets
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from nbformat import NotebookNode

from rootlocus_grader import codec
from rootlocus_grader.errors import (
    KernelStartError,
    LessonError,
    PayloadError,
    ReferenceValueError,
    ReleaseError,
)
from rootlocus_grader.execute.notebook import (
    Backend,
    CellRun,
    Execution,
    SandboxMode,
    derived_cell_limit,
    execute_notebook,
)
from rootlocus_grader.execute.extract import Snapshot, read_probe
from rootlocus_grader.author.release import release_notebook
from rootlocus_grader.judge.base import Problem
from rootlocus_grader.judge.bounded import FAILED_MESSAGE, JUDGE_SECONDS, LOG, Budget, judge_bounded
from rootlocus_grader.judge.question import curves, is_missing
from rootlocus_grader.report.files import write_atomic
from rootlocus_grader.report.records import (
    Curve,
    LocusPicture,
    QuestionResult,
    QuestionStatus,
    SubmissionResult,
    SubmissionStatus,
)
from rootlocus_grader.sandbox.plan import ResourceLimits
from rootlocus_grader.prepare.identify import (
    SOLUTION_NOTEBOOK_NOTE,
    is_solution_notebook,
    lesson_record,
    other_lesson,
    wrong_lesson_message,
)
from rootlocus_grader.prepare.sanitize import (
    Instrumented,
    Probe,
    Sanitized,
    instrument,
    is_locked,
    read_submission,
    sanitize,
)

if TYPE_CHECKING:
    from rootlocus.variants import Variant

CACHE_DIR = ".private"
MISSING_PAYLOAD = {"$missing": True}
REVEAL_CHARS = 300


def kit_version() -> str:
    """The installed version of rootlocus-kit (part of the reference cache key)."""
    try:
        return importlib.metadata.version("rootlocus-kit")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - not installed
        return "unknown"


@dataclass(frozen=True)
class GradeOptions:
    """How to run notebooks.

    Attributes
    ----------
    sandbox
        ``"bwrap"`` (default: sandboxed), ``"container"`` (one submission per container)
        or ``"none"``.
    limits
        Time and resource limits per notebook.
    backend
        ``"fork"`` (default: kernels forked by the fork server, course stack preloaded) or
        ``"fresh"`` (a new kernel process each, sandboxed by bubblewrap).
    figures
        True to have kernels draw the figures notebooks display as PNG images in the executed
        notebooks (default False: nothing is judged from a picture, and drawing costs time).
    """

    sandbox: SandboxMode = "bwrap"
    limits: ResourceLimits = field(default_factory=ResourceLimits)
    backend: Backend = "fork"
    figures: bool = False


@dataclass(frozen=True)
class Lesson:
    """A lesson notebook and its check spec, as loaded from disk.

    Attributes
    ----------
    path
        The lesson notebook ``NAME.ipynb``.
    spec_path
        Its check spec ``NAME.checks.toml``.
    notebook
        The parsed notebook.
    spec
        The parsed check spec (``spec.load_spec``).
    """

    path: Path
    spec_path: Path
    notebook: NotebookNode = field(compare=False, repr=False)
    spec: Any = field(compare=False, repr=False)

    @property
    def name(self) -> str:
        """The lesson's name (file name without ``.ipynb``)."""
        return self.path.name.removesuffix(".ipynb")

    @property
    def title(self) -> str:
        """The lesson's title from the check spec."""
        return str(getattr(self.spec, "title", "") or self.name)

    @property
    def questions(self) -> tuple[Any, ...]:
        """The questions of the check spec, in order."""
        return tuple(self.spec.questions)

    @property
    def question_ids(self) -> tuple[str, ...]:
        """The question ids, in order."""
        return tuple(q.id for q in self.questions)

    @property
    def answers(self) -> dict[str, tuple[str, ...]]:
        """Question id -> answer variables."""
        return {q.id: tuple(q.answers) for q in self.questions}

    @property
    def reference_names(self) -> dict[str, tuple[str, ...]]:
        """Question id -> variables read from the solution notebook (answers, then the
        open-loop coefficient variables of locus questions)."""
        names = {}
        for q in self.questions:
            system = tuple(getattr(q, "system", None) or ())
            names[q.id] = tuple(q.answers) + tuple(n for n in system if n not in q.answers)
        return names

    @property
    def max_points(self) -> float:
        """Points available in the lesson."""
        return float(sum(q.points for q in self.questions))

    def fingerprint(self) -> str:
        """Hash of the lesson notebook, the check spec and the kit version."""
        digest = hashlib.sha256()
        for part in (self.path.read_bytes(), self.spec_path.read_bytes(), kit_version().encode()):
            digest.update(len(part).to_bytes(8, "big"))
            digest.update(part)
        return digest.hexdigest()


def spec_path_of(lesson_path: Path) -> Path:
    """``NAME.checks.toml`` beside ``NAME.ipynb``.

    Examples
    --------
    >>> spec_path_of(Path("lessons/modes.ipynb")).as_posix()
    'lessons/modes.checks.toml'
    """
    return lesson_path.with_name(lesson_path.name.removesuffix(".ipynb") + ".checks.toml")


def load_lesson(path: Path | str) -> Lesson:
    """Read a lesson notebook and its check spec.

    Raises
    ------
    LessonError
        When either file is missing or the notebook is unreadable.
    SpecError
        When the check spec is invalid.
    """
    from rootlocus_grader.author.spec import load_spec

    path = Path(path)
    if path.suffix != ".ipynb" or not path.is_file():
        raise LessonError(f"lesson notebook {str(path)!r} does not exist or is not an .ipynb "
                          "file; give the path of the instructor's NAME.ipynb")
    spec_path = spec_path_of(path)
    if not spec_path.is_file():
        raise LessonError(f"the lesson {str(path)!r} has no check spec: {str(spec_path)!r} is "
                          "missing; write it beside the notebook")
    try:
        notebook = read_submission(path.read_bytes())
    except ValueError as error:
        raise LessonError(f"the lesson notebook {str(path)!r} is unreadable: {error}") from None
    return Lesson(path=path, spec_path=spec_path, notebook=notebook, spec=load_spec(spec_path))


@dataclass(frozen=True)
class References:
    """The reference answers: question id -> variable -> value, as run from the solution.

    Attributes
    ----------
    encoded
        The answers as the kernel encoded them (JSON-able; what the cache stores).
    values
        The same, decoded.
    """

    encoded: Mapping[str, Mapping[str, Any]]
    values: Mapping[str, Mapping[str, Any]] = field(compare=False, repr=False)
    cell_limits: Mapping[str, float] = field(default_factory=dict)
    """``grade_id`` -> seconds allowed to each locked cell, derived from the solution's own run
    (:func:`~rootlocus_grader.execute.notebook.derived_cell_limit`)."""
    read: dict[str, list[Any]] = field(default_factory=dict, compare=False, repr=False)
    """Question id -> its references as its comparator read them (filled on first use)."""

    @classmethod
    def from_encoded(cls, encoded: Mapping[str, Mapping[str, Any]],
                     cell_limits: Mapping[str, float] | None = None) -> References:
        """Decode ``encoded`` (raises ``PayloadError`` for anything off the codec's whitelist)."""
        values = {qid: {name: codec.decode(obj) for name, obj in answers.items()}
                  for qid, answers in encoded.items()}
        return cls(encoded=encoded, values=values, cell_limits=dict(cell_limits or {}))


# ----------------------------------------------------------------------------- judging

def question_status(fractions: Sequence[float]) -> QuestionStatus:
    """``passed`` when every fraction is 1, ``failed`` when all are 0, else ``partial``."""
    if fractions and all(f >= 1.0 for f in fractions):
        return "passed"
    if all(f <= 0.0 for f in fractions):
        return "failed"
    return "partial"


def _checks(lesson: Lesson) -> dict[str, Any]:
    return {q.id: q.check for q in lesson.questions}


def _reference_curves(value: Any) -> tuple[Curve, ...]:
    """The curves of a reference locus answer (the solution's, trusted and decoded)."""
    return tuple(Curve(tuple(x), tuple(y)) for x, y in curves(value))


def _locus_picture(question: Any, student: Sequence[Curve],
                   refs: Mapping[str, Any]) -> LocusPicture | None:
    reference = _reference_curves(refs.get(tuple(question.answers)[-1]))
    if not reference and not student:
        return None
    return LocusPicture(reference=reference, student=tuple(student))


def _read_references(question: Any, check: Any, refs: Mapping[str, Any],
                     references: References | None) -> list[Any]:
    """The question's references read by its comparator, once per batch (cached on
    ``references``); a reference that does not fit raises ``ReferenceValueError``."""
    key = question.id
    cache = references.read if references is not None else {}
    if key not in cache:
        if question.kind == "locus":
            num_name, den_name = question.system
            raw = [{"num": refs.get(num_name), "den": refs.get(den_name),
                    "sign": int(getattr(question, "sign", 1))}]
        else:
            raw = [refs.get(name) for name in question.answers]
        read = []
        for value in raw:
            try:
                read.append(check.read_reference(value))
            except Problem as problem:
                raise ReferenceValueError(f"question {question.id!r}: the reference value is "
                                          f"unusable: {problem}") from None
        cache[key] = read
    return cache[key]


def _shown(value: Any) -> str:
    if isinstance(value, np.ndarray):
        text = np.array2string(value, precision=5, threshold=20)
    else:
        text = repr(value)
    return text if len(text) <= REVEAL_CHARS else text[:REVEAL_CHARS] + " ..."


def judge_question(question: Any, check: Any, probe: Probe | None, snapshot: Snapshot | None,
                   cells: Sequence[CellRun], refs: Mapping[str, Any],
                   tampered: str | None, *, budget: Budget | None = None,
                   references: References | None = None, context: str = "") -> QuestionResult:
    """The result of one question, from how its cells ran and what its grader cell reported.

    The answers are judged in a limited child (:func:`~rootlocus_grader.judge.bounded.judge_bounded`)
    drawing on ``budget`` (a fresh :data:`~rootlocus_grader.judge.bounded.JUDGE_SECONDS` budget
    when None); a failure of the grader on this answer makes this question ``error`` and
    nothing else. A question that ends before its answers are judged (missing, tampered, a
    cell that timed out or raised, an exception) is charged nothing and gives its reserve
    back to the questions after it.
    """
    judged = False
    try:
        judged, outcome = _judge_question(question, check, probe, snapshot, cells, refs,
                                          tampered, budget=budget, references=references,
                                          context=context)
        return outcome
    finally:
        if budget is not None and not judged:
            budget.charge(0.0)


def _judge_question(question: Any, check: Any, probe: Probe | None, snapshot: Snapshot | None,
                    cells: Sequence[CellRun], refs: Mapping[str, Any], tampered: str | None, *,
                    budget: Budget | None, references: References | None,
                    context: str) -> tuple[bool, QuestionResult]:
    """:func:`judge_question`, and whether its answers went to the judge (which charged the
    budget for them)."""
    max_points = float(question.points)
    hint = str(getattr(question, "hint", "") or "")
    reveal = bool(getattr(question, "reveal", False))

    def result(status: QuestionStatus, message: str, points: float = 0.0,
               picture: LocusPicture | None = None) -> QuestionResult:
        revealed = ""
        if reveal and status != "passed":
            revealed = "; ".join(f"{name} = {_shown(refs.get(name))}" for name in question.answers)
        return QuestionResult(question.id, points=points, max_points=max_points, status=status,
                              message=message, hint=hint, revealed=revealed, picture=picture)

    if tampered is not None:
        return False, result("tampered", tampered)
    if probe is None or snapshot is None:
        return False, result("tampered", "the answer cell of this question is not in the notebook")
    by_index = {run.index: run for run in cells}
    first_answer = min(probe.answer_indices, default=probe.cell_index)
    host = next((run for run in cells if run.cause == "host" and run.index < first_answer), None)
    if host is not None:
        return False, result("error",
                             f"not graded: {host.detail}; the instructor will grade it again")
    answer_runs = [by_index[i] for i in probe.answer_indices if i in by_index]
    for run in answer_runs:
        if run.status == "timeout":
            return False, result("timeout", f"your answer cell did not finish: {run.detail}")
        if run.status == "kernel_died":
            return False, result("kernel_died", run.detail)
        if run.status == "not_run":
            status: QuestionStatus = "timeout" if run.cause == "timeout" else "kernel_died"
            return False, result(status, f"your answer cell never ran: {run.detail}")
    probe_run = by_index.get(probe.cell_index)
    if probe_run is not None and probe_run.status in ("not_run", "kernel_died", "timeout"):
        died = probe_run.status == "kernel_died" or probe_run.cause == "kernel_died"
        return False, result("kernel_died" if died else "timeout",
                      f"the answer could not be read: {probe_run.detail}")
    for run in answer_runs:
        if run.status == "error":
            return False, result("error", f"your answer cell raised {run.detail}")
    if probe_run is not None and probe_run.status == "error":
        return False, result("tampered", "the grader's own cell after your answer failed "
                                  f"({probe_run.detail}); the notebook interfered with the grader")
    if snapshot.problem:
        return False, result("tampered", snapshot.problem)
    encoded = [snapshot.values.get(name, MISSING_PAYLOAD) for name in question.answers]
    if all(is_missing(obj) for obj in encoded):
        return False, result("missing", "not answered: " + ", ".join(
            f"{name} is still ..." for name in question.answers))
    locus = question.kind == "locus"
    wants = _read_references(question, check, refs, references)
    verdict = judge_bounded(check, locus, tuple(question.answers), encoded, wants,
                            reveal=reveal, picture=locus,
                            budget=budget if budget is not None else Budget(JUDGE_SECONDS, 1),
                            context=f"{context or 'a submission'}, question {question.id}")
    if verdict.error:
        return True, result("error", verdict.error)
    fractions = list(verdict.fractions)
    mean = sum(fractions) / len(fractions)
    picture = None
    if locus:
        picture = _locus_picture(question, [Curve(x, y) for x, y in verdict.curves], refs)
    return True, result(question_status(fractions), "; ".join(verdict.messages),
                  points=round(max_points * mean, 6), picture=picture)


def _error_result(question: Any, message: str) -> QuestionResult:
    return QuestionResult(question.id, points=0.0, max_points=float(question.points),
                          status="error", message=message,
                          hint=str(getattr(question, "hint", "") or ""))


def judge_run(lesson: Lesson, checks: Mapping[str, Any], instrumented: Instrumented,
              execution: Execution, references: References,
              tampered: Mapping[str, str], *, name: str = "") -> tuple[QuestionResult, ...]:
    """Results of every question of one executed notebook, judged within one
    :data:`~rootlocus_grader.judge.bounded.JUDGE_SECONDS` budget; a failure of the grader on
    one question makes that question ``error`` (logged) and never stops the others."""
    probes = {p.question_id: p for p in instrumented.probes}
    budget = Budget(JUDGE_SECONDS, len(lesson.questions))
    out = []
    for question in lesson.questions:
        try:
            probe = probes.get(question.id)
            snapshot = (read_probe(execution.notebook, probe, instrumented.nonce)
                        if probe is not None else None)
            out.append(judge_question(question, checks[question.id], probe, snapshot,
                                      execution.cells, references.values.get(question.id, {}),
                                      tampered.get(question.id), budget=budget,
                                      references=references, context=name))
        except ReferenceValueError as error:
            LOG.error("%s", error)
            out.append(_error_result(question, f"{error}; the instructor must fix the solution "
                                               "notebook or the check spec"))
        except Exception as error:  # noqa: BLE001 - one question's failure stays its own
            LOG.exception("the grader failed on %s, question %s", name or "a submission",
                          question.id)
            out.append(_error_result(question, f"{FAILED_MESSAGE} ({type(error).__name__})"))
    return tuple(out)


# ----------------------------------------------------------------------------- references

def _run(notebook: NotebookNode, names: Mapping[str, tuple[str, ...]], options: GradeOptions,
         file_name: str, locked_limits: Mapping[str, float] | None = None,
         cell_slots: threading.Semaphore | None = None) -> tuple[Instrumented, Execution]:
    instrumented = instrument(notebook, names, nonce=secrets.token_hex(16))
    probe_cells = frozenset(p.cell_index for p in instrumented.probes)
    execution = execute_notebook(instrumented.notebook, sandbox=options.sandbox,
                                 backend=options.backend, figures=options.figures,
                                 limits=options.limits, submission_name=file_name,
                                 probe_cells=probe_cells, locked_limits=locked_limits,
                                 cell_slots=cell_slots)
    return instrumented, execution


def measured_cell_limits(execution: Execution) -> dict[str, float]:
    """``grade_id`` -> the time limit of each locked cell, derived from how long it ran here
    (the solution's own run): ``max(30 s, 10 x)``, see
    :func:`~rootlocus_grader.execute.notebook.derived_cell_limit`.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell, new_notebook
    >>> locked = {"nbgrader": {"locked": True, "solution": False, "grade_id": "setup"}}
    >>> nb = new_notebook(cells=[new_code_cell("import rootlocus", metadata=locked)])
    >>> measured_cell_limits(Execution(nb, (CellRun(0, "ok", seconds=4.2),), 5.0))
    {'setup': 42.0}
    """
    out: dict[str, float] = {}
    for run in execution.cells:
        cell = execution.notebook.cells[run.index]
        grade_id = cell.get("metadata", {}).get("nbgrader", {}).get("grade_id")
        if is_locked(cell) and isinstance(grade_id, str):
            out[grade_id] = derived_cell_limit(run.seconds)
    return out


def run_solution(lesson: Lesson, options: GradeOptions) -> tuple[References, SubmissionResult]:
    """Run the lesson notebook itself; its answers are the references, and its grade against
    them shows whether the solution passes its own checks.

    Raises
    ------
    ReleaseError
        When an answer of the solution could not be read at all.
    """
    cleaned = sanitize(lesson.notebook, None).notebook
    instrumented, execution = _run(cleaned, lesson.reference_names, options, lesson.path.name)
    encoded: dict[str, dict[str, Any]] = {}
    problems = []
    for probe in instrumented.probes:
        snapshot = read_probe(execution.notebook, probe, instrumented.nonce)
        if snapshot.problem:
            problems.append(probe.question_id)
        encoded[probe.question_id] = {name: snapshot.values.get(name, MISSING_PAYLOAD)
                                      for name in probe.names}
    try:
        references = References.from_encoded(encoded, measured_cell_limits(execution))
    except PayloadError as error:
        raise ReleaseError(f"a reference answer of the solution notebook cannot be read back: "
                           f"{error}") from None
    questions = judge_run(lesson, _checks(lesson), instrumented, execution, references, {})
    result = SubmissionResult(name="solution", source=str(lesson.path), status="graded",
                              message="", questions=questions, notes=(),
                              seconds=execution.seconds, max_points=lesson.max_points,
                              executed=execution.notebook)
    return references, result


def require_full_marks(lesson: Lesson, solution: SubmissionResult,
                       variant: Variant | None = None) -> None:
    """Raise :class:`ReleaseError` unless the solution's grade is full marks.

    Examples
    --------
    >>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
    >>> q = QuestionResult("q1", 0.0, 2.0, "error", "your answer cell raised NameError: x", "")
    >>> require_full_marks(None, SubmissionResult("solution", "m.ipynb", "graded", "", (q,), (),
    ...                                           1.0, 2.0))
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.ReleaseError: the solution notebook m.ipynb scores 0 of 2 points through the grading path, so nothing was released; fix these questions: q1 (error: your answer cell raised NameError: x)
    """
    if solution.total >= solution.max_points:
        return
    from rootlocus_grader.report.gradebook import number as _number

    short = [f"{q.question_id} ({q.status}: {q.message})" for q in solution.questions
             if q.points < q.max_points]
    airplane = f" with the airplane {_airplane(variant)}" if variant is not None else ""
    raise ReleaseError(
        f"the solution notebook {solution.source}{airplane} scores {_number(solution.total)} of "
        f"{_number(solution.max_points)} points through the grading path, so nothing was "
        f"released; fix these questions: {'; '.join(short)}")


def _airplane(variant: Variant) -> str:
    from rootlocus.variants import decimal_text

    return ", ".join(f"{name} = {decimal_text(value)}" for name, value in variant.values)


def require_clean_run(lesson: Lesson, solution: SubmissionResult, variant: Variant) -> None:
    """Raise :class:`ReleaseError` when a cell of the solution's run for ``variant`` raised
    (a lesson's own assert or figure may hold for the nominal airplane and not for another);
    the nominal solution's clean run is the lesson tests' business."""
    executed = solution.executed
    cells = executed.cells if executed is not None else []
    for position, cell in enumerate(cells):
        errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
        if errors:
            raise ReleaseError(
                f"the solution notebook {lesson.path} with the airplane {_airplane(variant)} "
                f"does not run clean: cell {position + 1} raised {errors[0].get('ename', '')}: "
                f"{str(errors[0].get('evalue', ''))[:200]}; nothing was released. Make the "
                "cell hold for every airplane of the [variants] family, or narrow the family")


def reference_answers(lesson: Lesson, options: GradeOptions, cache_dir: Path,
                      variant: Variant | None = None) -> References:
    """The lesson's references, from the private cache in ``cache_dir`` or by running the
    solution notebook (which must score full marks).

    With ``variant``, the solution is run with that airplane in its ``flight-condition`` cell
    (:func:`~rootlocus_grader.author.variants.with_variant`), and cached under a hash of the
    lesson and the variant's values.
    """
    key = lesson.fingerprint()
    if variant is not None:
        from rootlocus_grader.author.variants import variant_key, with_variant

        digest = hashlib.sha256()
        for part in (key, variant_key(variant)):
            digest.update(part.encode() + b"\0")
        key = digest.hexdigest()
        lesson = replace(lesson, notebook=with_variant(lesson.notebook, variant))
    cache = cache_dir / CACHE_DIR / f"references-{key[:32]}.json"
    if cache.is_file():
        try:
            stored = json.loads(cache.read_text())
            if stored.get("key") == key:
                return References.from_encoded(stored["references"], stored["cell_limits"])
        except (ValueError, KeyError, TypeError):
            pass
    references, solution = run_solution(lesson, options)
    require_full_marks(lesson, solution, variant)
    if variant is not None:
        require_clean_run(lesson, solution, variant)
    cache.parent.mkdir(parents=True, exist_ok=True)
    os.chmod(cache.parent, 0o700)
    write_atomic(cache, json.dumps({"key": key, "lesson": str(lesson.path),
                                    "references": references.encoded,
                                    "cell_limits": dict(references.cell_limits)}), private=True)
    return references


def variant_references(lesson: Lesson, variants: Sequence[Variant], options: GradeOptions,
                       cache_dir: Path, *, jobs: int = 1,
                       on_done: Callable[[], None] | None = None) -> dict[str, References]:
    """The references of every distinct variant among ``variants``, by variant key
    (:func:`~rootlocus_grader.author.variants.variant_key`): each from the private cache in
    ``cache_dir`` or by running the solution with that airplane, ``jobs`` at a time (each
    run is a kernel of the fork server, as a batch's submissions are).

    Raises
    ------
    ReleaseError
        When the solution does not score full marks for some variant (the message names it);
        references already computed stay cached.
    """
    import concurrent.futures

    from rootlocus_grader.author.variants import variant_key

    distinct = {variant_key(v): v for v in variants}
    out: dict[str, References] = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = {pool.submit(reference_answers, lesson, options, cache_dir, variant): key
                   for key, variant in distinct.items()}
        try:
            for future in concurrent.futures.as_completed(futures):
                out[futures[future]] = future.result()
                if on_done is not None:
                    on_done()
        except BaseException:
            for future in futures:
                future.cancel()
            raise
    return out


def released_notebook(lesson: Lesson, references: References) -> NotebookNode:
    """The student notebook of ``lesson``, with the self-check's form hints."""
    from rootlocus_grader.author.spec import forms

    return release_notebook(lesson.notebook, lesson.answers, forms(lesson.spec, references.values),
                            name=lesson.name, title=lesson.title)


class Releases:
    """The student notebook of each airplane of a lesson with variants.

    The lesson's release (:func:`released_notebook`, whose validation is its costly part) is
    built once per distinct set of form hints (the hints come from an airplane's references
    and are the same for most), and each airplane is written into a copy of it
    (:func:`~rootlocus_grader.author.variants.with_variant`). Safe to share between threads.
    """

    def __init__(self, lesson: Lesson) -> None:
        self._lesson = lesson
        self._built: dict[str, NotebookNode] = {}
        self._lock = threading.Lock()

    def base(self, references: References) -> NotebookNode:
        """The lesson's release for an airplane whose references are ``references``, before the
        airplane is written in: one and the same object for every airplane with the same form
        hints (do not modify it)."""
        from rootlocus_grader.author.spec import forms

        key = repr(forms(self._lesson.spec, references.values))
        with self._lock:
            built = self._built.get(key)
        if built is None:
            built = released_notebook(self._lesson, references)
            with self._lock:
                built = self._built.setdefault(key, built)
        return built

    def of(self, variant: Variant, references: References) -> NotebookNode:
        """The student notebook of ``variant``, whose references are ``references``."""
        from rootlocus_grader.author.variants import with_variant

        return with_variant(self.base(references), variant)


def release_lesson(lesson: Lesson, out_dir: Path, options: GradeOptions,
                   cache_dir: Path | None = None) -> Path:
    """Write ``out_dir/<lesson>.ipynb`` if the solution scores full marks; return its path.

    Parameters
    ----------
    lesson
        The lesson.
    out_dir
        Where the student notebook goes (nothing else is written there).
    options
        How to run the solution notebook.
    cache_dir
        A grading output directory whose private reference cache may be used and filled
        (never ``out_dir``, which goes to students); ``None`` runs the solution afresh.

    Raises
    ------
    ReleaseError
        When the solution does not score full marks (nothing is written).
    """
    import nbformat

    if cache_dir is None:
        references, solution = run_solution(lesson, options)
        require_full_marks(lesson, solution)
    else:
        references = reference_answers(lesson, options, cache_dir)
    released = released_notebook(lesson, references)
    target = out_dir / lesson.path.name
    write_atomic(target, nbformat.writes(released))
    return target


def require_clean_blank(lesson: Lesson, release: StudentRelease, options: GradeOptions) -> None:
    """Execute the blank student notebook of one airplane as a student gets it (without the
    grader's cells: nothing is read from it) and raise unless every cell runs clean, the
    answers still ``...``.

    Raises
    ------
    ReleaseError
        Naming the airplane, the cell (numbered as in the student's notebook) and how it failed.
    """
    execution = execute_notebook(release.released, sandbox=options.sandbox,
                                 backend=options.backend, figures=options.figures,
                                 limits=options.limits,
                                 submission_name=f"{lesson.name}-blank.ipynb",
                                 locked_limits=release.references.cell_limits)
    failed = [cell for cell in execution.cells if cell.status not in ("ok", "skipped")]
    if failed:
        raise ReleaseError(f"the blank student notebook of {lesson.name!r} with the airplane "
                           f"{_airplane(release.variant)} does not run clean: cell "
                           f"{failed[0].index + 1} {failed[0].status} ({failed[0].detail}); "
                           "nothing was released. A cell after an answer must work while the "
                           "answer is still ...")


def release_variant(lesson: Lesson, variant: Variant, options: GradeOptions, cache_dir: Path,
                    releases: Releases) -> StudentRelease:
    """One airplane's release, proved: its references (:func:`reference_answers`: cached, or
    the solution run with this airplane, full marks and a clean run required), then its blank
    student notebook executed (:func:`require_clean_blank`), in one step.

    Raises
    ------
    ReleaseError
        When the solution or the blank fails for this airplane.
    """
    references = reference_answers(lesson, options, cache_dir, variant)
    release = StudentRelease(variant=variant, released=releases.of(variant, references),
                             references=references)
    require_clean_blank(lesson, release, options)
    return release


@dataclass(frozen=True)
class ClassRelease:
    """What a release per student wrote.

    Attributes
    ----------
    notebooks
        Student id -> the path of their notebook.
    airplanes
        Student id -> the label of their airplane
        (:func:`~rootlocus_grader.author.variants.variant_label`).
    variants
        How many distinct airplanes the class has (for each, the solution scored full marks
        and the blank notebook ran clean).
    """

    notebooks: Mapping[str, Path]
    airplanes: Mapping[str, str]
    variants: int


def release_class(lesson: Lesson, roster: Any, secret: str, out_dir: Path,
                  options: GradeOptions, *, cache_dir: Path | None = None, jobs: int = 1,
                  on_airplane: Callable[[], None] | None = None) -> ClassRelease:
    """Write one student notebook per roster student, each with the student's airplane, to
    ``out_dir/LESSON/ID.ipynb`` (``ID`` the student's report name,
    :func:`~rootlocus_grader.report.files.file_name` of the roster id).

    Airplanes are drawn in roster order (:func:`~rootlocus_grader.author.variants.draw_class`)
    and each distinct one is handed at once to ``jobs`` workers, which run its solution and
    then its blank notebook (:func:`release_variant`) while the next airplanes are drawn.
    Nothing is written unless the solution scores full marks and the blank runs clean for
    every distinct airplane of the class.

    Parameters
    ----------
    lesson
        A lesson whose check spec has a ``[variants]`` table.
    roster
        The class roster (:class:`~rootlocus_grader.run.roster.Roster`).
    secret
        The course secret (:func:`~rootlocus_grader.author.secret.read_secret`).
    out_dir
        Where the student notebooks go (nothing else is written there).
    options
        How to run notebooks.
    cache_dir
        A grading output directory whose private reference cache may be used and filled
        (never ``out_dir``); ``None`` computes the references in a temporary directory.
    jobs
        Airplanes worked on at a time (each one kernel at a time).
    on_airplane
        Called as each airplane is proved (references and blank).

    Raises
    ------
    LessonError
        If the lesson has no ``[variants]`` table or no ``flight-condition`` cell.
    ReleaseError
        When a variant's solution does not score full marks, or its blank does not run clean
        (the airplanes not started yet are dropped).
    """
    import concurrent.futures
    import tempfile

    import nbformat

    from rootlocus_grader.author.variants import (draw_class, load_variants, variant_key,
                                                  variant_label)
    from rootlocus_grader.report.files import file_name

    family = load_variants(lesson.spec_path)
    if family is None:
        raise LessonError(f"lesson {lesson.name!r} has no [variants] table in its check spec, "
                          "so every student gets the same notebook; release it without --roster")
    releases = Releases(lesson)
    keys: dict[str, str] = {}
    proved: dict[str, StudentRelease] = {}
    with tempfile.TemporaryDirectory(prefix="rootlocus-release-") as scratch:
        cache = cache_dir if cache_dir is not None else Path(scratch)
        pool = concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs))
        try:
            futures: dict[str, concurrent.futures.Future[StudentRelease]] = {}
            for student, variant in draw_class([s.student_id for s in roster.students],
                                               secret, family):
                key = keys[student] = variant_key(variant)
                if key not in futures:
                    futures[key] = pool.submit(release_variant, lesson, variant, options, cache,
                                               releases)
                for done in [k for k, f in futures.items() if f.done() and k not in proved]:
                    proved[done] = futures[done].result()
                    if on_airplane is not None:
                        on_airplane()
            waiting = {future: key for key, future in futures.items() if key not in proved}
            for future in concurrent.futures.as_completed(waiting):
                proved[waiting[future]] = future.result()
                if on_airplane is not None:
                    on_airplane()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    written = {}
    for student, key in keys.items():
        target = out_dir / lesson.name / f"{file_name(student)}.ipynb"
        write_atomic(target, nbformat.writes(proved[key].released))
        written[student] = target
    return ClassRelease(notebooks=written,
                        airplanes={student: variant_label(proved[key].variant)
                                   for student, key in keys.items()},
                        variants=len(proved))


# ----------------------------------------------------------------------------- submissions

@dataclass(frozen=True)
class RunPlan:
    """What running a submission needs, and nothing private: the released notebook, the answer
    variables of each question, and the options. It is all a worker (local thread or Dask
    worker) gets; reference values never leave the instructor's process.

    Attributes
    ----------
    released
        The student notebook as handed out (restores locked cells).
    answers
        Question id -> answer variables.
    options
        How to run notebooks.
    locked_limits
        ``grade_id`` -> seconds for each locked cell, derived from the solution's run.
    """

    released: NotebookNode = field(repr=False)
    answers: Mapping[str, tuple[str, ...]]
    options: GradeOptions
    locked_limits: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class StudentRelease:
    """One student's own release of a lesson whose airplane differs from student to student.

    Attributes
    ----------
    variant
        The student's variant.
    released
        The student notebook with the student's ``flight-condition`` cell, as released to them.
    references
        The references of that variant.
    """

    variant: Variant
    released: NotebookNode = field(repr=False)
    references: References = field(repr=False)


@dataclass(frozen=True)
class Batch:
    """What grading a batch needs, prepared once: lesson, its checks, release and references.

    For a lesson with a ``[variants]`` table, ``released`` and ``references`` are None and
    ``students`` holds each student's own release; :meth:`for_student` gives the batch of one
    student. No submission of such a lesson is ever judged against the nominal airplane.
    """

    lesson: Lesson
    released: NotebookNode | None = field(repr=False)
    references: References | None = field(repr=False)
    options: GradeOptions
    checks: Mapping[str, Any] = field(repr=False)
    students: Mapping[str, StudentRelease] = field(default_factory=dict, repr=False)
    variant: str = ""
    """The variant key of the student this batch is for (``""`` when all share one release)."""

    def for_student(self, student_id: str) -> Batch:
        """The batch of one student: their own release and references for a variant lesson,
        this batch for any other.

        Raises
        ------
        LessonError
            For a variant lesson and a student without a release (not on the roster).
        """
        if not self.students:
            return self
        own = self.students.get(student_id)
        if own is None:
            raise LessonError(f"{student_id!r} has no airplane of their own in lesson "
                              f"{self.lesson.name!r} (not on the roster); a submission of a "
                              "lesson with variants is graded only for its student's airplane")
        from rootlocus_grader.author.variants import variant_key

        return replace(self, released=own.released, references=own.references, students={},
                       variant=variant_key(own.variant))

    @property
    def plan(self) -> RunPlan:
        """The part of the batch that runs submissions (no reference value in it)."""
        if self.released is None or self.references is None:
            raise LessonError(f"lesson {self.lesson.name!r} gives every student an airplane of "
                              "their own; run each submission with for_student(student id)")
        return RunPlan(released=self.released, answers=self.lesson.answers, options=self.options,
                       locked_limits=self.references.cell_limits)


def prepare_batch(lesson: Lesson, options: GradeOptions, out_dir: Path) -> Batch:
    """Load or compute the references and build the released notebook for grading."""
    references = reference_answers(lesson, options, out_dir)
    return Batch(lesson=lesson, released=released_notebook(lesson, references),
                 references=references, options=options, checks=_checks(lesson))


def student_releases(lesson: Lesson, variants: Mapping[str, Variant], options: GradeOptions,
                     cache_dir: Path, *, jobs: int = 1,
                     on_done: Callable[[], None] | None = None) -> dict[str, StudentRelease]:
    """Each student's own release and references (student id -> :class:`StudentRelease`);
    the solution runs once per distinct variant (:func:`variant_references`) and must score
    full marks for each."""
    from rootlocus_grader.author.variants import variant_key

    references = variant_references(lesson, list(variants.values()), options, cache_dir,
                                    jobs=jobs, on_done=on_done)
    releases = Releases(lesson)
    blanks: dict[str, NotebookNode] = {}
    out = {}
    for student, variant in variants.items():
        key = variant_key(variant)
        if key not in blanks:
            blanks[key] = releases.of(variant, references[key])
        out[student] = StudentRelease(variant=variant, released=blanks[key],
                                      references=references[key])
    return out


def prepare_variant_batch(lesson: Lesson, options: GradeOptions, out_dir: Path,
                          variants: Mapping[str, Variant], *, jobs: int = 1) -> Batch:
    """The batch of a lesson with variants: every student's own release and references."""
    return Batch(lesson=lesson, released=None, references=None, options=options,
                 checks=_checks(lesson),
                 students=student_releases(lesson, variants, options, out_dir, jobs=jobs))


@dataclass(frozen=True)
class Executed:
    """One submission read, sanitized and run, not yet judged (plain data that may cross
    processes).

    Attributes
    ----------
    name
        The submission's report name.
    malformed
        Why the file is not a readable notebook, or ``""``.
    sanitized
        The cleaned submission (``None`` when malformed).
    instrumented
        The notebook with the grader's cells, as it was run (``None`` when malformed).
    execution
        How the run went (``None`` when malformed).
    attempts
        Kernels used: 2 when the first one died and the notebook was run once more.
    seconds
        Wall-clock time spent.
    """

    name: str
    malformed: str
    sanitized: Sanitized | None = field(repr=False)
    instrumented: Instrumented | None = field(repr=False)
    execution: Execution | None = field(repr=False)
    attempts: int
    seconds: float


def kernel_died(execution: Execution) -> bool:
    """True when the kernel died during the run (or never started).

    Examples
    --------
    >>> from nbformat.v4 import new_notebook
    >>> died = (CellRun(0, "ok"), CellRun(1, "not_run", "x", "kernel_died"))
    >>> kernel_died(Execution(new_notebook(), died, 1.0))
    True
    >>> kernel_died(Execution(new_notebook(), (CellRun(0, "ok"),), 1.0))
    False
    """
    return any(run.status == "kernel_died"
               or (run.status == "not_run" and run.cause == "kernel_died")
               for run in execution.cells)


def kernel_started(execution: Execution) -> bool:
    """False when no cell ran because the kernel could not be started at all (which no
    submission can cause: its code runs only once the kernel answers).

    Examples
    --------
    >>> from nbformat.v4 import new_notebook
    >>> never = (CellRun(0, "not_run", "the kernel did not start", "kernel_died"),)
    >>> kernel_started(Execution(new_notebook(), never, 1.0))
    False
    """
    ran = any(run.status in ("ok", "error", "timeout", "kernel_died") for run in execution.cells)
    return ran or not kernel_died(execution)


def execute_submission(plan: RunPlan, raw: bytes, *, name: str,
                       cell_slots: threading.Semaphore | None = None) -> Executed:
    """Read, sanitize and run one submitted file's bytes; a kernel that dies is replaced by a
    fresh one and the notebook is run once more. ``cell_slots``: see
    :func:`~rootlocus_grader.execute.notebook.execute_notebook` (its kernels run cells only in
    one of these slots).

    Raises
    ------
    KernelStartError
        When no kernel could be started for it, twice (a fault of the grader's machine, not
        of the submission; the batch stops and can be resumed).
    """
    import time

    began = time.monotonic()
    try:
        submission = read_submission(raw)
    except ValueError as error:
        return Executed(name=name, malformed=str(error), sanitized=None, instrumented=None,
                        execution=None, attempts=0, seconds=time.monotonic() - began)
    wanted = lesson_record(plan.released)
    other = other_lesson(submission, wanted[0], {}) if wanted is not None else None
    if other is not None:
        return Executed(name=name, malformed=wrong_lesson_message(other, wanted[0]), sanitized=None, instrumented=None,
                        execution=None, attempts=0, seconds=time.monotonic() - began)
    cleaned = sanitize(submission, plan.released)
    if is_solution_notebook(submission):
        cleaned = replace(cleaned, notes=(SOLUTION_NOTEBOOK_NOTE,))
    instrumented, execution = _run(cleaned.notebook, plan.answers, plan.options, f"{name}.ipynb",
                                   plan.locked_limits, cell_slots)
    attempts = 1
    if kernel_died(execution):
        instrumented, execution = _run(cleaned.notebook, plan.answers, plan.options,
                                       f"{name}.ipynb", plan.locked_limits, cell_slots)
        attempts = 2
    if not kernel_started(execution):
        detail = next((run.detail for run in execution.cells if run.status == "not_run"), "")
        raise KernelStartError(
            f"no kernel could be started for the submission {name!r}, twice ({detail}). No "
            "submission can cause that, so the batch stops here: check the machine (bwrap, free "
            "space in the temporary directory, memory), then run the same command again; "
            "finished submissions are kept and not graded again")
    return Executed(name=name, malformed="", sanitized=cleaned, instrumented=instrumented,
                    execution=execution, attempts=attempts, seconds=time.monotonic() - began)


def _retry_note(execution: Execution) -> str:
    if kernel_died(execution):
        return ("The kernel running your notebook died, so the grader ran it once more on a "
                "fresh kernel; that one died too, so what it did not reach is marked "
                "kernel_died.")
    return ("The kernel running your notebook died on the first run; this grade comes from a "
            "second run on a fresh kernel.")


def tampered_message(altered: Sequence[str]) -> str:
    """The message of a submission marked ``tampered``: that it was graded as usual, then each
    alteration :func:`~rootlocus_grader.prepare.sanitize.sanitize` found, as a sentence.

    Examples
    --------
    >>> print(tampered_message(["the locked cell 'setup' (cell 2 of your notebook) was changed; "
    ...                         "the grader ran the released version of it instead"]))
    Your notebook was changed where students may not change it, so it is marked tampered. The mark itself costs no points; the notebook was graded as usual, handled as follows. The locked cell 'setup' (cell 2 of your notebook) was changed; the grader ran the released version of it instead.
    """
    sentences = " ".join(f"{text[:1].upper()}{text[1:]}." for text in altered)
    return ("Your notebook was changed where students may not change it, so it is marked "
            "tampered. The mark itself costs no points; the notebook was graded as usual, "
            f"handled as follows. {sentences}")


def judge_submission(batch: Batch, executed: Executed, *, source: str) -> SubmissionResult:
    """The result of a run submission, judged against the references (instructor side).

    A submission whose file is not a notebook is ``malformed``; one that
    :func:`~rootlocus_grader.prepare.sanitize.sanitize` found altered where students may not alter it
    is judged like any other (points kept) and marked ``tampered``, with
    :func:`tampered_message` as its message; every other one is ``graded``.
    """
    import time

    began = time.monotonic()
    lesson = batch.lesson
    if executed.malformed or executed.sanitized is None or executed.instrumented is None \
            or executed.execution is None:
        return SubmissionResult(name=executed.name, source=source, status="malformed",
                                message=executed.malformed, questions=(), notes=(),
                                seconds=executed.seconds, max_points=lesson.max_points,
                                attempts=executed.attempts)
    questions = judge_run(lesson, batch.checks, executed.instrumented, executed.execution,
                          batch.references, executed.sanitized.tampered, name=executed.name)
    notes = tuple(executed.sanitized.notes)
    if executed.attempts > 1:
        notes += (_retry_note(executed.execution),)
    altered = executed.sanitized.altered
    status: SubmissionStatus = "tampered" if altered else "graded"
    message = tampered_message(altered) if altered else ""
    return SubmissionResult(name=executed.name, source=source, status=status, message=message,
                            questions=questions, notes=notes,
                            seconds=executed.seconds + time.monotonic() - began,
                            max_points=lesson.max_points,
                            executed=_without_probes(executed.execution.notebook,
                                                     executed.instrumented),
                            attempts=executed.attempts, limits=executed.execution.limits)


def encoded_answers(executed: Executed) -> dict[str, dict[str, Any]]:
    """A run submission's answers as its kernel encoded them: question id -> variable ->
    payload, for each question whose grader cell reported (nothing decoded or judged here)."""
    if executed.instrumented is None or executed.execution is None:
        return {}
    out: dict[str, dict[str, Any]] = {}
    for probe in executed.instrumented.probes:
        snapshot = read_probe(executed.execution.notebook, probe, executed.instrumented.nonce)
        if not snapshot.problem:
            out[probe.question_id] = {name: snapshot.values.get(name, MISSING_PAYLOAD)
                                      for name in probe.names}
    return out


def grade_notebook(batch: Batch, raw: bytes, *, name: str, source: str) -> SubmissionResult:
    """Grade one submitted file's bytes; every problem of the submission becomes data."""
    return judge_submission(batch, execute_submission(batch.plan, raw, name=name), source=source)


def _without_probes(notebook: NotebookNode, instrumented: Instrumented) -> NotebookNode:
    import copy

    ids = {p.cell_id for p in instrumented.probes}
    kept = [cell for cell in notebook.cells if cell.get("id") not in ids]
    return copy.deepcopy(NotebookNode({**notebook, "cells": kept}))  # the probes' payloads uncopied
