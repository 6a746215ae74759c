"""A class's airplanes in a batch: each student's variant, their answers kept privately, and the
instructor's copied-values report.

For a lesson whose check spec has a ``[variants]`` table, graded with the roster and the course
secret, :func:`class_variants_of` draws every student's airplane from the roster id and the
secret; no submission is then judged against the nominal airplane (a file of anyone not on the
roster is skipped). Graded with neither, such a lesson is graded for its nominal airplane, as
released without a roster (for practice). While the batch runs, each submission's
answers, as its kernel encoded them, are kept in ``OUT/.private/answers/`` (0600, like the
reference cache). Once the batch is done, :func:`copied_values_report` looks over the class for
submissions whose answers fit another student's airplane better than their own
(:mod:`rootlocus_grader.integrity.copied_values`) and writes ``OUT/integrity.html`` and
``OUT/copied_values.json`` for the instructor, naming the submission's student and every
student who has the airplane its answers fit, each with how many of those answers are
exactly the values that student handed in; nothing of it goes into a
result, a feedback page, a Gradescope file or the hand-back.

Only answers made of plain numbers (no sympy tree, polynomial object, figure or dict, at most
:data:`PLAIN_BYTES` of JSON) are compared across the class: they are judged in this process,
and their cost is bounded by their size. Symbolic answers and figures recompute for any
airplane anyway, so they say little about whose airplane a number was typed for.

Examples
--------
>>> plain_payload([1.5, {"$complex": [1.0, 2.0]}]), plain_payload({"$sympy": ["Symbol", "s"]})
(True, False)
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rootlocus.variants import Variant, VariantFamily
from rootlocus_grader import codec
from rootlocus_grader.author.variants import (class_variants, load_variants, variant_key,
                                              variant_label)
from rootlocus_grader.errors import PayloadError, RosterError, SecretError
from rootlocus_grader.integrity.copied_values import CopiedValues, class_copied_values
from rootlocus_grader.integrity.page import integrity_page
from rootlocus_grader.report.files import write_atomic
from rootlocus_grader.run.pipeline import CACHE_DIR, Batch, Lesson
from rootlocus_grader.run.roster import Roster

ANSWERS_DIR = "answers"
INTEGRITY_PAGE = "integrity.html"
COPIED_FILE = "copied_values.json"
#: Largest answer payload (JSON bytes) compared across the class.
PLAIN_BYTES = 16_384
_NOT_PLAIN = ("$sympy", "$poly", "$figure", "$dict", "$unsupported", "$too_large")


@dataclass(frozen=True)
class ClassVariants:
    """The airplanes of a batch's students.

    Attributes
    ----------
    family
        The lesson's variant family.
    by_student
        Student id -> variant.
    keys
        Student id -> :func:`~rootlocus_grader.author.variants.variant_key` of the variant.
    labels
        Student id -> :func:`~rootlocus_grader.author.variants.variant_label` of the variant
        (the ``airplane`` column of ``grades.csv``).
    """

    family: VariantFamily
    by_student: Mapping[str, Variant]
    keys: Mapping[str, str]
    labels: Mapping[str, str]


def class_variants_of(lesson: Lesson, roster: Roster | None, secret: str | None,
                      student_ids: Sequence[str]) -> ClassVariants | None:
    """The students' airplanes for a lesson with a ``[variants]`` table graded with a roster
    and the course secret; None for any other lesson, and for a lesson with variants graded
    with neither (then every submission is graded for the nominal airplane, as the notebook
    released without a roster has it).

    Raises
    ------
    RosterError, SecretError
        For a lesson with variants graded with only one of the roster and the secret.
    VariantSpecError
        For an invalid ``[variants]`` table.
    """
    family = load_variants(lesson.spec_path)
    if family is None or (roster is None and secret is None):
        return None
    if roster is None:
        raise RosterError(f"lesson {lesson.name!r} gives every student an airplane of their own "
                          "([variants] in its check spec), so its submissions are graded only "
                          "with the class roster: give --roster ROSTER.csv and --secret FILE")
    if secret is None:
        raise SecretError(f"lesson {lesson.name!r} gives every student an airplane of their own "
                          "([variants] in its check spec), drawn from the course secret: give "
                          "--secret FILE (the file release was given)")
    by_student = class_variants(list(student_ids), secret, family)
    return ClassVariants(family, by_student,
                         {student: variant_key(v) for student, v in by_student.items()},
                         {student: variant_label(v) for student, v in by_student.items()})


def keep_answers(out_dir: Path, name: str, answers: Mapping[str, Mapping[str, Any]]) -> None:
    """Keep one submission's encoded answers in ``OUT/.private/answers/NAME.json`` (0600)."""
    folder = out_dir / CACHE_DIR / ANSWERS_DIR
    folder.mkdir(parents=True, exist_ok=True)
    os.chmod(folder, 0o700)
    write_atomic(folder / f"{name}.json", json.dumps(answers, sort_keys=True), private=True)


def plain_payload(obj: Any) -> bool:
    """True for an encoded answer made of plain numbers only (see the module's description)."""
    try:
        text = json.dumps(obj)
    except (TypeError, ValueError):
        return False
    return len(text) <= PLAIN_BYTES and not any(marker in text for marker in _NOT_PLAIN)


def _kept_answers(out_dir: Path, name: str) -> dict[str, dict[str, Any]]:
    try:
        data = json.loads((out_dir / CACHE_DIR / ANSWERS_DIR / f"{name}.json").read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    out: dict[str, dict[str, Any]] = {}
    for question_id, values in data.items():
        if not isinstance(values, dict):
            continue
        decoded = {}
        for variable, payload in values.items():
            if not plain_payload(payload):
                continue
            try:
                decoded[variable] = codec.decode(payload)
            except PayloadError:
                continue
        out[str(question_id)] = decoded
    return out


def copied_values_report(out_dir: Path, lesson: Lesson, batch: Batch, roster: Roster | None,
                         jobs: Sequence[Any], statuses: Mapping[str, str]
                         ) -> tuple[CopiedValues, ...]:
    """Look for copied values over the class graded in ``out_dir``; write the instructor's
    ``integrity.html`` and ``copied_values.json`` there; return the findings."""
    references = {job.student_id: batch.students[job.student_id].references.values
                  for job in jobs if job.student_id in batch.students}
    answers = {job.student_id: _kept_answers(out_dir, job.name) for job in jobs
               if statuses.get(job.name) in ("graded", "tampered")
               and job.student_id in references}
    findings = class_copied_values(answers, references, lesson.questions)

    def label(student_id: str) -> str:
        student = roster.get(student_id) if roster is not None else None
        return f"{student.name} ({student_id})" if student is not None else student_id

    shown = [dataclasses.replace(f, student=label(f.student), sources=tuple(
        dataclasses.replace(s, student=label(s.student)) for s in f.sources)) for f in findings]
    write_atomic(out_dir / INTEGRITY_PAGE, integrity_page(lesson.title, None, shown))
    write_atomic(out_dir / COPIED_FILE, json.dumps([{
        "student_id": f.student, "student": label(f.student),
        "sources": [{"student_id": s.student, "student": label(s.student),
                     "handed_in": s.handed_in, "same_values": s.same_values}
                    for s in f.sources],
        "fits_source": f.fits_source, "fits_own": f.fits_own, "compared": f.compared,
        "evidence": [dataclasses.asdict(e) for e in f.evidence]} for f in findings], indent=2))
    return findings


__all__ = ["ANSWERS_DIR", "INTEGRITY_PAGE", "COPIED_FILE", "PLAIN_BYTES", "ClassVariants",
           "class_variants_of", "keep_answers", "plain_payload", "copied_values_report"]
